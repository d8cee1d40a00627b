//! What the fuzz tests share: the proptest runner they use and the panic catcher that
//! turns a panic in the code under test into a failing case (so proptest shrinks it).

use proptest::test_runner::{Config, TestCaseError, TestRunner};
use std::panic::{catch_unwind, AssertUnwindSafe};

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
