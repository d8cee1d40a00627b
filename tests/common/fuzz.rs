//! What the fuzz tests share: the proptest runner they use and the panic catcher that
//! turns a panic in the code under test into a failing case (so proptest shrinks it).

use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// A runner of `cases` cases that keeps no failure files (the regressions worth keeping
/// go into the corpus folders by hand).
pub fn runner(cases: u32) -> TestRunner {
    TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    })
}

/// Cases per fuzzer of an ignored long run: `FUZZ_CASES`, or 100,000.
pub fn long_run_cases() -> u32 {
    std::env::var("FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000)
}

/// Runs `case`; a panic becomes a failing case that names the panic and `input`.
pub fn no_panic(
    input: &[u8],
    case: impl FnOnce() -> Result<(), TestCaseError>,
) -> Result<(), TestCaseError> {
    match catch_unwind(AssertUnwindSafe(case)) {
        Ok(r) => r,
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            Err(TestCaseError::fail(format!(
                "panicked: {msg}\ninput: {:?}",
                String::from_utf8_lossy(input)
            )))
        }
    }
}

/// Seed files under `dir` (recursively, sorted by path) whose extension is one of `exts`
/// and whose size is at most `max_bytes` (bigger ones make each case slow without
/// reaching other code); appended to `out`.
pub fn seed_files(dir: &Path, exts: &[&str], max_bytes: u64, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut entries: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            seed_files(&p, exts, max_bytes, out);
        } else if p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| exts.contains(&e))
            && p.metadata().map(|m| m.len() <= max_bytes).unwrap_or(false)
        {
            out.push(p);
        }
    }
}
