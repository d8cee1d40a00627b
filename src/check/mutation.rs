//! Mutation test of the checker: with a seeded bug in the solver's successor search
//! (`logic::succ::mutation`: binary implications not propagated), the solver's answers
//! on the bundled and conformance skill specs must fail the check, which reads the spec
//! through the reference enumerator only; without the bug they all pass.

use super::{check_counter_strategy, check_strategy};
use crate::game::{solve, GameError, SolveOptions};
use crate::logic::succ::mutation;
use crate::solution::InitSemantics;
use crate::spec::Spec;
use std::path::Path;

/// The skill specs: the bundled domains' encoded tasks and the smallest pick-and-place
/// games of the conformance data (beside the repository, as for `tests/conformance.rs`).
fn specs() -> Vec<(String, Spec)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files: Vec<_> = [
        "blocks_base",
        "vials_base",
        "vials_unreal6",
        "plates_unreal5",
    ]
    .iter()
    .map(|n| root.join(format!("tests/data/domains/{n}.structuredslugs")))
    .collect();
    let families = root.join("../shared/conformance/skill-families");
    assert!(
        families.is_dir(),
        "conformance data missing at {}: CI must have shared/ beside the repository",
        families.display()
    );
    for n in CONFORMANCE {
        files.push(families.join(format!("{n}.structuredslugs")));
    }
    files
        .into_iter()
        .map(|f| {
            let spec = Spec::read_file(&f).unwrap_or_else(|e| panic!("{e}"));
            (f.display().to_string(), spec)
        })
        .collect()
}

/// The conformance games, each of which the seeded bug must make fail the check.
const CONFORMANCE: [&str; 3] = ["pickplace_2x4", "pickplace_2x4_unreal", "pickplace_3x4"];

/// Solves `spec` and checks the strategy or counter-strategy; `Ok(None)` when a limit
/// stopped the solver (nothing to check).
fn checked(spec: &Spec) -> Result<Option<bool>, String> {
    let opts = SolveOptions {
        semantics: InitSemantics::Slugs,
        strategy: true,
        counter_strategy: true,
        max_states: 200_000,
        ..SolveOptions::default()
    };
    let sol = match solve(spec, &opts) {
        Ok(s) => s,
        Err(GameError::StateLimit { .. } | GameError::MemoryLimit { .. }) => return Ok(None),
        Err(e) => return Err(e.to_string()),
    };
    match (&sol.strategy, &sol.counter_strategy) {
        (Some(s), _) => check_strategy(spec, s, InitSemantics::Slugs).map_err(|e| e.to_string())?,
        (None, Some(c)) => {
            check_counter_strategy(spec, c, InitSemantics::Slugs).map_err(|e| e.to_string())?
        }
        (None, None) => return Err("neither a strategy nor a counter-strategy".into()),
    };
    Ok(Some(sol.realizable))
}

#[test]
fn a_dropped_propagation_in_the_successor_search_fails_the_check() {
    let specs = specs();
    for (name, spec) in &specs {
        assert!(
            matches!(checked(spec), Ok(Some(_))),
            "{name}: {:?}",
            checked(spec)
        );
    }
    // The bug is on in every thread of this pool, so in all of the solver's work.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .start_handler(|_| mutation::set(true))
        .build()
        .expect("a pool");
    let verdicts: Vec<(String, Result<Option<bool>, String>)> = pool.install(|| {
        assert!(mutation::on());
        specs
            .iter()
            .map(|(name, spec)| (name.clone(), checked(spec)))
            .collect()
    });
    for (name, v) in &verdicts {
        eprintln!("with the seeded bug, {name}: {v:?}");
    }
    for n in CONFORMANCE {
        let (name, v) = verdicts
            .iter()
            .find(|(name, _)| name.contains(&format!("/{n}.")))
            .expect("solved");
        assert!(
            v.is_err(),
            "the seeded bug fooled the checker on {name}: {v:?}"
        );
    }
    assert!(!mutation::on(), "the bug stays in the pool's threads");
}
