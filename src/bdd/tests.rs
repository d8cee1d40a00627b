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
