//! Unit tests of the BDD solver on the explicit solver's small hand-built specs (same
//! expected answers), on every manager.

use super::*;
use crate::solution::InitSemantics;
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
    let mut joined = Game::new(&m, s).expect("translates");
    joined.join_env_safety(&m).expect("joins");
    let joined = winning(&m, &joined, None).expect("fixpoint").z;
    assert!(m.same(&split, &joined), "joining ρe into cox changed Z");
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
        vec![1 << 20, (100 << 20) / BYTES_PER_NODE]
    );
    assert_eq!(capacities(40, 12 << 30), vec![1 << 20, 1 << 26]);
    assert_eq!(capacities(40, 40 << 20), vec![(40 << 20) / BYTES_PER_NODE]);
    assert!(capacities(40, 0).is_empty());
}

#[test]
fn both_candidate_orders_and_the_joined_cox_agree_on_a_larger_spec() {
    // 18 variables, so choose_layout probes both orders.
    let mut text = String::from("[INPUT]\nx: 0...63\nb\nd1\nd2\n[OUTPUT]\ny: 0...63\nc\ne1\ne2\n");
    text.push_str("[ENV_TRANS]\nx' <= x + 1\nx <= x' + 1\n[SYS_TRANS]\ny' <= y + 1\ny <= y' + 1\nc' <-> b\ne1' <-> d1\n");
    text.push_str("[SYS_LIVENESS]\ny = x\n[ENV_LIVENESS]\nb\n");
    let s = crate::spec::structured::parse(&text, "t.structuredslugs").expect("parses");
    assert!(s.vocab.len() > 16);
    let layout = choose_layout(&s, None).expect("layout");
    let mut answers = Vec::new();
    for pos in [
        order::force_order(&s),
        order::sys_first_order(&s),
        order::interleaved_order(&s),
        layout.pos,
    ] {
        for joint in [false, true] {
            // The counter-strategy under the worst of these orders needs between 2^18
            // and 2^20 nodes when the machine is idle; 2^20 ran out once in four full
            // runs under load (garbage is collected late), so the store has 2^22.
            let m = Oxidd::new(
                s.vocab.len(),
                s.vocab.n_env(),
                Some(pos.clone()),
                1 << 22,
                1,
            )
            .expect("manager");
            let o = SolveOptions {
                counter_strategy: true,
                ..SolveOptions::default()
            };
            let (sol, _) = solve_layout_with(&m, &s, &o, Some(joint)).expect("solves");
            answers.push((sol.realizable, sol.stats.winning_states));
        }
    }
    assert!(answers.iter().all(|a| *a == answers[0]), "{answers:?}");
    // The system can follow x (both move by at most one) and then match it.
    assert!(answers[0].0);
}

#[test]
fn a_probe_cut_by_its_deadline_resumes_to_the_layout_of_an_uncut_one() {
    let mut text = String::from("[INPUT]\nx: 0...63\nb\nd1\nd2\n[OUTPUT]\ny: 0...63\nc\ne1\ne2\n");
    text.push_str("[ENV_TRANS]\nx' <= x + 1\n[SYS_TRANS]\ny' <= y + 1\nc' <-> b\n");
    let s = crate::spec::structured::parse(&text, "t.structuredslugs").expect("parses");
    assert!(s.vocab.len() > 16);
    let mut probe = LayoutProbe::default();
    let passed = Deadline::after(std::time::Instant::now(), Duration::ZERO);
    assert_eq!(probe.run(&s, Some(passed)), Ok(Verdict::OutOfTime));
    assert!(probe.cut_after().is_some());
    let whole = choose_layout(&s, None).expect("layout");
    assert!(whole.probed_nodes.is_some());
    assert_eq!(probe.run(&s, None), Ok(Verdict::Tractable(whole)));
}

#[test]
fn small_specs_are_tractable_without_a_probe() {
    let s = &small_games()[0].spec;
    assert!(s.vocab.len() <= 16);
    let passed = Deadline::after(std::time::Instant::now(), Duration::ZERO);
    let v = LayoutProbe::default()
        .run(s, Some(passed))
        .expect("no translation");
    assert!(matches!(
        v,
        Verdict::Tractable(Layout {
            probed_nodes: None,
            ..
        })
    ));
}

#[test]
fn interleaved_order_alternates_the_bits_of_compared_integers() {
    // x and y meet bit by bit in `y = x` (and y' <= y + 1 keeps y alone); z is only
    // compared with itself, so it stays a block of its own, MSB first.
    let text = "[INPUT]\nx: 0...63\nb\nz: 0...3\n[OUTPUT]\ny: 0...63\n\
        [ENV_TRANS]\nz' <= z + 1\n[SYS_TRANS]\ny' <= y + 1\n[SYS_LIVENESS]\ny = x\n";
    let s = crate::spec::structured::parse(text, "t.structuredslugs").expect("parses");
    let pos = order::interleaved_order(&s);
    let mut sorted = pos.clone();
    sorted.sort_unstable();
    assert_eq!(
        sorted,
        (0..s.vocab.len()).collect::<Vec<_>>(),
        "a permutation"
    );
    let bits = |name: &str| {
        s.ints
            .iter()
            .find(|iv| iv.name == name)
            .expect("declared")
            .bits
            .iter()
            .map(|b| pos[b.index()])
            .collect::<Vec<_>>()
    };
    let (x, y, z) = (bits("x"), bits("y"), bits("z"));
    // x@5 y@5 x@4 y@4 ... x@0 y@0 from the top.
    for k in 0..6 {
        assert_eq!(x[k], 2 * (5 - k), "x bit {k}");
        assert_eq!(y[k], 2 * (5 - k) + 1, "y bit {k}");
    }
    // b next, then z MSB first.
    let b = s.vocab.get("b").expect("declared").index();
    assert_eq!(pos[b], 12);
    assert_eq!(z, vec![14, 13]);
}

#[test]
fn selectors_go_on_top_of_the_interleaved_order() {
    // e guards both buckets' updates (two other integers' next values, in both
    // lines that read a current value): a selector. b is read by one line of two.
    let text = "[INPUT]\nx0: 0...3\nx1: 0...3\n[OUTPUT]\ny0: 0...7\ny1: 0...7\ne: 0...1\nb\n\
        [SYS_TRANS]\ne = 0 -> y0' = x0'\ne != 0 -> y1' = y1 + x1' & (b -> y0' = y0)\n";
    let s = crate::spec::structured::parse(text, "t.structuredslugs").expect("parses");
    let top = order::selectors_first_order(&s).expect("e is a selector");
    assert_eq!(top.count, 1);
    let pos = top.pos;
    let e = s.ints.iter().find(|iv| iv.name == "e").expect("declared");
    assert_eq!(e.bits.len(), 1, "0...1 is one bit");
    assert_eq!(pos[e.bits[0].index()], 0);
    // The rest keep the interleaved order among themselves.
    let inter = order::interleaved_order(&s);
    let mut rest: Vec<usize> = (0..s.vocab.len())
        .filter(|&v| v != e.bits[0].index())
        .collect();
    rest.sort_by_key(|&v| inter[v]);
    for (k, &v) in rest.iter().enumerate() {
        assert_eq!(pos[v], k + 1, "variable {v}");
    }
    // Without a variable read by most lines there is no selector order.
    let plain = "[INPUT]\nx: 0...7\n[OUTPUT]\ny: 0...7\n\
        [SYS_TRANS]\ny' <= y + 1\n[ENV_TRANS]\nx' <= x + 1\n";
    let s = crate::spec::structured::parse(plain, "t.structuredslugs").expect("parses");
    assert_eq!(order::selectors_first_order(&s), None);
}

#[test]
fn the_probe_puts_cinderellas_choice_on_top() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/benches/classic/cinderella_n5_k2_c7_b4.structuredslugs"
    );
    let text = std::fs::read_to_string(path).expect("bundled");
    let s = crate::spec::structured::parse(&text, path).expect("parses");
    let layout = choose_layout(&s, None).expect("layout");
    let e = s.ints.iter().find(|iv| iv.name == "e").expect("declared");
    let mut top: Vec<usize> = e.bits.iter().map(|b| layout.pos[b.index()]).collect();
    top.sort_unstable();
    assert_eq!(top, (0..e.bits.len()).collect::<Vec<_>>());
    let (sol, _) = solve_layout_on(
        Library::Oxidd,
        &s,
        &SolveOptions::default(),
        Some(layout),
        Reordering::default(),
    )
    .expect("solves");
    let sol_other = solve_layout_on(
        Library::Oxidd,
        &s,
        &SolveOptions::default(),
        Some(Layout {
            pos: order::interleaved_order(&s),
            joint: None,
            probed_nodes: None,
        }),
        Reordering::default(),
    )
    .expect("solves")
    .0;
    assert!(sol.realizable, "expected.tsv: realizable");
    assert_eq!(sol.realizable, sol_other.realizable);
    assert_eq!(sol.stats.winning_states, sol_other.stats.winning_states);
}

#[test]
fn compiled_integers_are_ordered_as_declared_ones() {
    // Slugs' compiler's output for `x: 0...3`, `y: 0...3`, `b`, with `y' = x`:
    // the same variables in the same order, the integers only as named bits.
    let structured = "[INPUT]\nx: 0...3\nb\n[OUTPUT]\ny: 0...3\n\
        [SYS_TRANS]\ny' = x\n[ENV_TRANS]\nb' -> x' = x\n";
    let compiled = "[INPUT]\nx@0.0.3\nx@1\nb\n\n[OUTPUT]\ny@0.0.3\ny@1\n\n\
        [SYS_TRANS]\n& ! ^ y@0.0.3' x@0.0.3 ! ^ y@1' x@1\n\
        [ENV_TRANS]\n| ! b' & ! ^ x@0.0.3' x@0.0.3 ! ^ x@1' x@1\n";
    let s = crate::spec::structured::parse(structured, "t.structuredslugs").expect("parses");
    let c = crate::spec::slugsin::parse(compiled, "t.slugsin").expect("parses");
    assert!(c.ints.is_empty(), "a .slugsin file declares no integers");
    let names =
        |spec: &Spec| -> Vec<String> { spec.vocab.iter().map(|(_, v)| v.name.clone()).collect() };
    assert_eq!(names(&s).len(), names(&c).len());
    assert_eq!(order::interleaved_order(&s), order::interleaved_order(&c));
    assert_eq!(
        order::selectors_first_order(&s),
        order::selectors_first_order(&c)
    );
    // x and y meet bit by bit: x@1 y@1 x@0 y@0 from the top, then b.
    assert_eq!(order::interleaved_order(&c), vec![2, 0, 4, 3, 1]);
}
