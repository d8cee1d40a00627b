//! The BDD backend's counter-strategies on the unrealizable conformance specs: Slugs'
//! examples, the smallest unrealizable benchmark-family instance, and encoded skill
//! tasks. Each agrees with Slugs' answer and passes the independent checker.

mod common;

use common::conformance::dir as conformance;
use std::path::Path;
use taskrepair::bdd;
use taskrepair::check::check_counter_strategy;
use taskrepair::game::{InitSemantics, SolveOptions};
use taskrepair::spec::Spec;

/// The rows of an expected.tsv: file, then whether Slugs and its robotics semantics
/// answer realizable.
fn rows(tsv: &Path) -> Vec<(String, bool, bool)> {
    let real = |a: &str| a.starts_with("realizable");
    common::conformance::rows(tsv)
        .into_iter()
        .map(|r| (r.file, real(&r.slugs), real(&r.robotics)))
        .collect()
}

/// Solves every row of `tsv` in `dir` that `pick` selects, in both semantics; every
/// unrealizable answer must come with a counter-strategy that passes the checker.
/// Returns the number of counter-strategies checked.
fn check_rows(dir: &Path, tsv: &Path, pick: &dyn Fn(&str) -> bool) -> usize {
    let mut failures = Vec::new();
    let mut checked = 0;
    for (file, slugs, robotics) in rows(tsv).into_iter().filter(|r| pick(&r.0)) {
        let spec = Spec::read_file(&dir.join(&file)).unwrap_or_else(|e| panic!("{e}"));
        for (sem, want) in [
            (InitSemantics::Slugs, slugs),
            (InitSemantics::Robotics, robotics),
        ] {
            let opts = SolveOptions {
                semantics: sem,
                counter_strategy: true,
                ..SolveOptions::default()
            };
            let started = std::time::Instant::now();
            let sol = match bdd::solve(&spec, &opts) {
                Ok(s) => s,
                Err(e) => {
                    failures.push(format!("{file} ({sem:?}): {e}"));
                    continue;
                }
            };
            if sol.realizable != want {
                failures.push(format!("{file} ({sem:?}): bdd disagrees with Slugs"));
                continue;
            }
            match (&sol.counter_strategy, want) {
                (None, true) => {}
                (Some(cs), false) => match check_counter_strategy(&spec, cs, sem) {
                    Ok(_) => checked += 1,
                    Err(e) => failures.push(format!("{file} ({sem:?}): {e}")),
                },
                _ => failures.push(format!("{file} ({sem:?}): counter-strategy mismatch")),
            }
            eprintln!(
                "{file} ({sem:?}): {} nodes, {:.2} s",
                sol.counter_strategy.map_or(0, |c| c.nodes.len()),
                started.elapsed().as_secs_f64()
            );
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    checked
}

#[test]
fn slugs_examples_counter_strategies_pass_the_checker() {
    let c = conformance();
    let n = check_rows(
        &c.join("slugs-examples"),
        &c.join("slugs-examples.expected.tsv"),
        &|_| true,
    );
    assert!(n >= 10, "only {n} counter-strategies");
}

#[test]
fn smallest_unrealizable_family_instance_counter_strategy_passes_the_checker() {
    let c = conformance();
    let n = check_rows(
        &c.join("families"),
        &c.join("families/expected.tsv"),
        &|f| f == "moving_obstacle_8x8_1glitches.structuredslugs",
    );
    assert_eq!(n, 2);
}

#[test]
fn encoded_skill_tasks_counter_strategies_pass_the_checker() {
    // vials_unreal6 takes the BDD backend tens of seconds to translate: left out.
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/domains");
    let n = check_rows(&d, &d.join("expected.tsv"), &|f| {
        f.contains("unreal") && f != "vials_unreal6.structuredslugs"
    });
    let c = conformance();
    let m = check_rows(
        &c.join("skill-families"),
        &c.join("skill-families/expected.tsv"),
        &|f| f == "pickplace_2x4_unreal.structuredslugs",
    );
    assert_eq!((n, m), (10, 2));
}
