//! `nhsim figures`: PNG figures rendered headless from scene runs.
#![cfg(feature = "app")]

use std::path::{Path, PathBuf};
use std::process::Command;

use nhsim::output::figures::{render_figures, resolve, FigureOptions, FigureSpec, PanelSpec, Series};
use nhsim::output::OutputError;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-test-{}-figures-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

const PARKING: &str = "ch3_parallel_parking.toml";

/// A three-panel figure over the parking scene, one series run with an override.
fn parking_spec(bad_signal: Option<&str>) -> FigureSpec {
    let s = |signal: &str, legend: &str| Series::new(PARKING, &[], signal, legend);
    let mut inputs = vec![s("sinusoids.v1", "v1"), s("sinusoids.v2", "v2")];
    if let Some(bad) = bad_signal {
        inputs.push(s(bad, "bad"));
    }
    FigureSpec {
        file: "parking.png".into(),
        title: "Test figure: parallel parking with sinusoids (section 3.1), ‖x‖ ≤ 1".into(),
        panels: vec![
            PanelSpec {
                caption: "car states".into(),
                y_label: "m, rad".into(),
                series: vec![
                    s("sinusoids.x", "x"),
                    s("sinusoids.y", "y"),
                    s("sinusoids.theta", "θ"),
                    s("sinusoids.phi", "φ"),
                ],
            },
            PanelSpec { caption: "inputs".into(), y_label: "m/s, rad/s".into(), series: inputs },
            PanelSpec {
                caption: "y for two goals".into(),
                y_label: "y (m)".into(),
                series: vec![
                    Series::new(PARKING, &[], "polynomial.y", "polynomial"),
                    Series::new(
                        PARKING,
                        &["car.goal=[0.0, 1.5, 0.0, 0.0]"],
                        "sinusoids.y",
                        "sinusoids, goal y = 1.5 m",
                    ),
                    Series::new(PARKING, &[], "sinusoids.y", "sinusoids, goal y = 2.5 m"),
                ],
            },
        ],
    }
}

#[test]
fn a_figure_over_the_parking_scene_is_written() {
    let out = tmp("parking");
    let opts = FigureOptions { out_dir: out.clone(), scenes_dir: Some(scenes_dir()), width: 1200, height: 750 };
    let written = render_figures(&[parking_spec(None)], &opts).unwrap();
    assert_eq!(written, [out.join("parking.png")]);
    let img = image::open(&written[0]).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (1200, 750));
    // White background, and lines in several distinct colours.
    let white = img.pixels().filter(|p| p.0 == [255, 255, 255]).count();
    assert!(white > img.pixels().len() / 2, "background is not white ({white} white pixels)");
    let mut colours = std::collections::HashSet::new();
    for p in img.pixels() {
        let [r, g, b] = p.0;
        let chroma = r.max(g).max(b) - r.min(g).min(b);
        if chroma > 80 {
            colours.insert([r / 32, g / 32, b / 32]);
        }
    }
    assert!(colours.len() >= 4, "too few line colours: {colours:?}");
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    if std::env::var_os("NHSIM_KEEP_FRAMES").is_none() {
        std::fs::remove_dir_all(&out).unwrap();
    } else {
        eprintln!("figure kept in {}", out.display());
    }
}

#[test]
fn a_missing_signal_names_the_figure_the_panel_and_the_signal() {
    let err = resolve(&[parking_spec(Some("sinusoids.v3"))], Some(&scenes_dir())).unwrap_err();
    assert!(matches!(err, OutputError::MissingSignal { .. }), "{err:?}");
    assert!(err.is_bad_input());
    let msg = err.to_string();
    for part in ["parking.png", "(b) inputs", "sinusoids.v3", PARKING, "sinusoids.v1"] {
        assert!(msg.contains(part), "`{part}` missing from: {msg}");
    }
}

#[test]
fn a_missing_scene_is_bad_input_naming_it() {
    let mut spec = parking_spec(None);
    spec.panels[1].series[0].scene = "no_such_scene.toml".into();
    let err = resolve(&[spec], Some(&scenes_dir())).unwrap_err();
    assert!(err.is_bad_input(), "{err:?}");
    assert!(err.to_string().contains("parking.png") && err.to_string().contains("no_such_scene.toml"), "{err}");
}

fn nhsim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_nhsim"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("run nhsim")
}

#[test]
fn figures_cli_with_a_scenes_dir_lacking_the_scenes_exits_2() {
    let out = tmp("cli-bad");
    let empty = tmp("cli-empty-scenes");
    std::fs::create_dir_all(&empty).unwrap();
    let o = nhsim(&["figures", "--out", out.to_str().unwrap(), "--scenes", empty.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    // The first figure's first scene is named (Fig. 2.1 from the Lie-bracket scene).
    assert!(stderr.contains("fig2_1.png") && stderr.contains("ch2_lie_bracket.toml"), "{stderr}");
    let o = nhsim(&["figures", "--out", out.to_str().unwrap(), "--size", "10x10"]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&empty).unwrap();
}

/// Fails until the chapter 4–5 scenes (`ch4_smooth`, `ch4_compare`, `ch5_saturated_case1/2`)
/// land on main with the signal names the default figures use.
#[test]
fn figures_cli_writes_the_default_figures() {
    let out = tmp("cli-default");
    let o = nhsim(&["figures", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "fig2_1.png",
        "fig3_parking.png",
        "fig4_1.png",
        "fig4_2.png",
        "fig5_2.png",
        "fig5_3.png",
        "fig6_4.png",
        "fig_slip.png",
    ] {
        let img = image::open(out.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert_eq!((img.width(), img.height()), (1600, 1000), "{f}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

/// Fig. 6.4 is drawn from the single-obstacle mission's decision planes: the first plan's optimum
/// "*", then the replan's rejected optimum "x" and chosen "+"; a plane that does not exist is bad
/// input naming the figure and the scene.
#[test]
fn fig_6_4_is_the_missions_decision_planes() {
    use nhsim::sim::draw::Marker;
    let spec = nhsim::output::figures::default_figures().into_iter().find(|f| f.file == "fig6_4.png").expect("fig6_4");
    let data = resolve(std::slice::from_ref(&spec), Some(&scenes_dir())).expect("resolves");
    let marks = |k: usize| -> Vec<Marker> {
        data[0].panels[k].diagram.as_ref().expect("a diagram").points.iter().map(|p| p.marker).collect()
    };
    assert_eq!(marks(0), [Marker::Star]);
    assert_eq!(marks(1), [Marker::Cross, Marker::Plus]);
    assert!(data[0].panels.iter().all(|p| p.lines.is_empty() && p.map.is_none()));
    let mut bad = spec.clone();
    bad.panels[1].series[0].signal = "@plane:7".into();
    let err = resolve(&[bad], Some(&scenes_dir())).unwrap_err();
    assert!(err.is_bad_input(), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("fig6_4.png") && msg.contains("ch6_auv_single_obstacle.toml"), "{msg}");
}

/// `fig_slip.png` (issue 17): the sweeps' numbers are the physical car's and its ghost's final
/// errors; on ice (μ = 0.05) and at 4× speed the car ends far from its goal while its ghost
/// parks, on dry ground at the shipped speed both park.
#[test]
fn fig_slip_shows_where_the_no_slip_model_breaks() {
    let spec =
        nhsim::output::figures::chapter_1_figures().into_iter().find(|f| f.file == "fig_slip.png").expect("fig_slip");
    let data = resolve(std::slice::from_ref(&spec), Some(&scenes_dir())).expect("resolves");
    let at = |panel: usize, line: usize, x: f64| -> f64 {
        let d = data[0].panels[panel].diagram.as_ref().expect("a sweep panel is a diagram");
        d.lines[line].points.iter().find(|p| p[0] == x).map(|p| p[1]).expect("a run at x")
    };
    let (car, ghost) = (0, 1);
    assert!(at(0, car, 0.05) > 0.3 && at(0, ghost, 0.05) < 0.05, "ice: {} / {}", at(0, car, 0.05), at(0, ghost, 0.05));
    assert!(at(0, car, 0.9) < 0.1, "dry: {}", at(0, car, 0.9));
    assert!(at(1, car, 4.0) > 0.3 && at(1, ghost, 4.0) < 0.05, "4x: {} / {}", at(1, car, 4.0), at(1, ghost, 4.0));
    assert!(at(1, car, 1.0) < 0.1, "1x: {}", at(1, car, 1.0));
}

/// A sweep whose override has no `$`, or mixed with a time series in one panel, is bad input
/// naming the figure.
#[test]
fn a_malformed_sweep_is_bad_input() {
    use nhsim::output::figures::Sweep;
    let sweep = |template: &str| Sweep {
        template: template.into(),
        values: vec![1.0],
        key: "final_error.car".into(),
        x_label: "x".into(),
    };
    let panel = |series: Vec<Series>| FigureSpec {
        file: "sweep.png".into(),
        title: "t".into(),
        panels: vec![PanelSpec { caption: "c".into(), y_label: "y".into(), series }],
    };
    let scene = "ch1_car_physics_parking.toml";
    for spec in [
        panel(vec![Series::sweep(scene, &[], sweep("speed_scale=2"), "a")]),
        panel(vec![
            Series::sweep(scene, &[], sweep("speed_scale=$"), "a"),
            Series::new(PARKING, &[], "sinusoids.v1", "b"),
        ]),
    ] {
        let err = resolve(&[spec], Some(&scenes_dir())).unwrap_err();
        assert!(err.is_bad_input() && err.to_string().contains("sweep.png"), "{err}");
    }
}
