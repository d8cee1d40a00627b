//! End-to-end tests of `taskrepair encode` on the bundled toy skill model.

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_taskrepair"))
}

fn toy(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("datasets/examples/skills_toy")
        .join(name)
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskrepair-encode-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn encode(task: &str, out: &Path, extra: &[&str]) -> std::process::Output {
    bin()
        .arg("encode")
        .arg(toy("skills.json"))
        .arg(toy(task))
        .arg("-o")
        .arg(out)
        .args(extra)
        .output()
        .expect("runs")
}

#[test]
fn encode_then_synth_gives_the_expected_answers() {
    let dir = scratch("answers");
    for (task, code) in [
        ("task.structuredslugs", 10),
        ("task_unreal.structuredslugs", 20),
    ] {
        for extra in [&[][..], &["--keep-hard"][..]] {
            let out = dir.join("full.structuredslugs");
            let o = encode(task, &out, extra);
            assert_eq!(
                o.status.code(),
                Some(0),
                "{}",
                String::from_utf8_lossy(&o.stderr)
            );
            let text = std::fs::read_to_string(&out).expect("written");
            // By default the file is for Slugs' compiler, which knows no _HARD sections.
            assert_eq!(text.contains("_HARD]"), !extra.is_empty(), "{text}");
            for robotics in [false, true] {
                let mut c = bin();
                c.arg("synth").arg(&out);
                if robotics {
                    c.arg("--robotics-init");
                }
                let s = c.output().expect("runs");
                assert_eq!(s.status.code(), Some(code), "{task} {extra:?} {robotics}");
            }
        }
    }
}

#[test]
fn encode_reports_malformed_models() {
    let dir = scratch("malformed");
    let bad = dir.join("skills.json");
    let text = std::fs::read_to_string(toy("skills.json")).expect("toy model");
    std::fs::write(
        &bad,
        text.replace("\"factor\": \"fy\"", "\"factor\": \"nope\""),
    )
    .expect("write");
    let o = bin()
        .arg("encode")
        .arg(&bad)
        .arg(toy("task.structuredslugs"))
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("symbols[2].factor: unknown factor `nope`"),
        "{err}"
    );
}

#[test]
fn encode_with_predicates_grounds_them_to_symbols() {
    let dir = scratch("predicates");
    let out = dir.join("full.structuredslugs");
    let o = bin()
        .arg("encode")
        .arg(toy("skills.json"))
        .arg(toy("task_predicates.structuredslugs"))
        .arg("--predicates")
        .arg(toy("predicates.json"))
        .arg("-o")
        .arg(&out)
        .output()
        .expect("runs");
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(&out).expect("written");
    assert!(
        !text.contains("right") && text.contains("lamp' <-> x1'"),
        "{text}"
    );
    let s = bin().arg("synth").arg(&out).output().expect("runs");
    assert_eq!(s.status.code(), Some(10));
}
