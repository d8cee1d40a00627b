//! The BDD backend's counter-strategies pass the independent checker on the small
//! hand-built games, on both BDD libraries, and stop at the state limit.

use super::super::{solve, solve_on, BddError, Library};
use crate::check::check_counter_strategy;
use crate::solution::{CounterStrategy, InitSemantics, SolveOptions};
use crate::spec::fixtures::small_games;
use crate::spec::Spec;

const BOTH: [InitSemantics; 2] = [InitSemantics::Slugs, InitSemantics::Robotics];

fn opts(semantics: InitSemantics) -> SolveOptions {
    SolveOptions {
        semantics,
        counter_strategy: true,
        ..SolveOptions::default()
    }
}

/// The counter-strategy of an unrealizable `spec` on `lib`, checked.
fn checked(spec: &Spec, lib: Library, sem: InitSemantics) -> CounterStrategy {
    let sol = solve_on(lib, spec, &opts(sem)).expect("solves");
    assert!(!sol.realizable, "expected unrealizable");
    let cs = sol.counter_strategy.expect("a counter-strategy");
    if let Err(e) = check_counter_strategy(spec, &cs, sem) {
        panic!("{lib:?} {sem:?}: {e}\n{}", cs.to_json());
    }
    cs
}

fn parse(text: &str) -> Spec {
    crate::spec::structured::parse(text, "t.structuredslugs").expect("parses")
}

#[test]
fn small_games_counter_strategies_pass_the_checker() {
    let mut checked_any = 0;
    for game in small_games() {
        let (slugs, robotics) = game.answers;
        for (sem, realizable) in BOTH.into_iter().zip([slugs, robotics]) {
            if realizable {
                let sol = solve(&game.spec, &opts(sem)).expect("solves");
                assert!(
                    sol.realizable && sol.counter_strategy.is_none(),
                    "{}",
                    game.name
                );
                continue;
            }
            let a = checked(&game.spec, Library::Oxidd, sem);
            let b = checked(&game.spec, Library::Biodivine, sem);
            // The same construction on either library picks the same moves.
            assert_eq!(a, b, "{} {sem:?}", game.name);
            checked_any += 1;
        }
    }
    assert!(checked_any >= 3, "only {checked_any} unrealizable cases");
}

#[test]
fn an_input_without_initial_reply_is_an_initial_dead_end() {
    // With a, no initial b exists; without a, b is false and nothing else is asked.
    let s = parse("[INPUT]\na\n[OUTPUT]\nb\n[SYS_INIT]\na -> b\n!b\n");
    let cs = checked(&s, Library::Oxidd, InitSemantics::Slugs);
    assert_eq!(cs.initial.len(), 1);
    let start = &cs.nodes[cs.initial[0] as usize];
    assert!(start.dead_end && start.state == vec![1], "{}", cs.to_json());
    // Under the robotics semantics only a = b = 0 starts, and it wins.
    let sol = solve(&s, &opts(InitSemantics::Robotics)).expect("solves");
    assert!(sol.realizable && sol.counter_strategy.is_none());
}

#[test]
fn a_move_without_reply_leads_to_a_dead_end() {
    // After a' the system must make b' both true and false.
    let s = parse("[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\na' -> b'\na' -> !b'\n");
    for sem in BOTH {
        let cs = checked(&s, Library::Oxidd, sem);
        let dead: Vec<_> = cs.nodes.iter().filter(|n| n.dead_end).collect();
        assert!(!dead.is_empty(), "{sem:?}: no dead end");
        assert!(
            dead.iter().all(|n| n.state == vec![1]),
            "{sem:?}: dead end not at a'"
        );
    }
}

#[test]
fn the_environment_cycles_through_every_assumption_while_blocking_a_goal() {
    // The environment must keep visiting a and c; the system's goal needs b when a
    // holds, but b can only follow a one step late, and the environment keeps a for
    // one step only: two assumptions, two goals, so the memory moves.
    let s = parse(
        "[INPUT]\na\nc\n[OUTPUT]\nb\nd\n[ENV_TRANS]\na -> !a'\n[SYS_TRANS]\nb' <-> a\nd' <-> c\n\
         [ENV_LIVENESS]\na\nc\n[SYS_LIVENESS]\nd\na & b\n",
    );
    for sem in BOTH {
        let cs = checked(&s, Library::Oxidd, sem);
        assert!(
            cs.nodes.iter().any(|n| n.assumption == 1),
            "{sem:?}: never pursues c"
        );
        assert!(
            cs.nodes.iter().all(|n| n.guarantee == 1),
            "{sem:?}: blocks d?"
        );
    }
}

#[test]
fn a_counter_strategy_beyond_max_states_stops_at_the_limit() {
    // Eight free outputs: every move has 256 replies.
    let s = parse("[INPUT]\na\n[OUTPUT]\ny: 0...255\nb\n[SYS_TRANS]\na' -> b'\na' -> !b'\n");
    let tight = SolveOptions {
        max_states: 100,
        ..opts(InitSemantics::Slugs)
    };
    assert!(matches!(
        solve(&s, &tight),
        Err(BddError::StateLimit { limit: 100 })
    ));
    let roomy = SolveOptions {
        max_states: 10_000,
        ..opts(InitSemantics::Slugs)
    };
    let cs = solve(&s, &roomy)
        .expect("solves")
        .counter_strategy
        .expect("a counter-strategy");
    assert!(cs.nodes.len() > 100);
    check_counter_strategy(&s, &cs, InitSemantics::Slugs).expect("passes the checker");
}
