//! Fuzzing of the transitions-CSV reader (`domains::dataset::parse`): random bytes,
//! CSV token soup and mutations of the bundled datasets' first rows and of the malformed
//! corpus (`tests/malformed-datasets/`). Nothing may panic; every error names the file
//! and, where it is about a place in the CSV, a line and column inside the input;
//! accepted files have rows whose cells are consistent with the header.
//!
//! The CI-sized run takes a few seconds; the long run is ignored by default:
//! `FUZZ_CASES=200000 cargo test --release --test fuzz_datasets -- --ignored`.

mod common;

use common::fuzz::{long_run_cases, no_panic, runner};
use common::mutate::{apply, mutation};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;
use std::time::Instant;
use taskrepair::domains::dataset::{parse, Observation};

/// CSV fragments the soup and the token insertions draw from.
const TOKENS: &[&str] = &[
    "episode",
    "step",
    "pre_x",
    "pre_y",
    "post_x",
    "post_y",
    "pre_image",
    "post_image",
    "skill",
    "executable",
    "go",
    "back",
    "go;back",
    ";",
    ",",
    ",,",
    "0",
    "1",
    "-1",
    "0.5",
    "1e400",
    "NaN",
    "inf",
    "-0",
    "\"",
    "images/00000.png",
    "../x.png",
    "/etc/passwd",
    "\n",
    "\r\n",
    " ",
    "\u{feff}",
    "é",
    "\0",
];

/// Accepted inputs so far: the fuzzer must reach the row checks.
static ACCEPTED: AtomicU64 = AtomicU64::new(0);

/// Seeds: the first rows of each bundled numeric dataset, and the corpus CSVs.
fn seeds() -> &'static Vec<Vec<u8>> {
    static SEEDS: OnceLock<Vec<Vec<u8>>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut out = Vec::new();
        for d in ["blocks", "vials", "plates"] {
            let text =
                std::fs::read_to_string(root.join("datasets").join(d).join("transitions.csv"))
                    .expect("bundled dataset");
            let head: Vec<&str> = text.lines().take(6).collect();
            out.push(format!("{}\n", head.join("\n")).into_bytes());
        }
        let corpus = root.join("tests/malformed-datasets");
        let mut dirs: Vec<_> = std::fs::read_dir(&corpus)
            .expect("corpus")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .collect();
        dirs.sort();
        for d in dirs {
            if let Ok(b) = std::fs::read(d.join("transitions.csv")) {
                out.push(b);
            }
        }
        out
    })
}

/// The skills every input is read with: the toy's and the bundled domains'.
fn skills() -> &'static Vec<String> {
    static SKILLS: OnceLock<Vec<String>> = OnceLock::new();
    SKILLS.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut v: Vec<String> = vec!["go".into(), "back".into()];
        for d in ["blocks", "vials", "plates"] {
            let t = std::fs::read_to_string(root.join("datasets").join(d).join("skills.txt"))
                .expect("skills.txt");
            v.extend(t.lines().map(String::from));
        }
        v
    })
}

fn exercise(bytes: &[u8]) -> Result<(), TestCaseError> {
    no_panic(bytes, || -> Result<(), TestCaseError> {
        // The file reader rejects non-UTF-8 with a position before parsing.
        let Ok(text) = std::str::from_utf8(bytes) else {
            return Ok(());
        };
        // Image cells resolve against the plates dataset, so that real files are found.
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/plates");
        match parse(text, "fuzz.csv", &dir, skills()) {
            Err(e) => {
                let shown = e.to_string();
                prop_assert!(shown.starts_with("fuzz.csv"), "{}", shown);
                prop_assert!(shown.len() < 2000, "message of {} bytes", shown.len());
                if e.line > 0 {
                    let lines = text.split('\n').count().max(1);
                    prop_assert!(e.line <= lines, "line {} of {}: {}", e.line, lines, shown);
                    prop_assert!(e.col >= 1, "{}", shown);
                }
            }
            Ok(t) => {
                ACCEPTED.fetch_add(1, Ordering::Relaxed);
                for r in &t.rows {
                    prop_assert!(r.skill < t.skills.len());
                    prop_assert!(r.executable.iter().all(|&k| k < t.skills.len()));
                    for o in [&r.pre, &r.post] {
                        match o {
                            Observation::State(x) => {
                                prop_assert!(!t.images);
                                prop_assert_eq!(x.len(), t.state_variables.len());
                                prop_assert!(x.iter().all(|v| v.is_finite()));
                            }
                            Observation::Image(p) => {
                                prop_assert!(t.images);
                                prop_assert!(p.starts_with(&dir), "{}", p.display());
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    })
}

fn fuzz(cases: u32) -> u64 {
    let list = seeds();
    assert!(list.len() >= 20, "{} seeds", list.len());
    runner(cases)
        .run(&proptest::collection::vec(any::<u8>(), 0..400), |b| {
            exercise(&b)
        })
        .unwrap_or_else(|e| panic!("random bytes: {e}"));
    runner(cases)
        .run(
            &proptest::collection::vec(0..TOKENS.len(), 0..120).prop_map(|ix| {
                ix.iter()
                    .map(|&i| TOKENS[i])
                    .collect::<String>()
                    .into_bytes()
            }),
            |b| exercise(&b),
        )
        .unwrap_or_else(|e| panic!("token soup: {e}"));
    runner(cases)
        .run(
            &(
                0..list.len(),
                proptest::collection::vec(mutation(TOKENS.len()), 0..4),
            )
                .prop_map(move |(i, ms)| {
                    ms.iter().fold(list[i].clone(), |b, m| apply(b, m, TOKENS))
                }),
            |b| exercise(&b),
        )
        .unwrap_or_else(|e| panic!("mutated seeds: {e}"));
    3 * cases as u64
}

#[test]
fn fuzz_datasets_ci() {
    let t = Instant::now();
    let n = fuzz(1500);
    let accepted = ACCEPTED.load(Ordering::Relaxed);
    eprintln!(
        "fuzz_datasets_ci: {n} cases in {:.1} s, {accepted} accepted",
        t.elapsed().as_secs_f64()
    );
    assert!(accepted >= 50, "only {accepted} inputs were accepted");
}

#[test]
#[ignore = "long run: FUZZ_CASES=N cargo test --release --test fuzz_datasets -- --ignored"]
fn fuzz_datasets_long() {
    let cases = long_run_cases();
    let t = Instant::now();
    let n = fuzz(cases);
    eprintln!(
        "fuzz_datasets_long: {n} cases in {:.1} s, {} accepted",
        t.elapsed().as_secs_f64(),
        ACCEPTED.load(Ordering::Relaxed)
    );
}
