//! Unit tests of the explicit solver on small hand-built specs.

use super::*;
use crate::logic::{FormulaArena, NodeId};
use crate::spec::{Section, Spec};

use crate::spec::fixtures::{add, small_games, spec, v};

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
fn small_games_have_their_known_answers() {
    for game in small_games() {
        assert_eq!(solve_both(&game.spec), game.answers, "{}", game.name);
    }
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

/// Every field of two graphs, compared one by one (the graph has no `PartialEq`: its
/// state index is a hash table).
fn same_graph(a: &Graph, b: &Graph) -> bool {
    a.n_states() == b.n_states()
        && (0..a.n_states() as u32).all(|s| a.states.get(s) == b.states.get(s))
        && a.state_choices == b.state_choices
        && a.choice_state == b.choice_state
        && a.choice_set == b.choice_set
        && a.set_move == b.set_move
        && a.set_entries == b.set_entries
        && a.entry_target == b.entry_target
        && a.set_users == b.set_users
        && a.rev_entries == b.rev_entries
        && a.assumptions == b.assumptions
        && a.guarantees == b.guarantees
}

fn example(name: &str, text: &str) -> Spec {
    crate::spec::structured::parse(text, name).expect("bundled example parses")
}

/// Exploration on one thread and on two, in chunks of 1, 7 and 4096 states, gives the
/// same graph (state ids, reply sets, labels) and the same answers.
#[test]
fn parallel_exploration_equals_serial() {
    let mut specs: Vec<Spec> = small_games().into_iter().map(|g| g.spec).collect();
    specs.push(example(
        "pickplace_2x3",
        include_str!("../../datasets/examples/pickplace_2x3.structuredslugs"),
    ));
    specs.push(example(
        "patrol",
        include_str!("../../datasets/examples/patrol.structuredslugs"),
    ));
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .expect("thread pool")
    };
    let (one, two) = (pool(1), pool(2));
    for spec in &specs {
        let serial = one
            .install(|| explore::explore_chunked(spec, 1 << 20, 1 << 30, None, 4096))
            .expect("explores");
        assert!(serial.n_states() > 0);
        for chunk in [1, 7, 4096] {
            let par = two
                .install(|| explore::explore_chunked(spec, 1 << 20, 1 << 30, None, chunk))
                .expect("explores");
            assert!(same_graph(&serial, &par), "chunk {chunk}");
        }
        let a = one.install(|| solve_both(spec));
        let b = two.install(|| solve_both(spec));
        assert_eq!(a, b);
    }
}

/// `n` random specs of up to 8 bits (seeds 0..n), named by their seed.
fn random_specs(n: u64) -> Vec<(String, Spec)> {
    (0..n)
        .map(|seed| {
            let cfg = crate::spec::random::GenConfig {
                max_bits: 8,
                ..Default::default()
            };
            let r = crate::spec::random::generate(seed, &cfg);
            let s = r.to_spec().expect("random specs parse");
            (format!("random seed {seed}"), s)
        })
        .collect()
}

/// Everything a solve decides, as text: the answer, the winning-state count, the
/// strategy or counter-strategy JSON, and the fixpoint's winning set and history.
fn solve_fingerprint(s: &Spec) -> String {
    let o = SolveOptions {
        strategy: true,
        counter_strategy: true,
        ..SolveOptions::default()
    };
    let sol = solve(s, &o).expect("solves");
    let g = graph::explore(s, 1 << 22, 1 << 32).expect("explores");
    let w = fixpoint::winning(&g);
    let sets: Vec<Vec<usize>> = w.history.iter().map(|h| h.iter().collect()).collect();
    format!(
        "{} {} {:?} {:?} {:?} {:?} {:?} {}",
        sol.realizable,
        sol.stats.winning_states,
        sol.strategy.map(|s| s.to_json()),
        sol.counter_strategy.map(|c| c.to_json()),
        sets,
        w.removed_at,
        w.blocked_goal,
        w.visits,
    )
}

/// The parallel attractor (every removal round on two threads, atomic counters) gives
/// bit for bit what the serial one gives: winning sets, the fixpoint's history and
/// bookkeeping, strategies and counter-strategies, even the work count; on random
/// specs and on a skill game.
#[test]
fn parallel_attractors_equal_serial() {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    let mut specs = random_specs(40);
    let text = include_str!("../../datasets/examples/pickplace_2x3.structuredslugs");
    specs.push((
        "pickplace_2x3".into(),
        crate::spec::structured::parse(text, "pickplace_2x3").expect("bundled example"),
    ));
    // Conformance instances (skipped when the shared folder is missing).
    let shared = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/conformance");
    for file in [
        "skill-families/pickplace_3x5.structuredslugs",
        "skill-families/pickplace_3x4_unreal.structuredslugs",
        "families/moving_obstacle_8x8_1glitches.structuredslugs",
    ] {
        let path = shared.join(file);
        if path.is_file() {
            specs.push((
                file.into(),
                Spec::read_file(&path).expect("conformance spec parses"),
            ));
        }
    }
    // Recycling the previous outer iteration's X changes the work, not the answer.
    for (name, s) in specs.iter().filter(|(n, _)| n.contains("moving_obstacle")) {
        let strip = |f: String| f[..f.rfind(' ').unwrap_or(f.len())].to_string();
        fixpoint::set_recycling(false);
        let fresh = strip(solve_fingerprint(s));
        fixpoint::set_recycling(true);
        assert_eq!(fresh, strip(solve_fingerprint(s)), "{name}: recycling");
    }
    for (name, s) in &specs {
        fixpoint::set_parallel_frontier(usize::MAX);
        let serial = one.install(|| solve_fingerprint(s));
        fixpoint::set_parallel_frontier(1);
        let parallel = two.install(|| solve_fingerprint(s));
        fixpoint::set_parallel_frontier(fixpoint::PAR_FRONTIER);
        assert_eq!(serial, parallel, "{name}");
    }
}

/// μY keeps each assumption's starting counters from one ring to the next and skips
/// the ring after Y holds every state; every ring's X_i must still be the νX computed
/// afresh from that ring's Y, on random specs (both outer iterates: every state and
/// the winning region) and on a skill game.
#[test]
fn rings_equal_fresh_fixpoints() {
    let mut specs = random_specs(40);
    specs.push((
        "pickplace_2x3".into(),
        example(
            "pickplace_2x3",
            include_str!("../../datasets/examples/pickplace_2x3.structuredslugs"),
        ),
    ));
    let mut rings_seen = 0;
    for (name, s) in &specs {
        let g = graph::explore(s, 1 << 20, 1 << 30).expect("explores");
        let winning = fixpoint::winning(&g).z;
        for z in [bitset::BitSet::full(g.n_states()), winning] {
            for goal in 0..g.guarantees.len() {
                let (y, rings) = fixpoint::mu_y(&g, &z, goal, true);
                for (r, ring) in rings.iter().enumerate() {
                    rings_seen += 1;
                    for (i, x) in ring.x.iter().enumerate() {
                        let fresh = fixpoint::nu_x(&g, &z, &ring.y, goal, i);
                        assert_eq!(*x, fresh, "{name}: goal {goal}, ring {r}, assumption {i}");
                    }
                }
                let last = rings.last().expect("μY has a ring");
                assert_eq!(last.y, y, "{name}: the last ring confirms Y");
            }
        }
    }
    assert!(rings_seen > 100, "only {rings_seen} rings checked");
}
