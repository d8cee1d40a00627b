//! Differential tests of [`FastEnumerator`] against the reference enumerator, and a
//! skill-game-shaped stress test.

use super::*;
use crate::logic::enumerate::{Enumerator, Target, Workspace};
use proptest::prelude::*;
use std::time::Instant;

/// All solutions of the reference, sorted.
fn reference(
    arena: &FormulaArena,
    conj: &[NodeId],
    order: &[VarId],
    words: usize,
    fixed: &[u64],
    base: &[u64],
) -> Vec<Vec<u64>> {
    let e = Enumerator::new(arena, conj, order.to_vec(), Target::Next, words);
    let mut out = Vec::new();
    e.for_each(fixed, base, &mut Workspace::default(), &mut |s| {
        out.push(s.to_vec());
        true
    });
    out.sort();
    out
}

/// All solutions of the fast enumerator, in production order.
fn fast(e: &FastEnumerator, ws: &mut FastWorkspace, fixed: &[u64], base: &[u64]) -> Vec<Vec<u64>> {
    let mut out = Vec::new();
    e.for_each(fixed, base, ws, &mut |s| {
        out.push(s.to_vec());
        true
    });
    out
}

/// A random formula over `n` variables (current and next).
#[derive(Clone, Debug)]
enum Expr {
    Const(bool),
    Var(u32, bool),
    Not(Box<Expr>),
    And(Vec<Expr>),
    Or(Vec<Expr>),
    Xor(Box<Expr>, Box<Expr>),
    Iff(Box<Expr>, Box<Expr>),
    Implies(Box<Expr>, Box<Expr>),
}

fn expr(n: u32) -> impl Strategy<Value = Expr> {
    let leaf = prop_oneof![
        1 => any::<bool>().prop_map(Expr::Const),
        8 => (0..n, any::<bool>()).prop_map(|(v, p)| Expr::Var(v, p)),
    ];
    leaf.prop_recursive(4, 24, 4, |inner| {
        prop_oneof![
            inner.clone().prop_map(|e| Expr::Not(Box::new(e))),
            prop::collection::vec(inner.clone(), 2..4).prop_map(Expr::And),
            prop::collection::vec(inner.clone(), 2..4).prop_map(Expr::Or),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Expr::Xor(Box::new(a), Box::new(b))),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Expr::Iff(Box::new(a), Box::new(b))),
            (inner.clone(), inner).prop_map(|(a, b)| Expr::Implies(Box::new(a), Box::new(b))),
        ]
    })
}

fn build(a: &mut FormulaArena, e: &Expr) -> NodeId {
    match e {
        Expr::Const(b) => a.constant(*b),
        Expr::Var(v, p) => a.var(VarId(*v), *p),
        Expr::Not(x) => {
            let x = build(a, x);
            a.not(x)
        }
        Expr::And(xs) => {
            let xs: Vec<_> = xs.iter().map(|x| build(a, x)).collect();
            a.and(xs)
        }
        Expr::Or(xs) => {
            let xs: Vec<_> = xs.iter().map(|x| build(a, x)).collect();
            a.or(xs)
        }
        Expr::Xor(x, y) => {
            let (x, y) = (build(a, x), build(a, y));
            a.xor(x, y)
        }
        Expr::Iff(x, y) => {
            let (x, y) = (build(a, x), build(a, y));
            a.iff(x, y)
        }
        Expr::Implies(x, y) => {
            let (x, y) = (build(a, x), build(a, y));
            a.implies(x, y)
        }
    }
}

const N: u32 = 7;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    #[test]
    fn succ_matches_reference(
        exprs in prop::collection::vec(expr(N), 0..6),
        fixed in any::<u64>(),
        base in any::<u64>(),
        in_order in prop::collection::vec(any::<bool>(), N as usize),
        keys in prop::collection::vec(any::<u32>(), N as usize),
    ) {
        let mut arena = FormulaArena::new();
        let conj: Vec<NodeId> = exprs.iter().map(|e| build(&mut arena, e)).collect();
        let mut order: Vec<VarId> = (0..N).filter(|&v| in_order[v as usize]).map(VarId).collect();
        order.sort_by_key(|v| keys[v.index()]);
        let mask = (1u64 << N) - 1;
        let (fixed, base) = ([fixed & mask], [base & mask]);
        let want = reference(&arena, &conj, &order, 1, &fixed, &base);
        let e = FastEnumerator::new(&arena, &conj, order.clone(), 1, N as usize);
        let mut ws = FastWorkspace::default();
        // The rarer compiled forms give the same answer: masks everywhere, and no CNF.
        for (small_fixed, use_cnf, min_amo) in [(0, true, 2), (SMALL_FIXED, true, 3), (SMALL_FIXED, false, 2)] {
            let t = Tuning { small_fixed, use_cnf, min_amo };
            let other = FastEnumerator::build(&arena, &conj, order.clone(), 1, N as usize, t);
            let mut got = fast(&other, &mut ws, &fixed, &base);
            got.sort();
            prop_assert_eq!(&got, &want, "with {:?}", t);
        }
        let mut got = fast(&e, &mut ws, &fixed, &base);
        let n = got.len();
        got.sort();
        got.dedup();
        prop_assert_eq!(n, got.len(), "duplicate solutions");
        prop_assert_eq!(&got, &want);
        // The workspace is reusable: a second call gives the same answer.
        let mut again = fast(&e, &mut ws, &fixed, &base);
        again.sort();
        prop_assert_eq!(&again, &want);
        // Early stop after the first solution.
        let mut calls = 0;
        let done = e.for_each(&fixed, &base, &mut ws, &mut |_| { calls += 1; false });
        prop_assert_eq!(done, want.is_empty());
        prop_assert_eq!(calls, want.len().min(1));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Variables spread over three words (slot offsets, masks across word boundaries).
    #[test]
    fn succ_matches_reference_multiword(
        exprs in prop::collection::vec(expr(N), 0..6),
        fixed in prop::collection::vec(any::<u64>(), 3),
        base in prop::collection::vec(any::<u64>(), 3),
        in_order in prop::collection::vec(any::<bool>(), N as usize),
        small_fixed in 0usize..3,
        min_amo in 2usize..4,
    ) {
        const STRIDE: u32 = 29;
        let n_vars = ((N - 1) * STRIDE + 1) as usize;
        let words = n_vars.div_ceil(64);
        let mut arena = FormulaArena::new();
        let spread: Vec<Expr> = exprs.iter().map(|e| respace(e, STRIDE)).collect();
        let conj: Vec<NodeId> = spread.iter().map(|e| build(&mut arena, e)).collect();
        let order: Vec<VarId> =
            (0..N).filter(|&v| in_order[v as usize]).map(|v| VarId(v * STRIDE)).collect();
        let mut fixed = fixed;
        let mut base = base;
        fixed[words - 1] &= (1u64 << (n_vars % 64)) - 1;
        base[words - 1] &= (1u64 << (n_vars % 64)) - 1;
        let want = reference(&arena, &conj, &order, words, &fixed, &base);
        let t = Tuning { small_fixed, use_cnf: true, min_amo };
        let e = FastEnumerator::build(&arena, &conj, order, words, n_vars, t);
        let mut got = fast(&e, &mut FastWorkspace::default(), &fixed, &base);
        got.sort();
        prop_assert_eq!(got, want);
    }
}

/// The same formula with variable `v` renamed to `v * stride`.
fn respace(e: &Expr, stride: u32) -> Expr {
    let r = |x: &Expr| Box::new(respace(x, stride));
    match e {
        Expr::Const(b) => Expr::Const(*b),
        Expr::Var(v, p) => Expr::Var(v * stride, *p),
        Expr::Not(x) => Expr::Not(r(x)),
        Expr::And(xs) => Expr::And(xs.iter().map(|x| respace(x, stride)).collect()),
        Expr::Or(xs) => Expr::Or(xs.iter().map(|x| respace(x, stride)).collect()),
        Expr::Xor(x, y) => Expr::Xor(r(x), r(y)),
        Expr::Iff(x, y) => Expr::Iff(r(x), r(y)),
        Expr::Implies(x, y) => Expr::Implies(r(x), r(y)),
    }
}

#[test]
fn succ_large_xor_falls_back_to_general() {
    // A parity over 16 next variables has 2^15 CNF clauses: over budget, so general.
    let mut arena = FormulaArena::new();
    let vs: Vec<NodeId> = (0..16).map(|v| arena.var(VarId(v), true)).collect();
    let mut parity = vs[0];
    for &v in &vs[1..] {
        parity = arena.xor(parity, v);
    }
    let c0 = arena.var(VarId(16), false);
    let clause = arena.or2(c0, vs[3]);
    let conj = [parity, clause];
    let order: Vec<VarId> = (0..16).map(VarId).collect();
    let e = FastEnumerator::new(&arena, &conj, order.clone(), 1, 17);
    assert_eq!(e.stats().general, 1);
    let mut ws = FastWorkspace::default();
    for cur in [0u64, 1 << 16] {
        let want = reference(&arena, &conj, &order, 1, &[cur], &[0]);
        let mut got = fast(&e, &mut ws, &[cur], &[0]);
        got.sort();
        assert_eq!(got, want);
        assert_eq!(want.len(), if cur == 0 { 1 << 14 } else { 1 << 15 });
    }
}

#[test]
fn succ_empty_and_constant_sets() {
    let mut arena = FormulaArena::new();
    let order = vec![VarId(0), VarId(1)];
    let e = FastEnumerator::new(&arena, &[], order.clone(), 1, 2);
    let mut ws = FastWorkspace::default();
    assert_eq!(fast(&e, &mut ws, &[0], &[0]).len(), 4);
    let f = arena.ff();
    let e = FastEnumerator::new(&arena, &[f], order.clone(), 1, 2);
    assert!(fast(&e, &mut ws, &[0], &[0]).is_empty());
    let e = FastEnumerator::new(&arena, &[], Vec::new(), 1, 2);
    assert_eq!(fast(&e, &mut ws, &[0], &[3]), vec![vec![3]]);
}

/// Every formula of a skill-game-shaped spec, plus its variables.
struct Skill {
    arena: FormulaArena,
    env_trans: Vec<NodeId>,
    sys_trans: Vec<NodeId>,
    env_vars: Vec<VarId>,
    sys_vars: Vec<VarId>,
    words: usize,
    n_vars: usize,
    /// Location variable of object `o` at location `l`.
    loc: Vec<Vec<VarId>>,
    /// (object, from, to) of each skill, in the order of `sys_vars`.
    skills: Vec<(usize, usize, usize)>,
}

/// `objects` objects on `locs` locations, one skill per (object, from, to): env vars are
/// the locations, sys vars the skills (`objects * locs * (locs - 1)` of them).
fn skill_game(objects: usize, locs: usize) -> Skill {
    let mut arena = FormulaArena::new();
    let mut loc = Vec::new();
    let mut next = 0u32;
    for _ in 0..objects {
        loc.push(
            (0..locs)
                .map(|_| {
                    next += 1;
                    VarId(next - 1)
                })
                .collect::<Vec<_>>(),
        );
    }
    let env_vars: Vec<VarId> = (0..next).map(VarId).collect();
    let mut skills = Vec::new();
    for o in 0..objects {
        for a in 0..locs {
            for b in 0..locs {
                if a != b {
                    skills.push((o, a, b));
                }
            }
        }
    }
    let sys_vars: Vec<VarId> = (0..skills.len() as u32).map(|i| VarId(next + i)).collect();
    let n_vars = env_vars.len() + sys_vars.len();
    let words = n_vars.div_ceil(64).max(1);
    let mut env_trans = Vec::new();
    // Exactly one location per object.
    for row in &loc {
        let vs: Vec<_> = row.iter().map(|&v| arena.var(v, true)).collect();
        env_trans.push(arena.or(vs.clone()));
        for i in 0..locs {
            for j in i + 1..locs {
                let both = arena.and2(vs[i], vs[j]);
                env_trans.push(arena.not(both));
            }
        }
    }
    // Effects: a skill moves its object and keeps the others in place.
    let keep = |arena: &mut FormulaArena, v: VarId| {
        let (c, n) = (arena.var(v, false), arena.var(v, true));
        arena.iff(c, n)
    };
    for (k, &(o, a, b)) in skills.iter().enumerate() {
        let m = arena.var(sys_vars[k], false);
        let to = arena.var(loc[o][b], true);
        let from = arena.var(loc[o][a], true);
        let nfrom = arena.not(from);
        let mut parts = vec![to, nfrom];
        for (p, row) in loc.iter().enumerate() {
            if p != o {
                for &v in row {
                    parts.push(keep(&mut arena, v));
                }
            }
        }
        let effect = arena.and(parts);
        env_trans.push(arena.implies(m, effect));
    }
    // Frame axiom: no skill, nothing moves.
    let idle: Vec<_> = sys_vars
        .iter()
        .map(|&m| {
            let v = arena.var(m, false);
            arena.not(v)
        })
        .collect();
    let idle = arena.and(idle);
    let all_keep: Vec<_> = env_vars.iter().map(|&v| keep(&mut arena, v)).collect();
    let all_keep = arena.and(all_keep);
    env_trans.push(arena.implies(idle, all_keep));

    let mut sys_trans = Vec::new();
    // Preconditions: the object is at `from` and `to` is free.
    for (k, &(o, a, b)) in skills.iter().enumerate() {
        let mut pre = vec![arena.var(loc[o][a], true)];
        for (p, row) in loc.iter().enumerate() {
            if p != o {
                let v = arena.var(row[b], true);
                pre.push(arena.not(v));
            }
        }
        let pre = arena.and(pre);
        let npre = arena.not(pre);
        let m = arena.var(sys_vars[k], true);
        let nm = arena.not(m);
        sys_trans.push(arena.implies(npre, nm));
    }
    // At most one skill: m_k' -> !(m_{k+1}' | ... | m_n').
    for k in 0..sys_vars.len().saturating_sub(1) {
        let m = arena.var(sys_vars[k], true);
        let rest: Vec<_> = sys_vars[k + 1..]
            .iter()
            .map(|&v| arena.var(v, true))
            .collect();
        let any = arena.or(rest);
        let none = arena.not(any);
        sys_trans.push(arena.implies(m, none));
    }
    Skill {
        arena,
        env_trans,
        sys_trans,
        env_vars,
        sys_vars,
        words,
        n_vars,
        loc,
        skills,
    }
}

/// A state with object `o` at location `o`, skill `active` on (if any).
fn skill_state(g: &Skill, active: Option<usize>) -> Vec<u64> {
    let mut s = vec![0u64; g.words];
    for (o, row) in g.loc.iter().enumerate() {
        set_bit(&mut s, row[o].index(), true);
    }
    if let Some(k) = active {
        set_bit(&mut s, g.sys_vars[k].index(), true);
    }
    s
}

#[test]
fn succ_skill_game_matches_reference_and_is_fast() {
    // 5 objects on 10 locations: 50 env and 450 sys variables, as pickplace_5x10.
    let g = skill_game(5, 10);
    assert_eq!(g.sys_vars.len(), 450);
    let env_fast = FastEnumerator::new(
        &g.arena,
        &g.env_trans,
        g.env_vars.clone(),
        g.words,
        g.n_vars,
    );
    let sys_fast = FastEnumerator::new(
        &g.arena,
        &g.sys_trans,
        g.sys_vars.clone(),
        g.words,
        g.n_vars,
    );
    eprintln!("env stats {:?}", env_fast.stats());
    eprintln!("sys stats {:?}", sys_fast.stats());
    assert_eq!(env_fast.stats().general, 0);
    assert_eq!(sys_fast.stats().general, 0);
    let env_ref = Enumerator::new(
        &g.arena,
        &g.env_trans,
        g.env_vars.clone(),
        Target::Next,
        g.words,
    );
    let sys_ref = Enumerator::new(
        &g.arena,
        &g.sys_trans,
        g.sys_vars.clone(),
        Target::Next,
        g.words,
    );
    let mut ws = FastWorkspace::default();
    let mut rws = Workspace::default();

    // Idle state and a state with a skill moving object 0 from 0 to 1 (legal: 1 is free).
    let moving = g.skills.iter().position(|&s| s == (0, 0, 1)).unwrap();
    for active in [None, Some(moving)] {
        let cur = skill_state(&g, active);
        let zero = vec![0u64; g.words];
        let want_env = reference(&g.arena, &g.env_trans, &g.env_vars, g.words, &cur, &zero);
        let mut got_env = fast(&env_fast, &mut ws, &cur, &zero);
        got_env.sort();
        assert_eq!(got_env, want_env);
        assert_eq!(want_env.len(), 1);
        let xn = &want_env[0];
        let want_sys = reference(&g.arena, &g.sys_trans, &g.sys_vars, g.words, &cur, xn);
        let mut got_sys = fast(&sys_fast, &mut ws, &cur, xn);
        got_sys.sort();
        assert_eq!(got_sys, want_sys);
        // Each object can go to any free location (5 when idle, 6 once object 0 left
        // location 0), or no skill at all.
        let free = if active.is_none() { 5 } else { 6 };
        assert_eq!(want_sys.len(), 5 * free + 1);
    }

    // Timings on the idle state: one environment move, then every system reply.
    let cur = skill_state(&g, None);
    let zero = vec![0u64; g.words];
    let time = |label: &str, reps: usize, run: &mut dyn FnMut() -> usize| {
        let t = Instant::now();
        let mut n = 0;
        for _ in 0..reps {
            n += run();
        }
        let per = t.elapsed().as_secs_f64() / reps as f64;
        eprintln!(
            "{label}: {:.1} us per call, {} solutions",
            per * 1e6,
            n / reps
        );
        per
    };
    let xn = reference(&g.arena, &g.env_trans, &g.env_vars, g.words, &cur, &zero).remove(0);
    let count_fast = |e: &FastEnumerator, ws: &mut FastWorkspace, b: &[u64]| {
        let mut n = 0;
        e.for_each(&cur, b, ws, &mut |_| {
            n += 1;
            true
        });
        n
    };
    let count_ref = |e: &Enumerator, ws: &mut Workspace, b: &[u64]| {
        let mut n = 0;
        e.for_each(&cur, b, ws, &mut |_| {
            n += 1;
            true
        });
        n
    };
    let fe = time("fast env", 5000, &mut || {
        count_fast(&env_fast, &mut ws, &zero)
    });
    let fs = time("fast sys", 2000, &mut || {
        count_fast(&sys_fast, &mut ws, &xn)
    });
    let re = time("ref env", 100, &mut || count_ref(&env_ref, &mut rws, &zero));
    let rs = time("ref sys", 20, &mut || count_ref(&sys_ref, &mut rws, &xn));
    eprintln!("speedup env {:.0}x, sys {:.0}x", re / fe, rs / fs);
}

/// Fast enumerator only, many calls: `cargo test --release --lib succ_profile -- --ignored`
/// under a profiler.
#[test]
#[ignore]
fn succ_profile_skill_game() {
    let g = skill_game(5, 10);
    let env_fast = FastEnumerator::new(
        &g.arena,
        &g.env_trans,
        g.env_vars.clone(),
        g.words,
        g.n_vars,
    );
    let sys_fast = FastEnumerator::new(
        &g.arena,
        &g.sys_trans,
        g.sys_vars.clone(),
        g.words,
        g.n_vars,
    );
    let mut ws = FastWorkspace::default();
    let cur = skill_state(&g, None);
    let zero = vec![0u64; g.words];
    let xn = fast(&env_fast, &mut ws, &cur, &zero).remove(0);
    let t = Instant::now();
    let mut n = 0usize;
    for _ in 0..20_000 {
        env_fast.for_each(&cur, &zero, &mut ws, &mut |_| {
            n += 1;
            true
        });
        sys_fast.for_each(&cur, &xn, &mut ws, &mut |_| {
            n += 1;
            true
        });
    }
    eprintln!("{n} solutions in {:?}", t.elapsed());
}

/// Explores the reachable states of a conformance skill spec breadth-first (at most
/// `cap` states) and checks at every state and environment move that the fast
/// enumerator produces exactly the reference's successors. Prints the time each took.
fn check_family(name: &str, cap: usize) {
    use crate::spec::{Section, Spec};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/conformance/skill-families")
        .join(name);
    if !path.exists() {
        eprintln!("skipping {name}: {} missing", path.display());
        return;
    }
    let spec = Spec::read_file(&path).expect("parses");
    let (arena, words, n) = (&spec.arena, spec.vocab.words(), spec.vocab.len());
    let env: Vec<VarId> = spec.vocab.env_vars().collect();
    let sys: Vec<VarId> = spec.vocab.sys_vars().collect();
    let t = Instant::now();
    let env_fast = FastEnumerator::new(arena, &spec.env_safety(), env.clone(), words, n);
    let sys_fast = FastEnumerator::new(arena, &spec.sys_safety(), sys.clone(), words, n);
    let compile = t.elapsed();
    let env_ref = Enumerator::new(arena, &spec.env_safety(), env.clone(), Target::Next, words);
    let sys_ref = Enumerator::new(arena, &spec.sys_safety(), sys.clone(), Target::Next, words);

    // Initial states (these families fix them completely in ENV_INIT / SYS_INIT).
    let zero = vec![0u64; words];
    let mut rws = Workspace::default();
    let mut init = Vec::new();
    let xi = Enumerator::new(
        arena,
        &spec.formulas(Section::EnvInit),
        env,
        Target::Current,
        words,
    );
    let yi = Enumerator::new(
        arena,
        &spec.formulas(Section::SysInit),
        sys,
        Target::Current,
        words,
    );
    let mut yws = Workspace::default();
    xi.for_each(&zero, &zero, &mut rws, &mut |x| {
        yi.for_each(&zero, x, &mut yws, &mut |xy| {
            init.push(xy.to_vec());
            true
        });
        true
    });
    assert!(!init.is_empty());

    let mut seen: HashSet<Vec<u64>> = init.iter().cloned().collect();
    let mut queue = std::collections::VecDeque::from(init);
    let mut ws = FastWorkspace::default();
    let (mut t_fast, mut t_ref) = (std::time::Duration::ZERO, std::time::Duration::ZERO);
    let (mut states, mut edges) = (0usize, 0usize);
    while let Some(cur) = queue.pop_front() {
        states += 1;
        let t = Instant::now();
        let mut moves = fast(&env_fast, &mut ws, &cur, &zero);
        let mut replies = Vec::new();
        for x in &moves {
            let mut r = fast(&sys_fast, &mut ws, &cur, x);
            r.sort();
            replies.push(r);
        }
        t_fast += t.elapsed();
        let t = Instant::now();
        let mut want = Vec::new();
        env_ref.for_each(&cur, &zero, &mut rws, &mut |x| {
            want.push(x.to_vec());
            true
        });
        want.sort();
        let mut want_replies = Vec::new();
        for x in &want {
            let mut r = Vec::new();
            sys_ref.for_each(&cur, x, &mut rws, &mut |y| {
                r.push(y.to_vec());
                true
            });
            r.sort();
            want_replies.push(r);
        }
        t_ref += t.elapsed();
        // Same moves, and per move the same replies.
        let mut paired: Vec<(Vec<u64>, Vec<Vec<u64>>)> = moves.drain(..).zip(replies).collect();
        paired.sort();
        let want_paired: Vec<(Vec<u64>, Vec<Vec<u64>>)> =
            want.into_iter().zip(want_replies).collect();
        assert_eq!(
            paired, want_paired,
            "{name}: successors differ at state {cur:?}"
        );
        for (_, rs) in paired {
            for y in rs {
                edges += 1;
                if seen.len() < cap && seen.insert(y.clone()) {
                    queue.push_back(y);
                }
            }
        }
    }
    eprintln!(
        "{name}: {states} states, {edges} edges; compile {compile:?}; fast {t_fast:?}, reference {t_ref:?} ({:.0}x)",
        t_ref.as_secs_f64() / t_fast.as_secs_f64().max(1e-9)
    );
}

#[test]
fn succ_conformance_skill_families() {
    check_family("pickplace_3x5.structuredslugs", 3000);
    check_family("pickplace_3x5_unreal.structuredslugs", 3000);
    check_family("pickplace_4x8.structuredslugs", 300);
    check_family("pickplace_5x10.structuredslugs", 60);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// The component cache reports exactly the enumerator's sequence (same solutions,
    /// same order), on the call that fills it and on calls it answers; and the
    /// enumerator's sequence is lexicographic in the order (what the cache relies on).
    #[test]
    fn split_cache_replays_the_exact_sequence(
        exprs in prop::collection::vec(expr(N), 0..6),
        inputs in prop::collection::vec((any::<u64>(), any::<u64>()), 1..6),
        in_order in prop::collection::vec(any::<bool>(), N as usize),
        shuffle in any::<bool>(),
    ) {
        let mut arena = FormulaArena::new();
        let conj: Vec<NodeId> = exprs.iter().map(|e| build(&mut arena, e)).collect();
        let mut order: Vec<VarId> = (0..N).filter(|&v| in_order[v as usize]).map(VarId).collect();
        if shuffle {
            order.reverse();
        }
        let e = FastEnumerator::new(&arena, &conj, order.clone(), 1, N as usize);
        let mut ws = FastWorkspace::default();
        let mut cache = SplitCache::new();
        let mask = (1u64 << N) - 1;
        // Inputs repeat (each twice, then all again), so the cache is hit.
        for round in 0..2 {
            for &(fixed, base) in &inputs {
                for _ in 0..2 {
                    let (fixed, base) = ([fixed & mask], [base & mask]);
                    let want = fast(&e, &mut ws, &fixed, &base);
                    if order.windows(2).all(|w| w[0] < w[1]) {
                        prop_assert!(want.windows(2).all(|w| split::lex(&w[0], &w[1]).is_lt()),
                            "not lexicographic: {:?}", want);
                    }
                    let mut got = Vec::new();
                    let done = cache.for_each(&e, &fixed, &base, &mut ws, &mut |s| {
                        got.push(s.to_vec());
                        true
                    });
                    prop_assert!(done);
                    prop_assert_eq!(&got, &want, "round {}", round);
                }
            }
        }
    }
}

/// On a skill game the environment safety splits into one component per object (and
/// one for the unconstrained input), and over reachable states the cache answers
/// at least half the calls (36 states here, many of them met once), with the
/// enumerator's exact sequence.
#[test]
fn split_cache_on_a_skill_game() {
    let text = include_str!("../../../datasets/examples/pickplace_2x3.structuredslugs");
    let spec = crate::spec::structured::parse(text, "pickplace_2x3").expect("bundled example");
    let (words, n) = (spec.vocab.words(), spec.vocab.len());
    let env = FastEnumerator::new(
        &spec.arena,
        &spec.env_safety(),
        spec.vocab.env_vars().collect(),
        words,
        n,
    );
    assert!(env.components() >= 2, "{} components", env.components());
    let graph = crate::game::graph::explore(&spec, 1 << 20, 1 << 30).expect("small game");
    let (mut ws, mut cache) = (FastWorkspace::default(), SplitCache::new());
    let zero = vec![0u64; words];
    for s in 0..graph.n_states() as u32 {
        let cur = graph.states.get(s);
        let want = fast(&env, &mut ws, cur, &zero);
        let mut got = Vec::new();
        cache.for_each(&env, cur, &zero, &mut ws, &mut |x| {
            got.push(x.to_vec());
            true
        });
        assert_eq!(got, want, "state {s}");
    }
    let (lookups, hits) = cache.hit_rate();
    assert!(hits * 2 >= lookups, "{hits} hits in {lookups} lookups");
}

/// A constraint whose positions reach an existing component through its second
/// position and a new one through its third joins all three (the union once lost the
/// first link: {0, 1, 3} and {2, 3, 4} split into two components).
#[test]
fn components_join_through_any_position_of_a_constraint() {
    let mut c = split::Constraints::default();
    c.push([0, 1, 3], []);
    c.push([2, 3, 4], []);
    let s = split::Split::new(1, &[0, 1, 2, 3, 4], &c);
    assert_eq!(s.components(), 1);
    let mut c = split::Constraints::default();
    c.push([0, 1], []);
    c.push([3, 4], []);
    c.push([2], []);
    assert_eq!(split::Split::new(1, &[0, 1, 2, 3, 4], &c).components(), 3);
}
