//! Unit tests of the BDD solver on the explicit solver's small hand-built specs (same
//! expected answers), on every manager.

use super::*;
use crate::game::InitSemantics;
use crate::logic::{FormulaArena, NodeId, Vocabulary};
use crate::spec::{Line, Origin, Section, Spec};

fn spec(env: &[&str], sys: &[&str], build: impl FnOnce(&mut Spec)) -> Spec {
    let vocab = Vocabulary::new(
        env.iter().map(|s| s.to_string()),
        sys.iter().map(|s| s.to_string()),
    )
    .expect("distinct names");
    let mut s = Spec {
        vocab,
        arena: FormulaArena::new(),
        ..Spec::default()
    };
    build(&mut s);
    s
}

fn add(s: &mut Spec, sec: Section, f: NodeId) {
    s.section_mut(sec).push(Line {
        formula: f,
        origin: Origin::Generated,
    });
}

fn v(s: &mut Spec, name: &str, primed: bool) -> NodeId {
    let id = s.vocab.get(name).expect("declared");
    s.arena.var(id, primed)
}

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
fn copying_the_input_is_realizable() {
    // GF a -> GF b with b' <-> a'.
    let s = spec(&["a"], &["b"], |s| {
        let (a, b) = (v(s, "a", true), v(s, "b", true));
        let f = s.arena.iff(b, a);
        add(s, Section::SysTrans, f);
        let a0 = v(s, "a", false);
        add(s, Section::EnvLiveness, a0);
        let b0 = v(s, "b", false);
        add(s, Section::SysLiveness, b0);
    });
    assert_eq!(solve_both(&s), (true, true));
}

#[test]
fn goal_against_the_input_is_unrealizable() {
    // b' <-> a' but the system must see b and !a together infinitely often.
    let s = spec(&["a"], &["b"], |s| {
        let (a, b) = (v(s, "a", true), v(s, "b", true));
        let f = s.arena.iff(b, a);
        add(s, Section::SysTrans, f);
        let (a0, b0) = (v(s, "a", false), v(s, "b", false));
        let na = s.arena.not(a0);
        let g = s.arena.and2(b0, na);
        add(s, Section::SysLiveness, g);
    });
    assert_eq!(solve_both(&s), (false, false));
}

#[test]
fn fairness_assumption_makes_it_realizable() {
    // The system waits for a: GF a -> GF (b & a) with b free.
    let s = spec(&["a"], &["b"], |s| {
        let a0 = v(s, "a", false);
        add(s, Section::EnvLiveness, a0);
        let (a0, b0) = (v(s, "a", false), v(s, "b", false));
        let g = s.arena.and2(a0, b0);
        add(s, Section::SysLiveness, g);
    });
    assert_eq!(solve_both(&s), (true, true));
}

#[test]
fn semantics_differ_when_sys_init_leaves_outputs_free() {
    // b never changes and must be false; SYS_INIT leaves b free: only Slugs' semantics
    // (which lets the system choose b = false initially) succeeds.
    let s = spec(&["a"], &["b"], |s| {
        let (b0, b1) = (v(s, "b", false), v(s, "b", true));
        let keep = s.arena.iff(b1, b0);
        add(s, Section::SysTrans, keep);
        let b0 = v(s, "b", false);
        let nb = s.arena.not(b0);
        add(s, Section::SysLiveness, nb);
    });
    assert_eq!(solve_both(&s), (true, false));
}

#[test]
fn system_deadlock_loses_and_environment_deadlock_wins() {
    // After a' the system has no legal reply: unrealizable.
    let s = spec(&["a"], &["b"], |s| {
        let a1 = v(s, "a", true);
        let na1 = s.arena.not(a1);
        add(s, Section::SysTrans, na1);
    });
    assert_eq!(solve_both(&s), (false, false));
    // The environment has no legal move at all: realizable.
    let s = spec(&["a"], &["b"], |s| {
        add(s, Section::EnvTrans, crate::logic::FALSE);
        add(s, Section::SysLiveness, crate::logic::FALSE);
    });
    assert_eq!(solve_both(&s), (true, true));
}
