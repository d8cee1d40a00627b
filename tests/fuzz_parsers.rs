//! Fuzzing of the spec readers (`.structuredslugs`, `.slugsin`) and of what runs on
//! whatever they accept (the writers and the solver): random bytes, random token soup
//! and mutations (byte flips, insertions, deletions, line duplications and swaps,
//! truncation) of the conformance files and the bundled examples. Nothing may panic;
//! errors must name a position inside the input; accepted specs must write out and
//! read back, and solve within small limits.
//!
//! The CI-sized run takes a few seconds. The long run is ignored by default:
//! `FUZZ_CASES=200000 cargo test --release --test fuzz_parsers -- --ignored`.

mod common;

use common::fuzz::{long_run_cases, no_panic, runner, seed_files};
use common::mutate::{apply, mutation};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use taskrepair::game::{self, Deadline, SolveOptions};
use taskrepair::spec::{slugsin, structured, write, Spec, SpecError};

/// Seed files: the conformance specs and bundled examples up to this size (bigger ones
/// make each case slow without reaching other code).
const MAX_SEED_BYTES: u64 = 24 << 10;

/// The spec formats the seeds are read from.
const SPEC_EXTS: &[&str] = &["slugsin", "structuredslugs"];

/// A seed: whether it is `.slugsin`, and its bytes.
type Seed = (bool, Vec<u8>);

fn load(files: Vec<PathBuf>) -> Vec<Seed> {
    files
        .into_iter()
        .map(|p| {
            let slugsin = p.extension().is_some_and(|e| e == "slugsin");
            (slugsin, std::fs::read(&p).expect("read seed"))
        })
        .collect()
}

/// The valid seeds (conformance specs and bundled examples) and the malformed corpus.
fn seeds() -> &'static (Vec<Seed>, Vec<Seed>) {
    static SEEDS: OnceLock<(Vec<Seed>, Vec<Seed>)> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let mut valid = Vec::new();
        seed_files(
            &root.join("../shared/conformance"),
            SPEC_EXTS,
            MAX_SEED_BYTES,
            &mut valid,
        );
        seed_files(
            &root.join("datasets/examples"),
            SPEC_EXTS,
            MAX_SEED_BYTES,
            &mut valid,
        );
        let mut bad = Vec::new();
        seed_files(
            &root.join("tests/malformed"),
            SPEC_EXTS,
            MAX_SEED_BYTES,
            &mut bad,
        );
        (load(valid), load(bad))
    })
}

/// Checks that an error's position lies inside `text`.
fn check_error(e: &SpecError, text: &str) -> Result<(), TestCaseError> {
    let shown = e.to_string();
    prop_assert!(shown.starts_with("fuzz:"), "{}", shown);
    prop_assert!(shown.len() < 2000, "message of {} bytes", shown.len());
    if let Some(p) = e.pos {
        // Line breaks as the readers count them: `\n`, `\r\n` or a lone `\r`.
        let b = text.as_bytes();
        let lines = (0..b.len())
            .filter(|&i| b[i] == b'\n' || (b[i] == b'\r' && b.get(i + 1) != Some(&b'\n')))
            .count() as u32
            + 1;
        prop_assert!(
            p.line >= 1 && p.line <= lines.max(1),
            "line {} of {}: {}",
            p.line,
            lines,
            shown
        );
        prop_assert!(p.col >= 1, "{}", shown);
    }
    Ok(())
}

/// A spec reader: text and file name to spec or error.
type Reader = fn(&str, &str) -> Result<Spec, SpecError>;

/// Cases run so far (for progress reports of long runs).
static CASES: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// Runs [`exercise_case`], counting cases and keeping slow inputs: with `FUZZ_SLOW_DIR`
/// set, any input that takes over 5 s is written there for inspection.
fn exercise(bytes: &[u8], slugsin_first: bool, solve: bool) -> Result<(), TestCaseError> {
    let t = Instant::now();
    let r = exercise_case(bytes, slugsin_first, solve);
    let n = CASES.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
    if n.is_multiple_of(10_000) {
        eprintln!("fuzz: {n} cases");
    }
    if t.elapsed() > Duration::from_secs(5) {
        if let Some(dir) = std::env::var_os("FUZZ_SLOW_DIR") {
            let p = Path::new(&dir).join(format!(
                "slow-{n}-{}",
                if slugsin_first {
                    "slugsin"
                } else {
                    "structuredslugs"
                }
            ));
            let _ = std::fs::write(&p, bytes);
            eprintln!(
                "fuzz: slow case ({:.1} s) written to {}",
                t.elapsed().as_secs_f64(),
                p.display()
            );
        }
    }
    r
}

/// Runs both readers on `bytes`; on every accepted spec also the writers (whose output
/// must read back) and, when `solve`, the solver under small limits.
fn exercise_case(bytes: &[u8], slugsin_first: bool, solve: bool) -> Result<(), TestCaseError> {
    no_panic(bytes, || -> Result<(), TestCaseError> {
        // The readers see text; invalid UTF-8 is rejected by `Spec::read_file` before
        // them, so feed them the lossy text (and check the file-level error separately).
        let text = String::from_utf8_lossy(bytes);
        let readers: [Reader; 2] = if slugsin_first {
            [slugsin::parse, structured::parse]
        } else {
            [structured::parse, slugsin::parse]
        };
        for (k, read) in readers.into_iter().enumerate() {
            match read(&text, "fuzz") {
                Err(e) => check_error(&e, &text)?,
                Ok(spec) => {
                    // `export` refuses names the infix format cannot declare.
                    let infix = spec
                        .vocab
                        .iter()
                        .all(|(_, v)| structured::is_infix_name(&v.name));
                    let s = write::to_structuredslugs(&spec);
                    if let (true, Err(e)) = (infix, structured::parse(&s, "written")) {
                        return Err(TestCaseError::fail(format!(
                            "written .structuredslugs does not read back: {e}\n{s}"
                        )));
                    }
                    let p = write::to_slugsin(&spec);
                    if let Err(e) = slugsin::parse(&p, "written") {
                        return Err(TestCaseError::fail(format!(
                            "written .slugsin does not read back: {e}\n{p}"
                        )));
                    }
                    // Solve with the first reader only: enough to reach the solver.
                    if solve && k == 0 {
                        let opts = SolveOptions {
                            max_states: 3000,
                            max_graph_bytes: 64 << 20,
                            strategy: true,
                            counter_strategy: true,
                            deadline: Some(Deadline::after(Instant::now(), Duration::from_secs(2))),
                            ..SolveOptions::default()
                        };
                        let _ = game::solve(&spec, &opts);
                    }
                }
            }
        }
        Ok(())
    })
}

/// Tokens of both formats, for token-soup inputs that get past the first character.
const TOKENS: &[&str] = &[
    "[INPUT]",
    "[OUTPUT]",
    "[ENV_INIT]",
    "[SYS_INIT]",
    "[ENV_TRANS]",
    "[SYS_TRANS]",
    "[ENV_LIVENESS]",
    "[SYS_LIVENESS]",
    "[ENV_TRANS_HARD]",
    "[SYS_TRANS_HARD]",
    "[CHANGE_CONS]",
    "[BOGUS]",
    "a",
    "b",
    "c",
    "a'",
    "b'",
    "x",
    "x'",
    "y",
    "y'",
    "x: 0...3",
    "y: -2...5",
    "z: 7...7",
    "w: 0...0",
    "x@0.0.3",
    "(",
    ")",
    "[",
    "]",
    "&",
    "|",
    "!",
    "^",
    "->",
    "<->",
    "~",
    "=",
    "!=",
    "<",
    "<=",
    ">",
    ">=",
    "+",
    "-",
    "*",
    "next(",
    "X",
    "G",
    "F",
    "U",
    "$",
    "?",
    "0",
    "1",
    "2",
    "3",
    "17",
    "18446744073709551616",
    "TRUE",
    "FALSE",
    "\n",
    "\n",
    "\n",
    " ",
    " ",
    " ",
    "#",
    "\r\n",
    "\t",
    "\u{feff}",
    "é",
    "\0",
];

fn token_soup() -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(0..TOKENS.len(), 0..120).prop_map(|ix| {
        let mut s = String::new();
        for i in ix {
            s.push_str(TOKENS[i]);
            if !TOKENS[i].ends_with('\n') && i % 3 != 0 {
                s.push(' ');
            }
        }
        s.into_bytes()
    })
}

fn mutated(list: &'static [Seed]) -> impl Strategy<Value = Seed> {
    (
        0..list.len(),
        proptest::collection::vec(mutation(TOKENS.len()), 1..6),
    )
        .prop_map(move |(i, ms)| {
            let (slugsin, bytes) = &list[i];
            (
                *slugsin,
                ms.iter().fold(bytes.clone(), |b, m| apply(b, m, TOKENS)),
            )
        })
}

/// Mutations of the valid seeds three times out of four, else of the malformed corpus.
fn mutated_seed() -> impl Strategy<Value = Seed> {
    let (valid, bad) = seeds();
    assert!(
        valid.len() >= 20 && bad.len() >= 60,
        "{} and {} seeds",
        valid.len(),
        bad.len()
    );
    prop_oneof![3 => mutated(valid), 1 => mutated(bad)]
}

/// Runs the three fuzzers with `cases` cases each; returns the total.
fn fuzz(cases: u32) -> u64 {
    let mut total = 0u64;
    runner(cases)
        .run(&proptest::collection::vec(any::<u8>(), 0..600), |b| {
            exercise(&b, false, true)?;
            exercise(&b, true, false)
        })
        .unwrap_or_else(|e| panic!("random bytes: {e}"));
    total += cases as u64;
    runner(cases)
        .run(&(token_soup(), any::<bool>()), |(b, s)| {
            exercise(&b, s, true)
        })
        .unwrap_or_else(|e| panic!("token soup: {e}"));
    total += cases as u64;
    runner(cases)
        .run(&mutated_seed(), |(s, b)| exercise(&b, s, true))
        .unwrap_or_else(|e| panic!("mutated seeds: {e}"));
    total += cases as u64;
    total
}

#[test]
fn fuzz_parsers_ci() {
    let t = Instant::now();
    let n = fuzz(1500);
    eprintln!(
        "fuzz_parsers_ci: {n} cases in {:.1} s",
        t.elapsed().as_secs_f64()
    );
}

#[test]
#[ignore = "long run: FUZZ_CASES=N cargo test --release --test fuzz_parsers -- --ignored"]
fn fuzz_parsers_long() {
    let cases = long_run_cases();
    let t = Instant::now();
    let n = fuzz(cases);
    eprintln!(
        "fuzz_parsers_long: {n} cases in {:.1} s",
        t.elapsed().as_secs_f64()
    );
}

#[test]
fn non_utf8_files_are_rejected_with_a_position() {
    let dir = std::env::temp_dir().join(format!("taskrepair-fuzz-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    runner(300)
        .run(&proptest::collection::vec(any::<u8>(), 0..300), |b| {
            let p = dir.join("f.structuredslugs");
            std::fs::write(&p, &b).unwrap();
            match Spec::read_file(&p) {
                Ok(_) => prop_assert!(std::str::from_utf8(&b).is_ok()),
                Err(e) => {
                    let shown = e.to_string();
                    prop_assert!(shown.starts_with(&p.display().to_string()), "{}", shown);
                }
            }
            Ok(())
        })
        .unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The other readers of this crate: strategy JSON (`Strategy::from_json`, then its
/// writers) and bench's `expected.tsv`, on random bytes and mutations of real files.
#[test]
fn fuzz_strategy_json_and_expected_tsv() {
    let patrol =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/examples/patrol.structuredslugs");
    let spec = Spec::read_file(&patrol).expect("patrol reads");
    let opts = SolveOptions {
        strategy: true,
        ..SolveOptions::default()
    };
    let json = game::solve(&spec, &opts)
        .expect("patrol solves")
        .strategy
        .expect("patrol is realizable")
        .to_json()
        .into_bytes();
    let seed: &'static [Seed] = Box::leak(vec![(false, json)].into_boxed_slice());
    let strategy_json = prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..300).prop_map(|b| (false, b)),
        mutated(seed),
    ];
    runner(1000)
        .run(&strategy_json, |(_, b)| {
            let text = String::from_utf8_lossy(&b);
            let r = catch_unwind(AssertUnwindSafe(|| {
                if let Ok(s) = game::Strategy::from_json(&text) {
                    let _ = s.to_dot();
                    let _ = s.to_json();
                }
            }));
            prop_assert!(r.is_ok(), "panicked on {:?}", text);
            Ok(())
        })
        .unwrap_or_else(|e| panic!("strategy JSON: {e}"));

    let dir = std::env::temp_dir().join(format!("taskrepair-fuzz-tsv-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tsv_seed: &'static [Seed] = Box::leak(
        vec![(
            false,
            b"file\tslugs\tslugs_robotics\tslugs_seconds\na.slugsin\trealizable\tunrealizable\t0.5\n".to_vec(),
        )]
        .into_boxed_slice(),
    );
    let tsv = prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..200).prop_map(|b| (false, b)),
        mutated(tsv_seed),
    ];
    runner(500)
        .run(&(tsv, any::<bool>()), |((_, b), robotics)| {
            let p = dir.join("expected.tsv");
            std::fs::write(&p, &b).unwrap();
            let r = catch_unwind(AssertUnwindSafe(|| {
                let _ = taskrepair::cli::bench::read_expected(&p, robotics);
            }));
            prop_assert!(r.is_ok(), "panicked on {:?}", String::from_utf8_lossy(&b));
            Ok(())
        })
        .unwrap_or_else(|e| panic!("expected.tsv: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
}
