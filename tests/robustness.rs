//! Nothing panics on any input and no NaN reaches the renderer: random (often absurd) scene
//! values either load to a finite run or give a clear error.

use nhsim::scene::load_file;
use nhsim::sim::draw::DrawList;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn scene(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

/// Numbers as a user (or a typo) might write them, NaN and infinities included.
fn wild() -> impl Strategy<Value = String> {
    prop_oneof![
        8 => (0.05f64..1.2).prop_map(|v| format!("{v:?}")),
        2 => (-10.0f64..10.0).prop_map(|v| format!("{v:?}")),
        1 => (-1e6f64..1e6).prop_map(|v| format!("{v:?}")),
        1 => Just("nan".to_string()),
        1 => Just("inf".to_string()),
        1 => Just("-inf".to_string()),
        1 => Just("0".to_string()),
        1 => Just("1.5707963267948966".to_string()),
        1 => Just("\"text\"".to_string()),
        1 => Just("[]".to_string()),
    ]
}

fn check(path: &Path, set: Vec<String>) -> Result<(), TestCaseError> {
    match load_file(path, &set) {
        Ok(l) => {
            let sc = &l.scenario;
            prop_assert!(sc.run().first_non_finite().is_none(), "{set:?}");
            let mut list = DrawList::default();
            for k in 0..=4 {
                sc.draw(sc.duration() * k as f64 / 4.0, &mut list);
                prop_assert!(list.is_finite(), "{set:?}");
            }
        }
        Err(e) => {
            let m = e.to_string();
            prop_assert!(!m.is_empty() && !m.contains('\n'), "{m:?}");
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    #[test]
    fn lie_bracket_never_panics(
        eps in wild(), l in wild(), th in wild(), phi in wild(), ll in wild(), dur in prop_oneof![Just("2.0".to_string()), wild()]
    ) {
        let set = vec![
            format!("lie_bracket.epsilon={eps}"),
            format!("lie_bracket.wheelbase={l}"),
            format!("lie_bracket.unicycle_start.2={th}"),
            format!("lie_bracket.car_start.3={phi}"),
            format!("lie_bracket.hopper_start.1={ll}"),
            format!("sim.duration={dur}"),
            "sim.dt=0.01".to_string(),
        ];
        check(&scene("ch2_lie_bracket.toml"), set)?;
    }

    #[test]
    fn parking_never_panics(
        gx in wild(), gy in wild(), gth in wild(), l in wild(), omega in wild(), via in wild()
    ) {
        let set = vec![
            format!("car.goal.0={gx}"),
            format!("car.goal.1={gy}"),
            format!("car.goal.2={gth}"),
            format!("car.wheelbase={l}"),
            format!("open_loop.omega={omega}"),
            format!("open_loop.via_distance={via}"),
            "sim.dt=0.01".to_string(),
        ];
        check(&scene("ch3_parallel_parking.toml"), set)?;
    }
}

#[test]
fn some_random_cases_load() {
    // The strategy above must exercise the simulation, not only the validation: a mostly-valid
    // case loads.
    let ok = load_file(
        &scene("ch3_parallel_parking.toml"),
        &["car.goal.1=0.7".into(), "car.goal.0=0.3".into(), "open_loop.omega=0.9".into(), "sim.dt=0.01".into()],
    );
    assert!(ok.is_ok(), "{:?}", ok.err().map(|e| e.to_string()));
}
