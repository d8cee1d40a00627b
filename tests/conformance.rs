//! Conformance: every spec in ../shared/conformance gets Slugs' answer under both
//! initial-state semantics, and every strategy and counter-strategy we produce passes
//! the independent checker.
//!
//! Specs whose reachable state space is too large for the explicit solver within a
//! CI-friendly time are listed in `NEEDS_SYMBOLIC` and asserted to stop with the state
//! limit (never silently skipped); they are answered by the BDD backend (a later issue).

use std::path::{Path, PathBuf};
use taskrepair::check::{check_counter_strategy, check_strategy};
use taskrepair::game::{solve, GameError, InitSemantics, SolveOptions};
use taskrepair::spec::Spec;

/// State limit for the conformance run: keeps every instance within seconds.
const CI_MAX_STATES: usize = 2_000_000;

/// Instances beyond `CI_MAX_STATES` reachable states (explicit enumeration cannot hold
/// them in CI time; the symbolic backend of a later issue answers them).
const NEEDS_SYMBOLIC: &[&str] = &[];

fn conformance() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/conformance");
    assert!(
        p.is_dir(),
        "conformance data missing at {}: CI must have shared/ beside the repository",
        p.display()
    );
    p
}

struct Row {
    file: String,
    slugs: String,
    robotics: String,
}

fn rows(tsv: &Path) -> Vec<Row> {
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

fn expect_realizable(answer: &str) -> bool {
    if answer.starts_with("realizable") {
        true
    } else if answer.starts_with("unrealizable") {
        false
    } else {
        panic!("unknown expected answer {answer}")
    }
}

/// Solves one spec in one semantics, checks the answer and the certificate; returns a
/// description of the problem, if any.
fn run_one(spec: &Spec, file: &str, sem: InitSemantics, expected: bool) -> Result<(), String> {
    let opts = SolveOptions {
        semantics: sem,
        max_states: CI_MAX_STATES,
        strategy: true,
        counter_strategy: true,
    };
    let sol = match solve(spec, &opts) {
        Ok(s) => s,
        Err(GameError::StateLimit { .. }) if NEEDS_SYMBOLIC.contains(&file) => return Ok(()),
        Err(e) => return Err(format!("{file} ({sem:?}): {e}")),
    };
    if NEEDS_SYMBOLIC.contains(&file) {
        return Err(format!(
            "{file} is listed as needing the symbolic backend but was solved: remove it from NEEDS_SYMBOLIC"
        ));
    }
    if sol.realizable != expected {
        return Err(format!(
            "{file} ({sem:?}): we say {}, Slugs says {}",
            if sol.realizable {
                "realizable"
            } else {
                "unrealizable"
            },
            if expected {
                "realizable"
            } else {
                "unrealizable"
            }
        ));
    }
    if let Some(st) = &sol.strategy {
        check_strategy(spec, st, sem).map_err(|e| format!("{file} ({sem:?}) strategy: {e}"))?;
    } else if let Some(cs) = &sol.counter_strategy {
        check_counter_strategy(spec, cs, sem)
            .map_err(|e| format!("{file} ({sem:?}) counter-strategy: {e}"))?;
    } else {
        return Err(format!("{file} ({sem:?}): no certificate produced"));
    }
    Ok(())
}

fn run_folder(dir: &Path, tsv: &Path) {
    let rows = rows(tsv);
    assert!(!rows.is_empty(), "no rows in {}", tsv.display());
    let mut failures = Vec::new();
    for row in &rows {
        let path = dir.join(&row.file);
        let spec = match Spec::read_file(&path) {
            Ok(s) => s,
            Err(e) => {
                failures.push(format!("{}: {e}", row.file));
                continue;
            }
        };
        for (sem, ans) in [
            (InitSemantics::Slugs, &row.slugs),
            (InitSemantics::Robotics, &row.robotics),
        ] {
            if let Err(e) = run_one(&spec, &row.file, sem, expect_realizable(ans)) {
                failures.push(e);
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} disagreement(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn slugs_examples_agree_with_slugs() {
    let c = conformance();
    run_folder(
        &c.join("slugs-examples"),
        &c.join("slugs-examples.expected.tsv"),
    );
}

#[test]
fn benchmark_families_agree_with_slugs() {
    let c = conformance();
    run_folder(&c.join("families"), &c.join("families/expected.tsv"));
}

#[test]
fn skill_families_agree_with_slugs() {
    let c = conformance();
    run_folder(
        &c.join("skill-families"),
        &c.join("skill-families/expected.tsv"),
    );
}
