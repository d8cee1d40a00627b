//! Conformance: every spec in ../shared/conformance gets Slugs' answer under both
//! initial-state semantics, and every strategy and counter-strategy we produce passes
//! the independent checker.
//!
//! Specs whose reachable game graph is too large for a CI-friendly run are listed
//! explicitly, never silently skipped: in CI they are asserted to stop cleanly at the
//! CI memory budget. `SLOW_EXPLICIT` ones are solved by the explicit solver in a minute
//! or two each (run `cargo test --release --test conformance -- --ignored`);
//! `NEEDS_SYMBOLIC` ones have tens of millions of reachable states (free integer
//! outputs, grids); the BDD backend answers them (the `bdd_*` tests below, every row
//! in both semantics, the slowest in the ignored `bdd_large_instances_agree_with_slugs`).

mod common;

use std::path::Path;
use taskrepair::bdd;
use taskrepair::check::{check_counter_strategy, check_strategy};
use taskrepair::game::{solve, GameError, InitSemantics, SolveOptions};
use taskrepair::spec::Spec;

/// Graph memory budget of the CI run: every instance under it is solved in seconds.
const CI_MAX_GRAPH_BYTES: usize = 128 << 20;

/// State budget of the CI run's stop check: with shared reply sets a graph of 128 MiB
/// holds a few million states, which take tens of seconds to explore; every instance
/// solved in CI has fewer than 120 000 reachable states.
const CI_MAX_STATES: usize = 150_000;

/// Solved by the explicit solver, but with 50-110 million edges each they take
/// 15-100 s to solve and minutes more to certify: checked by the ignored test
/// `large_instances_agree_with_slugs` (about 16 minutes for all five, both semantics).
const SLOW_EXPLICIT: &[&str] = &[
    "pickplace_5x10.structuredslugs",
    "pickplace_5x10_unreal.structuredslugs",
    "factory_assembly_5x3_1_0errors.structuredslugs",
    "moving_obstacle_12x12_1glitches.structuredslugs",
    "moving_obstacle_12x12_2glitches.structuredslugs",
];

/// More than 3 million reachable states (over 100 million edges): beyond the explicit
/// solver on this machine in reasonable time; the BDD backend answers them.
const NEEDS_SYMBOLIC: &[&str] = &[
    "factory_assembly_5x3_1_4errors.structuredslugs",
    "factory_assembly_5x3_1_5errors.structuredslugs",
    "factory_assembly_7x3_1_0errors.structuredslugs",
    "factory_assembly_9x3_1_0errors.structuredslugs",
    "factory_assembly_11x3_1_0errors.structuredslugs",
    "factory_assembly_13x3_1_0errors.structuredslugs",
    "moving_obstacle_16x16_3glitches.structuredslugs",
    "moving_obstacle_16x16_4glitches.structuredslugs",
    "moving_obstacle_20x20_5glitches.structuredslugs",
    "moving_obstacle_20x20_6glitches.structuredslugs",
    "moving_obstacle_24x24_7glitches.structuredslugs",
    "moving_obstacle_24x24_8glitches.structuredslugs",
    "moving_obstacle_28x28_9glitches.structuredslugs",
    "moving_obstacle_28x28_10glitches.structuredslugs",
    "moving_obstacle_32x32_11glitches.structuredslugs",
    "moving_obstacle_32x32_12glitches.structuredslugs",
];

fn beyond_ci(file: &str) -> bool {
    SLOW_EXPLICIT.contains(&file) || NEEDS_SYMBOLIC.contains(&file)
}

use common::conformance::{dir as conformance, rows, Row};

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
fn run_one(
    spec: &Spec,
    file: &str,
    sem: InitSemantics,
    expected: bool,
    max_graph_bytes: usize,
) -> Result<(), String> {
    let opts = SolveOptions {
        semantics: sem,
        max_graph_bytes,
        strategy: true,
        counter_strategy: true,
        ..SolveOptions::default()
    };
    let sol = solve(spec, &opts).map_err(|e| format!("{file} ({sem:?}): {e}"))?;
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

/// In CI, an instance listed as too large must stop cleanly at the CI budget (and is
/// then not solved further); being solved means the lists are out of date.
fn stops_at_ci_budget(spec: &Spec, file: &str) -> Result<(), String> {
    let opts = SolveOptions {
        max_graph_bytes: CI_MAX_GRAPH_BYTES,
        max_states: CI_MAX_STATES,
        ..SolveOptions::default()
    };
    match solve(spec, &opts) {
        Err(GameError::MemoryLimit { .. } | GameError::StateLimit { .. }) => Ok(()),
        Err(e) => Err(format!("{file}: {e}")),
        Ok(_) => Err(format!(
            "{file} is listed as beyond CI but fits the CI budget: take it off the list"
        )),
    }
}

/// Reads the rows of a folder's expected.tsv selected by `pick`, parses each spec and
/// hands it to `check`, which pushes what it finds wrong; fails listing every problem.
fn for_each_row(
    dir: &Path,
    tsv: &Path,
    pick: &dyn Fn(&str) -> bool,
    check: &mut dyn FnMut(&Spec, &Row, &mut Vec<String>),
) {
    let rows = rows(tsv);
    assert!(!rows.is_empty(), "no rows in {}", tsv.display());
    let mut failures = Vec::new();
    for row in rows.iter().filter(|r| pick(&r.file)) {
        match Spec::read_file(&dir.join(&row.file)) {
            Ok(spec) => check(&spec, row, &mut failures),
            Err(e) => failures.push(format!("{}: {e}", row.file)),
        }
    }
    assert!(
        failures.is_empty(),
        "{} disagreement(s):\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Runs the rows of a folder's expected.tsv selected by `pick` on the explicit solver;
/// in CI mode the listed large instances only have to stop cleanly at the CI budget.
fn run_folder(dir: &Path, tsv: &Path, ci: bool, pick: &dyn Fn(&str) -> bool) {
    for_each_row(dir, tsv, pick, &mut |spec, row, failures| {
        let started = std::time::Instant::now();
        if ci && beyond_ci(&row.file) {
            if let Err(e) = stops_at_ci_budget(spec, &row.file) {
                failures.push(e);
            }
            eprintln!(
                "{}: stopped at the CI budget in {:.2} s",
                row.file,
                started.elapsed().as_secs_f64()
            );
            return;
        }
        let budget = if ci {
            CI_MAX_GRAPH_BYTES
        } else {
            taskrepair::game::DEFAULT_MAX_GRAPH_BYTES
        };
        for (sem, ans) in [
            (InitSemantics::Slugs, &row.slugs),
            (InitSemantics::Robotics, &row.robotics),
        ] {
            if let Err(e) = run_one(spec, &row.file, sem, expect_realizable(ans), budget) {
                failures.push(e);
            }
        }
        eprintln!("{}: {:.2} s", row.file, started.elapsed().as_secs_f64());
    });
}

#[test]
fn slugs_examples_agree_with_slugs() {
    let c = conformance();
    run_folder(
        &c.join("slugs-examples"),
        &c.join("slugs-examples.expected.tsv"),
        true,
        &|_| true,
    );
}

#[test]
fn benchmark_families_agree_with_slugs() {
    let c = conformance();
    run_folder(
        &c.join("families"),
        &c.join("families/expected.tsv"),
        true,
        &|_| true,
    );
}

#[test]
fn skill_families_agree_with_slugs() {
    let c = conformance();
    run_folder(
        &c.join("skill-families"),
        &c.join("skill-families/expected.tsv"),
        true,
        &|_| true,
    );
}

#[test]
fn repair_specs_agree_with_slugs() {
    let c = conformance();
    let tsv = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/repair-specs.expected.tsv");
    run_folder(&c.join("repair-specs"), &tsv, true, &|_| true);
}

/// The instances too large for CI that the explicit solver does answer (about 16
/// minutes in all, up to a few GB): run with
/// `cargo test --release --test conformance -- --ignored`.
#[test]
#[ignore = "minutes of CPU and over a GB of memory: run locally"]
fn large_instances_agree_with_slugs() {
    let c = conformance();
    let slow = |f: &str| SLOW_EXPLICIT.contains(&f);
    run_folder(
        &c.join("families"),
        &c.join("families/expected.tsv"),
        false,
        &slow,
    );
    run_folder(
        &c.join("skill-families"),
        &c.join("skill-families/expected.tsv"),
        false,
        &slow,
    );
}

/// Beyond CI's time for the BDD backend (each takes 10 s to minutes in both semantics):
/// checked by the ignored test `bdd_large_instances_agree_with_slugs`.
const BDD_SLOW: &[&str] = &[
    "factory_assembly_9x3_1_0errors.structuredslugs",
    "factory_assembly_11x3_1_0errors.structuredslugs",
    "factory_assembly_13x3_1_0errors.structuredslugs",
    "moving_obstacle_20x20_5glitches.structuredslugs",
    "moving_obstacle_20x20_6glitches.structuredslugs",
    "moving_obstacle_24x24_7glitches.structuredslugs",
    "moving_obstacle_24x24_8glitches.structuredslugs",
    "moving_obstacle_28x28_9glitches.structuredslugs",
    "moving_obstacle_28x28_10glitches.structuredslugs",
    "moving_obstacle_32x32_11glitches.structuredslugs",
    "moving_obstacle_32x32_12glitches.structuredslugs",
    "pickplace_2x6.structuredslugs",
    "pickplace_2x6_unreal.structuredslugs",
    "pickplace_3x5.structuredslugs",
    "pickplace_3x5_unreal.structuredslugs",
    "pickplace_3x6.structuredslugs",
    "pickplace_3x6_unreal.structuredslugs",
    "pickplace_4x5.structuredslugs",
    "pickplace_4x5_unreal.structuredslugs",
    "pickplace_4x8.structuredslugs",
    "pickplace_4x8_unreal.structuredslugs",
    "pickplace_5x10.structuredslugs",
    "pickplace_5x10_unreal.structuredslugs",
];

/// The BDD backend on the rows of a folder selected by `pick`, both semantics, with
/// and without the early stop.
fn run_folder_bdd(dir: &Path, tsv: &Path, pick: &dyn Fn(&str) -> bool) {
    for_each_row(dir, tsv, pick, &mut |spec, row, failures| {
        let started = std::time::Instant::now();
        for (sem, ans) in [
            (InitSemantics::Slugs, &row.slugs),
            (InitSemantics::Robotics, &row.robotics),
        ] {
            let opts = SolveOptions {
                semantics: sem,
                ..SolveOptions::default()
            };
            match bdd::solve(spec, &opts) {
                Ok(sol) if sol.realizable == expect_realizable(ans) => {}
                Ok(sol) => failures.push(format!(
                    "{} ({sem:?}): bdd says realizable={}, Slugs says {ans}",
                    row.file, sol.realizable
                )),
                Err(e) => failures.push(format!("{} ({sem:?}): bdd: {e}", row.file)),
            }
        }
        eprintln!("{}: bdd {:.2} s", row.file, started.elapsed().as_secs_f64());
    });
}

#[test]
fn bdd_slugs_examples_agree_with_slugs() {
    let c = conformance();
    run_folder_bdd(
        &c.join("slugs-examples"),
        &c.join("slugs-examples.expected.tsv"),
        &|f| !BDD_SLOW.contains(&f),
    );
}

#[test]
fn bdd_benchmark_families_agree_with_slugs() {
    let c = conformance();
    run_folder_bdd(
        &c.join("families"),
        &c.join("families/expected.tsv"),
        &|f| !BDD_SLOW.contains(&f),
    );
}

#[test]
fn bdd_skill_families_agree_with_slugs() {
    let c = conformance();
    run_folder_bdd(
        &c.join("skill-families"),
        &c.join("skill-families/expected.tsv"),
        &|f| !BDD_SLOW.contains(&f),
    );
}

/// The instances listed in `BDD_SLOW`: run with
/// `cargo test --release --test conformance -- --ignored`.
#[test]
#[ignore = "minutes of CPU: run locally"]
fn bdd_large_instances_agree_with_slugs() {
    let c = conformance();
    let slow = |f: &str| BDD_SLOW.contains(&f);
    run_folder_bdd(&c.join("families"), &c.join("families/expected.tsv"), &slow);
    run_folder_bdd(
        &c.join("skill-families"),
        &c.join("skill-families/expected.tsv"),
        &slow,
    );
}
