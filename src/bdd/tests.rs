//! Unit tests of the BDD solver on the explicit solver's small hand-built specs (same
//! expected answers), on every manager.

use super::*;
use crate::game::InitSemantics;
use crate::spec::fixtures::small_games;
use crate::spec::Spec;

fn solve_both(s: &Spec) -> (bool, bool) {
    let mut answers = Vec::new();
    for early in [false, true] {
        for sem in [InitSemantics::Slugs, InitSemantics::Robotics] {
            let o = SolveOptions {
                semantics: sem,
                counter_strategy: !early,
                ..SolveOptions::default()
            };
            answers.push(solve(s, &o).expect("solves").realizable);
        }
    }
    assert_eq!(answers[..2], answers[2..], "early stop changed the answer");
    // The other library and Slugs' literal form of cox give the same winning region.
    for sem in [InitSemantics::Slugs, InitSemantics::Robotics] {
        let o = SolveOptions {
            semantics: sem,
            counter_strategy: true,
            ..SolveOptions::default()
        };
        let a = solve_on(Library::Oxidd, s, &o).expect("solves");
        let b = solve_on(Library::Biodivine, s, &o).expect("solves");
        assert_eq!(a.realizable, b.realizable);
        assert_eq!(a.stats.winning_states, b.stats.winning_states);
    }
    let m = Biodivine::new(s.vocab.len(), s.vocab.n_env(), Some(order::force_order(s)))
        .expect("manager");
    let mut g = Game::new(&m, s).expect("translates");
    let split = winning(&m, &g, None).expect("fixpoint").z;
    g.env_reads_next_sys = true;
    let literal = winning(&m, &g, None).expect("fixpoint").z;
    assert!(m.same(&split, &literal), "the two forms of cox differ");
    // Strategies, when realizable, pass the independent checker.
    for (k, sem) in [InitSemantics::Slugs, InitSemantics::Robotics]
        .into_iter()
        .enumerate()
    {
        if answers[k] {
            let o = SolveOptions {
                semantics: sem,
                strategy: true,
                ..SolveOptions::default()
            };
            let st = solve(s, &o).expect("solves").strategy.expect("a strategy");
            crate::check::check_strategy(s, &st, sem).expect("strategy passes the checker");
        }
    }
    (answers[0], answers[1])
}

#[test]
fn small_games_have_their_known_answers() {
    for game in small_games() {
        assert_eq!(solve_both(&game.spec), game.answers, "{}", game.name);
    }
}

#[test]
fn limits_stop_the_bdd_solver() {
    let s = &small_games()[0].spec;
    let past = SolveOptions {
        deadline: Some(crate::game::Deadline::after(
            std::time::Instant::now(),
            std::time::Duration::ZERO,
        )),
        ..SolveOptions::default()
    };
    assert!(matches!(solve(s, &past), Err(BddError::TimeLimit { .. })));
    let tiny = SolveOptions {
        max_graph_bytes: 1000,
        ..SolveOptions::default()
    };
    assert!(matches!(
        solve(s, &tiny),
        Err(BddError::NodeLimit { nodes: 0, .. })
    ));
    // A store of a few thousand nodes is too small for nothing here: the answer holds.
    let small = SolveOptions {
        max_graph_bytes: 5000 * BYTES_PER_NODE,
        ..SolveOptions::default()
    };
    assert_eq!(
        solve(s, &small).expect("solves").realizable,
        small_games()[0].answers.0
    );
}

#[test]
fn capacities_follow_the_budget() {
    assert_eq!(capacities(10, 12 << 30)[0], 1 << 16);
    assert!(capacities(40, 12 << 30)
        .iter()
        .all(|&c| c * BYTES_PER_NODE <= 12 << 30));
    assert_eq!(
        capacities(40, 100 << 20),
        vec![(100 << 20) / BYTES_PER_NODE]
    );
    assert!(capacities(40, 0).is_empty());
}
