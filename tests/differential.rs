//! Differential tests: the explicit and the BDD solver give the same answer on random
//! specs under both initial-state semantics (and count the same reachable and losing
//! states), both solvers' strategies and counter-strategies on them pass the
//! independent checker, and every spec fuzzing ever found (`tests/fuzz-regressions/`)
//! stays agreed on.

use proptest::prelude::*;
use std::path::Path;
use taskrepair::bdd;
use taskrepair::check::{check_counter_strategy, check_strategy};
use taskrepair::game::{self, InitSemantics, SolveOptions};
use taskrepair::spec::random::{self, GenConfig, RandomSpec};
use taskrepair::spec::Spec;

/// Answers of both solvers in both semantics; panics on a disagreement, after
/// shrinking it, with the shrunk spec in the message.
fn agree(spec: &Spec) -> Result<(), String> {
    for semantics in [InitSemantics::Slugs, InitSemantics::Robotics] {
        let opts = SolveOptions {
            semantics,
            strategy: true,
            counter_strategy: true,
            ..SolveOptions::default()
        };
        let e = game::solve(spec, &opts).map_err(|e| format!("explicit: {e}"))?;
        let plain = SolveOptions {
            semantics,
            ..SolveOptions::default()
        };
        let b = bdd::solve(spec, &plain).map_err(|e| format!("bdd: {e}"))?;
        if e.realizable != b.realizable {
            return Err(format!(
                "{semantics:?}: explicit {} bdd {}",
                e.realizable, b.realizable
            ));
        }
        if let Some(st) = &e.strategy {
            check_strategy(spec, st, semantics).map_err(|e| format!("strategy: {e}"))?;
        }
        if b.realizable {
            let with = SolveOptions {
                semantics,
                strategy: true,
                ..SolveOptions::default()
            };
            let bs = bdd::solve(spec, &with).map_err(|e| format!("bdd strategy: {e}"))?;
            let st = bs.strategy.ok_or("bdd: realizable but no strategy")?;
            check_strategy(spec, &st, semantics).map_err(|e| format!("bdd strategy: {e}"))?;
        }
        // Both winning regions counted over the reachable states against the explicit
        // solver's losing states, and the BDD backend's counter-strategy checked.
        let with_regions = SolveOptions {
            regions: true,
            ..opts.clone()
        };
        let (bc, regions) =
            bdd::solve_regions(spec, &with_regions).map_err(|e| format!("bdd regions: {e}"))?;
        match (&bc.counter_strategy, bc.realizable) {
            (Some(cs), false) => {
                check_counter_strategy(spec, cs, semantics)
                    .map_err(|e| format!("bdd counter-strategy: {e}"))?;
            }
            (None, true) => {}
            _ => return Err("bdd: a counter-strategy exactly when unrealizable".into()),
        };
        let r = regions.ok_or("bdd: no regions with counter_strategy")?;
        let explicit_losing = (e.stats.states - e.stats.winning_states) as f64;
        if r.states != e.stats.states as f64 || r.env_winning != explicit_losing {
            return Err(format!(
                "{semantics:?}: explicit {} reachable, {explicit_losing} losing; bdd {} reachable, {} losing",
                e.stats.states, r.states, r.env_winning
            ));
        }
        if let Some(cs) = &e.counter_strategy {
            check_counter_strategy(spec, cs, semantics)
                .map_err(|e| format!("counter-strategy: {e}"))?;
        }
    }
    Ok(())
}

fn check_random(r: &RandomSpec) -> Result<(), TestCaseError> {
    let spec = r
        .to_spec()
        .map_err(|e| TestCaseError::fail(format!("{e}\n{}", r.to_structured())))?;
    if let Err(first) = agree(&spec) {
        let small = r.minimise(
            300,
            &mut |c| c.to_spec().is_ok_and(|s| agree(&s).is_err()),
            &|| false,
        );
        let why = small
            .to_spec()
            .map_err(|e| e.to_string())
            .and_then(|s| agree(&s))
            .err()
            .unwrap_or(first);
        return Err(TestCaseError::fail(format!(
            "{why}\nshrunk spec:\n{}",
            small.to_structured()
        )));
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn explicit_and_bdd_agree_on_random_specs(r in random::strategy(GenConfig::default())) {
        check_random(&r)?;
    }
}

/// The BDD solver with its variables sifted after every operation gives the answers
/// and region sizes of the one that never reorders: no answer depends on the order.
fn reordering_agrees(r: &RandomSpec) -> Result<(), TestCaseError> {
    let spec = r
        .to_spec()
        .map_err(|e| TestCaseError::fail(format!("{e}\n{}", r.to_structured())))?;
    for semantics in [InitSemantics::Slugs, InitSemantics::Robotics] {
        let opts = SolveOptions {
            semantics,
            counter_strategy: true,
            regions: true,
            ..SolveOptions::default()
        };
        let run = |policy| {
            bdd::solve_reordering(&spec, &opts, policy)
                .map_err(|e| TestCaseError::fail(format!("{policy:?}: {e}")))
        };
        let (fixed, fixed_regions) = run(bdd::Reordering::Off)?;
        let (sifted, sifted_regions) = run(bdd::Reordering::Always)?;
        prop_assert_eq!(fixed.realizable, sifted.realizable, "{}", r.to_structured());
        prop_assert_eq!(fixed.stats.winning_states, sifted.stats.winning_states);
        prop_assert!(sifted_regions.is_some(), "no regions counted");
        prop_assert_eq!(fixed_regions, sifted_regions);
        if let Some(cs) = &sifted.counter_strategy {
            check_counter_strategy(&spec, cs, semantics)
                .map_err(|e| TestCaseError::fail(format!("sifted counter-strategy: {e}")))?;
        } else if !sifted.realizable {
            return Err(TestCaseError::fail("unrealizable but no counter-strategy"));
        }
        if sifted.realizable {
            let with = SolveOptions {
                strategy: true,
                ..opts.clone()
            };
            let (st, _) = bdd::solve_reordering(&spec, &with, bdd::Reordering::Always)
                .map_err(|e| TestCaseError::fail(e.to_string()))?;
            let st = st
                .strategy
                .ok_or_else(|| TestCaseError::fail("no strategy"))?;
            check_strategy(&spec, &st, semantics)
                .map_err(|e| TestCaseError::fail(format!("sifted strategy: {e}")))?;
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 25, ..ProptestConfig::default() })]

    /// Sifting after every operation costs a collection and a pass per operation:
    /// fewer, default-sized specs.
    #[test]
    fn sifting_after_every_operation_changes_no_answer(
        r in random::strategy(GenConfig::default())
    ) {
        reordering_agrees(&r)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Larger specs, fewer of them.
    #[test]
    fn explicit_and_bdd_agree_on_larger_random_specs(
        r in random::strategy(GenConfig { max_bits: 9, max_lines: 4, max_depth: 4, max_int: 5 })
    ) {
        check_random(&r)?;
    }
}

#[test]
fn fuzz_regressions_agree() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-regressions");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("tests/fuzz-regressions exists") {
        let p = entry.expect("readable folder").path();
        if p.extension().and_then(|e| e.to_str()) != Some("structuredslugs") {
            continue;
        }
        let spec = Spec::read_file(&p).unwrap_or_else(|e| panic!("{e}"));
        if let Err(e) = agree(&spec) {
            panic!("{}: {e}", p.display());
        }
        n += 1;
    }
    eprintln!("{n} fuzz regressions agree");
}

/// Found by the differential proptest once `check` stopped using `logic::succ`: the
/// explicit solver's strategy let the environment, from en0 = 3 with e4 (or e1, e3)
/// true, move to en0' in {1, 2} with e1', e3', e4' all false, which ENV_TRANS_HARD
/// forbids. `SplitCache` had split the clause (e1' | e3' | e4') off the component of
/// en0' and e3' (a union-find link was overwritten), so replayed products broke it.
#[test]
fn explicit_strategy_keeps_to_env_safety_on_a_comparison_spec() {
    let spec = taskrepair::spec::structured::parse(
        "[INPUT]\nen0: 1...3\ne1\ne3\ne4\n\n[OUTPUT]\n\n[ENV_TRANS_HARD]\n(((en0 > en0') & (e4' | e1')) | e3')\n",
        "<regression>",
    )
    .expect("parses");
    agree(&spec).expect("explicit and bdd agree and their strategies pass the check");
}
