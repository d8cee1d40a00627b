//! Unit tests of the explicit solver on small hand-built specs.

use super::*;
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
    let mut o = SolveOptions {
        strategy: true,
        counter_strategy: true,
        ..SolveOptions::default()
    };
    let a = solve(s, &o).expect("solves").realizable;
    o.semantics = InitSemantics::Robotics;
    let b = solve(s, &o).expect("solves").realizable;
    (a, b)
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

#[test]
fn state_limit_is_an_error_not_a_crash() {
    let names: Vec<String> = (0..12).map(|i| format!("x{i}")).collect();
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let s = spec(&refs, &["b"], |_| {});
    let o = SolveOptions {
        max_states: 100,
        ..SolveOptions::default()
    };
    match solve(&s, &o) {
        Err(GameError::StateLimit { limit, .. }) => assert_eq!(limit, 100),
        other => panic!("expected a state-limit error, got {other:?}"),
    }
}

#[test]
fn time_limit_stops_exploration_and_keeps_the_counts() {
    // 2^20 environment moves from every state: far more than a passed deadline allows.
    let names: Vec<String> = (0..20).map(|i| format!("x{i}")).collect();
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let s = spec(&refs, &["b"], |_| {});
    let o = SolveOptions {
        deadline: Some(Deadline::after(
            std::time::Instant::now(),
            std::time::Duration::ZERO,
        )),
        ..SolveOptions::default()
    };
    match solve(&s, &o) {
        Err(GameError::TimeLimit { states, limit, .. }) => {
            assert!(states >= 1);
            assert_eq!(limit, std::time::Duration::ZERO);
        }
        other => panic!("expected a time-limit error, got {other:?}"),
    }
    let shown = solve(&s, &o).unwrap_err().to_string();
    assert!(shown.starts_with("time limit reached while "), "{shown}");
}

#[test]
fn generous_time_limit_changes_nothing() {
    let s = spec(&["a"], &["b"], |s| {
        let (bn, an) = (v(s, "b", true), v(s, "a", true));
        let f = s.arena.iff(bn, an);
        add(s, Section::SysTrans, f);
        let b = v(s, "b", false);
        add(s, Section::SysLiveness, b);
    });
    let free = solve(&s, &SolveOptions::default()).expect("solves");
    let o = SolveOptions {
        deadline: Some(Deadline::after(
            std::time::Instant::now(),
            std::time::Duration::from_secs(600),
        )),
        ..SolveOptions::default()
    };
    let limited = solve(&s, &o).expect("solves");
    assert_eq!(free.realizable, limited.realizable);
    assert_eq!(free.stats.states, limited.stats.states);
}

#[test]
fn memory_limit_covers_initial_states() {
    // 2^16 initial states and no transitions needed to exceed a tiny budget.
    let names: Vec<String> = (0..16).map(|i| format!("x{i}")).collect();
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let s = spec(&refs, &[], |_| {});
    let o = SolveOptions {
        max_graph_bytes: 1000,
        ..SolveOptions::default()
    };
    match solve(&s, &o) {
        Err(GameError::MemoryLimit { edges: 0, .. }) => {}
        other => panic!("expected a memory-limit error, got {other:?}"),
    }
}

#[test]
fn many_variables_do_not_overflow_the_stack() {
    // The initial-state enumerator used to recurse once per variable; with 200,000
    // inputs that overflows a test thread's 2 MiB stack. One initial state, one move.
    let names: Vec<String> = (0..200_000).map(|i| format!("x{i}")).collect();
    let refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let s = spec(&refs, &["b"], |s| {
        for i in 0..200_000 {
            let name = format!("x{i}");
            let x = v(s, &name, false);
            let nx = s.arena.not(x);
            add(s, Section::EnvInit, nx);
            let xn = v(s, &name, true);
            let nxn = s.arena.not(xn);
            add(s, Section::EnvTrans, nxn);
        }
    });
    let sol = solve(&s, &SolveOptions::default()).expect("solves");
    assert!(sol.realizable);
    assert_eq!(sol.stats.states, 2);
}

#[test]
fn deep_formulas_solve_on_a_small_stack() {
    // 100,000-deep chains of every connective, as the prefix readers build them: the
    // solver (CNF conversion has a depth budget, everything else is iterative) must not
    // overflow a test thread's 2 MiB stack.
    type Build = fn(&mut FormulaArena, NodeId, NodeId) -> NodeId;
    let builders: [(&str, Build); 6] = [
        ("and", |a, x, f| a.and2(x, f)),
        ("or", |a, x, f| a.or2(f, x)),
        ("xor", |a, x, f| a.xor(x, f)),
        ("iff", |a, x, f| a.iff(f, x)),
        ("implies", |a, x, f| a.implies(x, f)),
        ("not-and", |a, x, f| {
            let g = a.and2(x, f);
            a.not(g)
        }),
    ];
    for (name, build) in builders {
        let s = spec(&["a"], &["b"], |s| {
            let a = v(s, "a", true);
            let mut f = v(s, "b", true);
            for _ in 0..100_000 {
                f = build(&mut s.arena, a, f);
            }
            add(s, Section::SysTrans, f);
        });
        let sol = solve(&s, &SolveOptions::default());
        assert!(sol.is_ok(), "{name}: {sol:?}");
    }
}
