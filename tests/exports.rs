//! `nhsim record --gif` and `--mp4`: the same frames as PNG recording, in one file.
#![cfg(feature = "app")]

use image::AnimationDecoder;
use std::path::PathBuf;
use std::process::{Command, Output};

fn nhsim(args: &[&str], path: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_nhsim"));
    c.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    if let Some(p) = path {
        c.env("PATH", p);
    }
    c.output().expect("the nhsim binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("nhsim-exports-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn record_gif_writes_the_frames_png_recording_writes() {
    let d = tmp("gif");
    let gif = d.join("parking.gif");
    let args = ["record", "ch3_parallel_parking", "--frames", "4", "--fps", "2", "--size", "96x64"];
    let o = nhsim(&[&args[..], &["--gif", gif.to_str().unwrap()]].concat(), None);
    assert!(o.status.success(), "{}", stderr(&o));
    let pngs = d.join("pngs");
    let o = nhsim(&[&args[..], &["--out", pngs.to_str().unwrap()]].concat(), None);
    assert!(o.status.success(), "{}", stderr(&o));
    let frames = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(std::fs::File::open(&gif).unwrap()))
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 4);
    assert_eq!(frames[0].delay().numer_denom_ms(), (500, 1), "2 fps is 50 cs a frame");
    for (k, f) in frames.iter().enumerate() {
        let png = image::open(pngs.join(format!("frame_{k:05}.png"))).unwrap().to_rgb8();
        let g = f.buffer();
        assert_eq!(g.dimensions(), (96, 64));
        // The palette's quantisation aside, the GIF frame is the PNG frame.
        let mean_diff: f64 = g
            .pixels()
            .zip(png.pixels())
            .map(|(a, b)| (0..3).map(|c| f64::from(a.0[c].abs_diff(b.0[c]))).sum::<f64>() / 3.0)
            .sum::<f64>()
            / f64::from(96 * 64);
        assert!(mean_diff < 6.0, "frame {k}: mean difference {mean_diff}");
    }
    // The car moves between the first and last frame.
    assert_ne!(frames[0].buffer().as_raw(), frames[3].buffer().as_raw());
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn record_mp4_needs_ffmpeg_and_says_so() {
    let d = tmp("mp4");
    let mp4 = d.join("parking.mp4");
    let args = ["record", "ch3_parallel_parking", "--frames", "5", "--size", "96x64", "--mp4", mp4.to_str().unwrap()];
    // Without ffmpeg on PATH: one clear line, nothing written.
    let o = nhsim(&args, Some(d.to_str().unwrap()));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("needs ffmpeg on PATH") && stderr(&o).lines().count() == 1, "{}", stderr(&o));
    assert!(!mp4.exists());
    let has_ffmpeg = Command::new("ffmpeg").arg("-version").output().is_ok_and(|o| o.status.success());
    if !has_ffmpeg {
        eprintln!("ffmpeg is not installed: the MP4 itself is not checked here (.ci/run installs it)");
        return;
    }
    let o = nhsim(&args, None);
    assert!(o.status.success(), "{}", stderr(&o));
    let probe = Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-count_frames",
            "-select_streams",
            "v:0",
            "-show_entries",
            "stream=codec_name,width,height,nb_read_frames",
            "-of",
            "csv=p=0",
        ])
        .arg(&mp4)
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&probe.stdout);
    assert_eq!(info.trim(), "h264,96,64,5", "{info} {}", String::from_utf8_lossy(&probe.stderr));
    // The --gif and --out options exclude each other.
    let o = nhsim(&["record", "ch3_parallel_parking", "--gif", "a.gif", "--out", "dir"], None);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&d).unwrap();
}
