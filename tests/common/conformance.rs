//! Reading ../shared/conformance: where it is and its expected.tsv files.

use std::path::{Path, PathBuf};

/// The shared conformance folder beside the repository (asserted to exist: CI has it).
pub fn dir() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/conformance");
    assert!(
        p.is_dir(),
        "conformance data missing at {}: CI must have shared/ beside the repository",
        p.display()
    );
    p
}

/// One row of an expected.tsv: the spec's file and Slugs' answers in both semantics.
pub struct Row {
    pub file: String,
    pub slugs: String,
    pub robotics: String,
}

/// The rows of an expected.tsv, header and blank lines skipped.
pub fn rows(tsv: &Path) -> Vec<Row> {
    let text = std::fs::read_to_string(tsv).expect("expected.tsv readable");
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            Row {
                file: c[0].to_string(),
                slugs: c[1].to_string(),
                robotics: c[2].to_string(),
            }
        })
        .collect()
}
