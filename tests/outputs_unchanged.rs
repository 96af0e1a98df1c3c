//! Every shipped scene's `run --json` and `run --csv` output is byte-identical to the hashes in
//! `tests/golden/outputs.sha256` (recorded before the house was rearranged; see issue 15).
//!
//! A change that is meant to move an output updates that file in the same commit, with the
//! reason in the commit body: `scripts/output-hashes > tests/golden/outputs.sha256`.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

fn golden() -> BTreeMap<String, String> {
    let text = include_str!("golden/outputs.sha256");
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let (hash, name) = l.split_once("  ").expect("`HASH  NAME` lines");
            (name.to_string(), hash.to_string())
        })
        .collect()
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn every_shipped_scene_gives_its_recorded_outputs() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("nhsim-golden-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let golden = golden();
    let mut scenes: Vec<String> = std::fs::read_dir(root.join("scenes"))
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            (p.extension()? == "toml").then(|| p.file_stem().unwrap().to_string_lossy().into_owned())
        })
        .collect();
    scenes.sort();
    assert_eq!(scenes.len() * 2, golden.len(), "one JSON and one CSV hash per shipped scene");
    let mut wrong = Vec::new();
    for s in &scenes {
        let (json, csv) = (out.join(format!("{s}.json")), out.join(format!("{s}.csv")));
        let o = Command::new(env!("CARGO_BIN_EXE_nhsim"))
            .current_dir(&root)
            .args(["run", s, "--json"])
            .arg(&json)
            .arg("--csv")
            .arg(&csv)
            .output()
            .unwrap();
        assert!(o.status.success(), "{s}: {}", String::from_utf8_lossy(&o.stderr));
        for path in [json, csv] {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            let got = hex(&Sha256::digest(std::fs::read(&path).unwrap()));
            match golden.get(&name) {
                Some(want) if *want == got => {}
                Some(want) => wrong.push(format!("{name}: {got} (recorded {want})")),
                None => wrong.push(format!("{name}: no recorded hash")),
            }
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    assert!(wrong.is_empty(), "outputs changed:\n{}", wrong.join("\n"));
}
