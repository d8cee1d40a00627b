//! Hand-built specs and strategies: correct ones pass, each kind of defect is reported
//! with the matching error.

use super::*;
use crate::logic::{FormulaArena, NodeId, VarId, Vocabulary};
use crate::solution::{CounterNode, CounterStrategy, InitSemantics, Strategy, StrategyNode};
use crate::spec::{Line, Origin, Spec};

/// A spec under construction: the arena and the vocabulary, with shorthands for
/// current and primed variables.
struct B {
    a: FormulaArena,
    vocab: Vocabulary,
}

impl B {
    fn id(&self, name: &str) -> VarId {
        self.vocab.get(name).expect("declared")
    }
    /// The current copy of a variable.
    fn v(&mut self, name: &str) -> NodeId {
        let id = self.id(name);
        self.a.var(id, false)
    }
    /// The primed copy of a variable.
    fn p(&mut self, name: &str) -> NodeId {
        let id = self.id(name);
        self.a.var(id, true)
    }
}

/// The formula sections of a test spec.
#[derive(Default)]
struct Parts {
    env_init: Vec<NodeId>,
    sys_init: Vec<NodeId>,
    env_trans: Vec<NodeId>,
    sys_trans: Vec<NodeId>,
    env_live: Vec<NodeId>,
    sys_live: Vec<NodeId>,
}

fn spec_from(env: &[&str], sys: &[&str], build: impl FnOnce(&mut B) -> Parts) -> Spec {
    let vocab = Vocabulary::new(
        env.iter().map(|s| s.to_string()),
        sys.iter().map(|s| s.to_string()),
    )
    .expect("distinct names");
    let mut b = B {
        a: FormulaArena::new(),
        vocab,
    };
    let parts = build(&mut b);
    let lines = |v: Vec<NodeId>| {
        v.into_iter()
            .map(|formula| Line {
                formula,
                origin: Origin::Generated,
            })
            .collect()
    };
    Spec {
        vocab: b.vocab,
        arena: b.a,
        env_init: lines(parts.env_init),
        sys_init: lines(parts.sys_init),
        env_trans: lines(parts.env_trans),
        sys_trans: lines(parts.sys_trans),
        env_liveness: lines(parts.env_live),
        sys_liveness: lines(parts.sys_live),
        ..Spec::default()
    }
}

/// Request/grant: env `r`, sys `g`; θe = !r, θs = !g (unless `free_sys_init`);
/// ρe = `env_trans`; ρs = g' -> r' (when `grant_only_on_request`);
/// assumption r' (when `assume_requests`), guarantee g'.
struct Opts {
    free_sys_init: bool,
    no_sys_init: bool,
    env_no_double_request: bool,
    env_must_request: bool,
    grant_only_on_request: bool,
    assume_requests: bool,
}

impl Default for Opts {
    fn default() -> Self {
        Opts {
            free_sys_init: false,
            no_sys_init: false,
            env_no_double_request: false,
            env_must_request: false,
            grant_only_on_request: true,
            assume_requests: true,
        }
    }
}

fn request_grant(o: Opts) -> Spec {
    spec_from(&["r"], &["g"], |b| {
        let mut parts = Parts::default();
        let r = b.v("r");
        let g = b.v("g");
        let rp = b.p("r");
        let gp = b.p("g");
        parts.env_init.push(b.a.not(r));
        if o.no_sys_init {
            parts.sys_init.push(b.a.ff());
        } else if !o.free_sys_init {
            parts.sys_init.push(b.a.not(g));
        }
        if o.env_no_double_request {
            let nrp = b.a.not(rp);
            parts.env_trans.push(b.a.implies(r, nrp));
        }
        if o.env_must_request {
            parts.env_trans.push(rp);
        }
        if o.grant_only_on_request {
            parts.sys_trans.push(b.a.implies(gp, rp));
        }
        if o.assume_requests {
            parts.env_live.push(rp);
        }
        parts.sys_live.push(gp);
        parts
    })
}

fn vars() -> Vec<String> {
    vec!["r".to_string(), "g".to_string()]
}

fn snode(state: [u8; 2], trans: &[u32]) -> StrategyNode {
    StrategyNode {
        rank: 0,
        state: state.to_vec(),
        trans: trans.to_vec(),
    }
}

fn strategy(nodes: Vec<StrategyNode>, initial: &[u32]) -> Strategy {
    Strategy {
        variables: vars(),
        nodes,
        initial: initial.to_vec(),
    }
}

/// Grant exactly when requested: (0,0) and (1,1), each answering both moves.
fn good_strategy() -> Strategy {
    strategy(
        vec![
            snode([0, 0], &[0, 1]),
            snode([1, 1], &[0, 1]),
            // Unreachable garbage is ignored.
            snode([1, 0], &[2]),
        ],
        &[0],
    )
}

const SLUGS: InitSemantics = InitSemantics::Slugs;
const ROBOTICS: InitSemantics = InitSemantics::Robotics;

#[test]
fn correct_strategy_passes_both_semantics() {
    let spec = request_grant(Opts::default());
    let r = check_strategy(&spec, &good_strategy(), SLUGS).expect("valid");
    assert_eq!(r.reachable_nodes, 2);
    assert_eq!(r.edges, 4);
    assert_eq!(r.env_moves, 4);
    assert_eq!(r.scc_passes, 1);
    check_strategy(&spec, &good_strategy(), ROBOTICS).expect("valid");
}

#[test]
fn strategy_missing_an_env_move_fails() {
    let spec = request_grant(Opts::default());
    let mut s = good_strategy();
    s.nodes[0].trans = vec![0];
    match check_strategy(&spec, &s, SLUGS) {
        Err(CheckError::MissingEnvMove { node, env_move, .. }) => {
            assert_eq!(node, 0);
            assert_eq!(env_move, "r=1");
        }
        other => panic!("expected MissingEnvMove, got {other:?}"),
    }
}

#[test]
fn strategy_violating_sys_safety_fails() {
    let spec = request_grant(Opts::default());
    // Grants without a request: (0,0) -> (0,1).
    let s = strategy(
        vec![
            snode([0, 0], &[2, 1]),
            snode([1, 1], &[0, 1]),
            snode([0, 1], &[0, 1]),
        ],
        &[0],
    );
    match check_strategy(&spec, &s, SLUGS) {
        Err(CheckError::SysSafetyViolation {
            node, succ, next, ..
        }) => {
            assert_eq!((node, succ), (0, 2));
            assert_eq!(next, "r=0 g=1");
        }
        other => panic!("expected SysSafetyViolation, got {other:?}"),
    }
}

#[test]
fn strategy_never_granting_has_a_losing_cycle() {
    let spec = request_grant(Opts::default());
    let s = strategy(vec![snode([0, 0], &[0, 1]), snode([1, 0], &[0, 1])], &[0]);
    match check_strategy(&spec, &s, SLUGS) {
        Err(CheckError::LosingCycle { guarantee, .. }) => assert_eq!(guarantee, 0),
        other => panic!("expected LosingCycle, got {other:?}"),
    }
    // Without the assumption the same strategy also loses (the TRUE assumption holds).
    let spec = request_grant(Opts {
        assume_requests: false,
        ..Opts::default()
    });
    assert!(matches!(
        check_strategy(&spec, &s, SLUGS),
        Err(CheckError::LosingCycle { guarantee: 0, .. })
    ));
}

#[test]
fn env_safety_limits_the_moves_to_answer() {
    // If the environment may request at most once in a row and the assumption is r',
    // a strategy that never grants still loses: requests can recur forever.
    let spec = request_grant(Opts {
        env_no_double_request: true,
        ..Opts::default()
    });
    let s = strategy(vec![snode([0, 0], &[0, 1]), snode([1, 0], &[0])], &[0]);
    assert!(matches!(
        check_strategy(&spec, &s, SLUGS),
        Err(CheckError::LosingCycle { .. })
    ));
    // The granting strategy answers only the allowed moves and passes.
    let s = strategy(vec![snode([0, 0], &[0, 1]), snode([1, 1], &[0])], &[0]);
    let r = check_strategy(&spec, &s, SLUGS).expect("valid");
    assert_eq!(r.env_moves, 3);
}

#[test]
fn strategy_with_an_illegal_env_move_fails() {
    let spec = request_grant(Opts {
        env_no_double_request: true,
        ..Opts::default()
    });
    // good_strategy has (1,1) -> (1,1): two requests in a row.
    match check_strategy(&spec, &good_strategy(), SLUGS) {
        Err(CheckError::EnvSafetyViolation {
            node,
            succ,
            env_move,
            ..
        }) => {
            assert_eq!((node, succ), (1, Some(1)));
            assert_eq!(env_move, "r=1");
        }
        other => panic!("expected EnvSafetyViolation, got {other:?}"),
    }
}

#[test]
fn strategy_initial_coverage() {
    let spec = request_grant(Opts::default());
    let mut s = good_strategy();
    s.initial = vec![];
    match check_strategy(&spec, &s, SLUGS) {
        Err(CheckError::MissingInitial { state, .. }) => assert_eq!(state, "r=0"),
        other => panic!("expected MissingInitial, got {other:?}"),
    }
    s.initial = vec![1];
    assert!(matches!(
        check_strategy(&spec, &s, SLUGS),
        Err(CheckError::InitialViolation { node: 1, .. })
    ));
    s.initial = vec![7];
    assert!(matches!(
        check_strategy(&spec, &s, SLUGS),
        Err(CheckError::BadInitialIndex { index: 7, .. })
    ));

    // With θs = true, Slugs semantics needs one start per input, robotics all of them.
    let spec = request_grant(Opts {
        free_sys_init: true,
        ..Opts::default()
    });
    check_strategy(&spec, &good_strategy(), SLUGS).expect("valid under Slugs");
    match check_strategy(&spec, &good_strategy(), ROBOTICS) {
        Err(CheckError::MissingInitial { state, semantics }) => {
            assert_eq!(state, "r=0 g=1");
            assert_eq!(semantics, "robotics");
        }
        other => panic!("expected MissingInitial, got {other:?}"),
    }
    let mut s = good_strategy();
    s.nodes[2] = snode([0, 1], &[0, 1]);
    s.initial = vec![0, 2];
    check_strategy(&spec, &s, ROBOTICS).expect("valid under robotics");
}

#[test]
fn env_deadlock_is_a_system_win() {
    let spec = spec_from(&["r"], &["g"], |b| {
        let mut parts = Parts::default();
        parts.env_trans.push(b.a.ff());
        let gp = b.p("g");
        parts.sys_live.push(gp);
        parts
    });
    let s = strategy(vec![snode([0, 0], &[]), snode([1, 0], &[])], &[0, 1]);
    let r = check_strategy(&spec, &s, SLUGS).expect("valid");
    assert_eq!(r.env_deadlocks, 2);
    assert_eq!(r.edges, 0);
}

#[test]
fn strategy_with_wrong_variables_or_shape_fails() {
    let spec = request_grant(Opts::default());
    let mut s = good_strategy();
    s.variables = vec!["g".to_string(), "r".to_string()];
    assert!(matches!(
        check_strategy(&spec, &s, SLUGS),
        Err(CheckError::VariableMismatch { .. })
    ));
    let mut s = good_strategy();
    s.nodes[1].state = vec![1, 2];
    assert!(matches!(
        check_strategy(&spec, &s, SLUGS),
        Err(CheckError::MalformedNode { node: 1, .. })
    ));
    let mut s = good_strategy();
    s.nodes[1].trans.push(9);
    assert!(matches!(
        check_strategy(&spec, &s, SLUGS),
        Err(CheckError::MalformedNode { node: 1, .. })
    ));
}

#[test]
fn two_guarantees_need_both_on_every_cycle() {
    // No env vars' constraints; sys must visit g and !g infinitely often.
    let spec = spec_from(&["r"], &["g"], |b| {
        let mut parts = Parts::default();
        let gp = b.p("g");
        let ngp = b.a.not(gp);
        parts.sys_live.push(gp);
        parts.sys_live.push(ngp);
        parts
    });
    // Alternating g: passes.
    let s = strategy(
        vec![
            snode([0, 0], &[2, 3]),
            snode([1, 0], &[2, 3]),
            snode([0, 1], &[0, 1]),
            snode([1, 1], &[0, 1]),
        ],
        &[0, 1],
    );
    check_strategy(&spec, &s, SLUGS).expect("valid");
    // Staying at g = 1 from (1,1): guarantee 1 (!g') never holds on that self loop.
    let mut bad = s.clone();
    bad.nodes[3].trans = vec![2, 3];
    bad.nodes[2].trans = vec![2, 3];
    match check_strategy(&spec, &bad, SLUGS) {
        Err(CheckError::LosingCycle { guarantee, .. }) => assert_eq!(guarantee, 1),
        other => panic!("expected LosingCycle, got {other:?}"),
    }
}

// ---------------------------------------------------------------- counter-strategies

fn cnode(state: &[u8], env_move: Option<u8>, trans: &[u32]) -> CounterNode {
    CounterNode {
        state: state.to_vec(),
        assumption: 0,
        guarantee: 0,
        dead_end: false,
        env_move: env_move.map(|m| vec![m]),
        trans: trans.to_vec(),
    }
}

fn dead(r: u8) -> CounterNode {
    CounterNode {
        state: vec![r],
        assumption: 0,
        guarantee: 0,
        dead_end: true,
        env_move: None,
        trans: vec![],
    }
}

fn counter(nodes: Vec<CounterNode>, initial: &[u32]) -> CounterStrategy {
    CounterStrategy {
        variables: vars(),
        n_env: 1,
        nodes,
        initial: initial.to_vec(),
    }
}

/// Never request: the system may only answer g' = 0 and never reaches g'.
fn never_request() -> CounterStrategy {
    counter(vec![cnode(&[0, 0], Some(0), &[0])], &[0])
}

fn no_assumption(o: Opts) -> Spec {
    request_grant(Opts {
        assume_requests: false,
        ..o
    })
}

#[test]
fn correct_counter_strategy_passes() {
    let spec = no_assumption(Opts::default());
    let r = check_counter_strategy(&spec, &never_request(), SLUGS).expect("valid");
    assert_eq!(r.reachable_nodes, 1);
    assert_eq!(r.edges, 1);
    assert_eq!(r.sys_replies, 1);
    assert_eq!(r.scc_passes, 2);
    check_counter_strategy(&spec, &never_request(), ROBOTICS).expect("valid");
}

#[test]
fn counter_strategy_missing_a_sys_reply_fails() {
    let spec = no_assumption(Opts {
        grant_only_on_request: false,
        ..Opts::default()
    });
    match check_counter_strategy(&spec, &never_request(), SLUGS) {
        Err(CheckError::MissingSysReply {
            node,
            env_move,
            reply,
            ..
        }) => {
            assert_eq!(node, 0);
            assert_eq!(env_move, "r=0");
            assert_eq!(reply, "g=1");
        }
        other => panic!("expected MissingSysReply, got {other:?}"),
    }
}

#[test]
fn counter_strategy_where_the_system_meets_every_guarantee_fails() {
    let spec = no_assumption(Opts {
        grant_only_on_request: false,
        ..Opts::default()
    });
    let c = counter(
        vec![
            cnode(&[0, 0], Some(0), &[0, 1]),
            cnode(&[0, 1], Some(0), &[0, 1]),
        ],
        &[0],
    );
    match check_counter_strategy(&spec, &c, SLUGS) {
        Err(CheckError::SystemWinningCycle { reason, .. }) => {
            assert!(reason.contains("every guarantee"), "{reason}")
        }
        other => panic!("expected SystemWinningCycle, got {other:?}"),
    }
}

#[test]
fn counter_strategy_avoiding_an_assumption_fails() {
    // With the assumption r', never requesting makes the environment lose.
    let spec = request_grant(Opts::default());
    match check_counter_strategy(&spec, &never_request(), SLUGS) {
        Err(CheckError::SystemWinningCycle { reason, node, .. }) => {
            assert_eq!(node, 0);
            assert!(reason.contains("assumption 0"), "{reason}")
        }
        other => panic!("expected SystemWinningCycle, got {other:?}"),
    }
}

#[test]
fn counter_strategy_with_an_illegal_env_move_fails() {
    let spec = no_assumption(Opts {
        env_must_request: true,
        ..Opts::default()
    });
    match check_counter_strategy(&spec, &never_request(), SLUGS) {
        Err(CheckError::EnvSafetyViolation {
            node,
            succ,
            env_move,
            ..
        }) => {
            assert_eq!((node, succ), (0, None));
            assert_eq!(env_move, "r=0");
        }
        other => panic!("expected EnvSafetyViolation, got {other:?}"),
    }
}

#[test]
fn counter_strategy_successor_with_other_inputs_fails() {
    let spec = no_assumption(Opts::default());
    let c = counter(
        vec![cnode(&[0, 0], Some(0), &[1]), cnode(&[1, 0], Some(0), &[0])],
        &[0],
    );
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::WrongSuccessorEnv {
            node: 0,
            succ: 1,
            ..
        })
    ));
    let mut c = never_request();
    c.nodes[0].env_move = None;
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::EnvMoveAbsent { node: 0, .. })
    ));
    let mut c = never_request();
    c.n_env = 2;
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::EnvCountMismatch { .. })
    ));
}

/// The system cannot answer a request at all: ρs = !r'.
fn stuck_on_request() -> Spec {
    spec_from(&["r"], &["g"], |b| {
        let mut parts = Parts::default();
        let r = b.v("r");
        let g = b.v("g");
        let rp = b.p("r");
        let gp = b.p("g");
        parts.env_init.push(b.a.not(r));
        parts.sys_init.push(b.a.not(g));
        parts.sys_trans.push(b.a.not(rp));
        parts.sys_live.push(gp);
        parts
    })
}

#[test]
fn counter_strategy_with_a_dead_end_passes() {
    let spec = stuck_on_request();
    let c = counter(vec![cnode(&[0, 0], Some(1), &[1]), dead(1)], &[0]);
    let r = check_counter_strategy(&spec, &c, SLUGS).expect("valid");
    assert_eq!(r.dead_ends, 1);
    assert_eq!(r.edges, 0);
}

#[test]
fn bad_dead_ends_fail() {
    let spec = stuck_on_request();
    // The dead end holds other inputs than the move.
    let c = counter(vec![cnode(&[0, 0], Some(1), &[1]), dead(0)], &[0]);
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::BadDeadEnd { node: 0, .. })
    ));
    // The system can answer r' = 0, so that move leads to no dead end.
    let c = counter(vec![cnode(&[0, 0], Some(0), &[1]), dead(0)], &[0]);
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::BadDeadEnd { node: 0, .. })
    ));
    // After r' = 1 there is no legal reply, so an ordinary successor is wrong.
    let c = counter(
        vec![cnode(&[0, 0], Some(1), &[1]), cnode(&[1, 0], Some(1), &[1])],
        &[0],
    );
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::BadDeadEnd { node: 0, .. })
    ));
    // A dead end carrying a full state is malformed.
    let mut d = dead(1);
    d.state = vec![1, 0];
    let c = counter(vec![cnode(&[0, 0], Some(1), &[1]), d], &[0]);
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::MalformedNode { node: 1, .. })
    ));
}

#[test]
fn counter_strategy_initial_witness() {
    // θs = true: both g = 0 and g = 1 are possible starts for r = 0.
    let spec = no_assumption(Opts {
        free_sys_init: true,
        ..Opts::default()
    });
    match check_counter_strategy(&spec, &never_request(), SLUGS) {
        Err(CheckError::NoInitialWitness { reason, .. }) => {
            assert!(reason.contains("r=0 g=1"), "{reason}")
        }
        other => panic!("expected NoInitialWitness, got {other:?}"),
    }
    // Robotics semantics needs a single losing start.
    check_counter_strategy(&spec, &never_request(), ROBOTICS).expect("valid under robotics");
    // Covering both starts satisfies Slugs semantics.
    let c = counter(
        vec![cnode(&[0, 0], Some(0), &[0]), cnode(&[0, 1], Some(0), &[0])],
        &[0, 1],
    );
    check_counter_strategy(&spec, &c, SLUGS).expect("valid");
    // An initial node violating θe.
    let c = counter(vec![cnode(&[1, 0], Some(0), &[0])], &[0]);
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::InitialViolation { node: 0, .. })
    ));
    // No initial nodes at all.
    let c = counter(vec![cnode(&[0, 0], Some(0), &[0])], &[]);
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::NoInitialWitness { .. })
    ));
    assert!(matches!(
        check_counter_strategy(&spec, &c, ROBOTICS),
        Err(CheckError::NoInitialWitness { .. })
    ));
}

#[test]
fn initial_dead_end_when_the_system_cannot_start() {
    let spec = no_assumption(Opts {
        no_sys_init: true,
        ..Opts::default()
    });
    let c = counter(vec![dead(0)], &[0]);
    let r = check_counter_strategy(&spec, &c, SLUGS).expect("valid");
    assert_eq!(r.dead_ends, 1);
    // Under robotics semantics an unsatisfiable θe ∧ θs is vacuously winning for the system.
    assert!(matches!(
        check_counter_strategy(&spec, &c, ROBOTICS),
        Err(CheckError::NoInitialWitness { .. })
    ));
    // Where the system can start, an initial dead end is no witness.
    let spec = no_assumption(Opts::default());
    assert!(matches!(
        check_counter_strategy(&spec, &c, SLUGS),
        Err(CheckError::NoInitialWitness { .. })
    ));
}

#[test]
fn errors_render_valuations() {
    let spec = request_grant(Opts::default());
    let mut s = good_strategy();
    s.nodes[0].trans = vec![0];
    let e = check_strategy(&spec, &s, SLUGS).unwrap_err();
    assert_eq!(
        e.to_string(),
        "node 0 (r=0 g=0) has no successor for the allowed environment move r=1"
    );
}

#[test]
fn large_chain_strategy_is_checked_without_recursion() {
    // A 16-bit counter driven by the system, env free: 65536 nodes in one long cycle.
    let bits = 16;
    let names: Vec<String> = (0..bits).map(|i| format!("c{i}")).collect();
    let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let spec = spec_from(&["e"], &name_refs, |b| {
        let mut parts = Parts::default();
        // Guarantee: counter wraps to zero.
        let zero: Vec<NodeId> = (0..bits)
            .map(|i| {
                let p = b.p(&format!("c{i}"));
                b.a.not(p)
            })
            .collect();
        let z = b.a.and(zero);
        parts.sys_live.push(z);
        parts
    });
    let n = 1usize << bits;
    let state = |e: u8, k: usize| {
        let mut s = vec![e];
        s.extend((0..bits).map(|i| ((k >> i) & 1) as u8));
        s
    };
    let mut nodes = Vec::with_capacity(2 * n);
    for e in 0..2u8 {
        for k in 0..n {
            let next = (k + 1) % n;
            nodes.push(StrategyNode {
                rank: 0,
                state: state(e, k),
                trans: vec![next as u32, (n + next) as u32],
            });
        }
    }
    let mut variables = vec!["e".to_string()];
    variables.extend(names.iter().cloned());
    let s = Strategy {
        variables,
        nodes,
        initial: vec![0, n as u32],
    };
    let r = check_strategy(&spec, &s, SLUGS).expect("valid");
    assert_eq!(r.reachable_nodes, 2 * n);
    // Never wrapping (stuck at the top) is a losing cycle.
    let mut bad = s.clone();
    bad.nodes[n - 1].trans = vec![(n - 1) as u32, (2 * n - 1) as u32];
    bad.nodes[2 * n - 1].trans = vec![(n - 1) as u32, (2 * n - 1) as u32];
    assert!(matches!(
        check_strategy(&spec, &bad, SLUGS),
        Err(CheckError::LosingCycle { .. })
    ));
}

#[test]
fn unsupported_spec_shapes_are_rejected() {
    // ENV_TRANS over a primed system variable.
    let spec = spec_from(&["r"], &["g"], |b| {
        let mut parts = Parts::default();
        let gp = b.p("g");
        parts.env_trans.push(gp);
        parts
    });
    assert!(matches!(
        check_strategy(&spec, &good_strategy(), SLUGS),
        Err(CheckError::Unsupported(_))
    ));
    // ENV_INIT over a system variable, under Slugs semantics.
    let spec = spec_from(&["r"], &["g"], |b| {
        let mut parts = Parts::default();
        let g = b.v("g");
        parts.env_init.push(g);
        parts
    });
    assert!(matches!(
        check_counter_strategy(&spec, &never_request(), SLUGS),
        Err(CheckError::Unsupported(_))
    ));
}
