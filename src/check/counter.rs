//! Checking an environment counter-strategy: its initial nodes witness the failure of
//! the initial condition, every reachable move is legal and answered by every legal
//! system reply, dead ends are real, and no reachable cycle is won by the system.

use super::common::{
    check_initial_indices, check_variables, first_false, pack, reachable, semantics_name, KeySet,
    Prepared,
};
use super::scc::Graph;
use super::{CheckError, CheckReport};
use crate::logic::enumerate::{Enumerator, Target};
use crate::solution::{CounterStrategy, InitSemantics};
use crate::spec::Spec;

/// Checks that `c` is a winning strategy for the environment in `spec` under
/// `semantics`, i.e. a witness of unrealizability.
///
/// Verified, without any fixpoint computation:
/// * the variable names equal the spec's vocabulary, `n_env` its number of inputs, and
///   every node is well formed (full states in ordinary nodes, inputs only in dead ends,
///   an input vector as `env_move`, successor indices in range);
/// * the initial nodes satisfy θe ∧ θs and witness the failure of the initial condition:
///   under Slugs semantics some input valuation x with θe has all its θs-completions
///   (x, y) among the initial nodes, or has none and is given as an initial dead end;
///   under robotics semantics there is at least one initial node;
/// * every reachable ordinary node has an `env_move` allowed by ρe; if the system has
///   legal replies to it, the successors are exactly ordinary nodes (x', y') with ρs, one
///   at least for every legal y'; if it has none, the only successor is a dead end
///   holding x';
/// * no reachable cycle is won by the system: none avoids an assumption on all its edges
///   and none has every guarantee on some edge (SCC checks).
pub fn check_counter_strategy(
    spec: &Spec,
    c: &CounterStrategy,
    semantics: InitSemantics,
) -> Result<CheckReport, CheckError> {
    let p = Prepared::new(spec, semantics)?;
    check_variables(p.vocab(), &c.variables)?;
    if c.n_env != p.n_env {
        return Err(CheckError::EnvCountMismatch {
            expected: p.n_env,
            found: c.n_env,
        });
    }
    let nodes = PackedNodes::new(&p, c)?;
    check_initial_indices(&c.initial, c.nodes.len())?;
    let mut check = CounterCheck::new(spec, c, semantics, p, nodes);
    check.check_initial()?;
    let reached = reachable(c.nodes.len(), &c.initial, |u| &c.nodes[u].trans);
    let mut report = CheckReport {
        nodes: c.nodes.len(),
        initial_nodes: c.initial.len(),
        ..CheckReport::default()
    };
    let graph = check.check_moves(&reached, &mut report)?;
    check.check_cycles(&graph, &mut report)?;
    Ok(report)
}

/// The nodes' packed states (inputs only in dead ends) and environment moves, `words`
/// words each; all zero where a node has no move.
struct PackedNodes {
    words: usize,
    states: Vec<u64>,
    moves: Vec<u64>,
}

impl PackedNodes {
    /// Packs every node of `c`, rejecting the first malformed one.
    fn new(p: &Prepared<'_>, c: &CounterStrategy) -> Result<PackedNodes, CheckError> {
        let n = c.nodes.len();
        let w = p.words;
        let mut packed = PackedNodes {
            words: w,
            states: vec![0u64; n * w],
            moves: vec![0u64; n * w],
        };
        for i in 0..n {
            packed
                .pack_node(p, c, i)
                .map_err(|reason| CheckError::MalformedNode { node: i, reason })?;
        }
        Ok(packed)
    }

    /// Packs node `i` of `c`, or says why it is malformed.
    fn pack_node(&mut self, p: &Prepared<'_>, c: &CounterStrategy, i: usize) -> Result<(), String> {
        let n = c.nodes.len();
        let w = self.words;
        let node = &c.nodes[i];
        let expected = if node.dead_end { p.n_env } else { p.n_vars };
        if node.state.len() != expected {
            return Err(format!(
                "state has {} values, expected {expected} ({})",
                node.state.len(),
                if node.dead_end {
                    "a dead end holds the environment variables only"
                } else {
                    "all variables"
                }
            ));
        }
        pack(&node.state, &mut self.states[i * w..(i + 1) * w]).map_err(|k| {
            format!(
                "value {} of variable {} is not 0 or 1",
                node.state[k], c.variables[k]
            )
        })?;
        if let Some(t) = node.trans.iter().find(|t| **t as usize >= n) {
            return Err(format!("successor {t} is out of range ({n} nodes)"));
        }
        if node.dead_end {
            if node.env_move.is_some() || !node.trans.is_empty() {
                return Err("a dead end has neither an environment move nor successors".to_string());
            }
        } else if let Some(m) = &node.env_move {
            if m.len() != p.n_env {
                return Err(format!(
                    "env_move has {} values, the spec has {} environment variables",
                    m.len(),
                    p.n_env
                ));
            }
            pack(m, &mut self.moves[i * w..(i + 1) * w]).map_err(|k| {
                format!(
                    "env_move value {} of variable {} is not 0 or 1",
                    m[k], c.variables[k]
                )
            })?;
        }
        Ok(())
    }

    /// The packed state of node `i`.
    fn state(&self, i: usize) -> &[u64] {
        &self.states[i * self.words..(i + 1) * self.words]
    }

    /// The packed environment move of node `i`.
    fn env_move(&self, i: usize) -> &[u64] {
        &self.moves[i * self.words..(i + 1) * self.words]
    }
}

/// What the system may answer to one environment move.
struct Replies {
    /// Legal replies enumerated (all of them unless one is missing).
    count: usize,
    /// A legal reply that no successor carries.
    missing: Option<Vec<u64>>,
}

/// A well-formed counter-strategy with its nodes packed, checked against the compiled
/// spec phase by phase.
struct CounterCheck<'a> {
    c: &'a CounterStrategy,
    semantics: InitSemantics,
    p: Prepared<'a>,
    nodes: PackedNodes,
    /// The system's initial completions of some inputs (θs over the system variables).
    sys_init_enum: Enumerator,
    /// All-zero packed state.
    zeros: Vec<u64>,
    /// The ordinary successors of the node being checked.
    succ_keys: KeySet,
    /// Scratch for the inputs of a successor.
    buf: Vec<u64>,
}

impl<'a> CounterCheck<'a> {
    /// Gathers what the phases share.
    fn new(
        spec: &'a Spec,
        c: &'a CounterStrategy,
        semantics: InitSemantics,
        p: Prepared<'a>,
        nodes: PackedNodes,
    ) -> CounterCheck<'a> {
        let w = p.words;
        let sys_init_fs: Vec<_> = spec.sys_init.iter().map(|l| l.formula).collect();
        let sys_init_enum = Enumerator::new(
            &spec.arena,
            &sys_init_fs,
            p.vocab().sys_vars().collect(),
            Target::Current,
            w,
        );
        CounterCheck {
            c,
            semantics,
            p,
            nodes,
            sys_init_enum,
            zeros: vec![0u64; w],
            succ_keys: KeySet::new(w),
            buf: Vec::with_capacity(w),
        }
    }

    /// Whether node `i` is a dead end.
    fn dead(&self, i: usize) -> bool {
        self.c.nodes[i].dead_end
    }

    /// Checks that each initial node is a legal start and that together they witness
    /// the failure of the initial condition.
    fn check_initial(&mut self) -> Result<(), CheckError> {
        let c = self.c;
        let mut witnessed = false;
        for &i in &c.initial {
            if self.check_initial_node(i as usize)? {
                witnessed = true;
            }
        }
        if witnessed {
            return Ok(());
        }
        match self.semantics {
            InitSemantics::Slugs => self.check_covered_inputs(),
            InitSemantics::Robotics => Err(CheckError::NoInitialWitness {
                semantics: semantics_name(self.semantics),
                reason: "there are no initial nodes".to_string(),
            }),
        }
    }

    /// Checks that initial node `i` is a legal start; returns whether it witnesses the
    /// failure on its own (a dead end under Slugs semantics, any node under robotics).
    fn check_initial_node(&mut self, i: usize) -> Result<bool, CheckError> {
        let sem = semantics_name(self.semantics);
        let v = self.nodes.state(i);
        let dead = self.dead(i);
        if dead && self.semantics == InitSemantics::Robotics {
            return Err(CheckError::NoInitialWitness {
                semantics: sem,
                reason: format!(
                    "initial node {i} is a dead end, but under robotics semantics initial states are full valuations with θe ∧ θs"
                ),
            });
        }
        if let Some(k) = first_false(&self.p.env_init, v, v, &mut self.p.scratch) {
            return Err(CheckError::InitialViolation {
                node: i,
                state: if dead {
                    self.p.show_env(v)
                } else {
                    self.p.show(v)
                },
                condition: format!("ENV_INIT conjunct {k}"),
            });
        }
        if dead {
            if let Some(y) = self.first_sys_init(i) {
                let v = self.nodes.state(i);
                return Err(CheckError::NoInitialWitness {
                    semantics: sem,
                    reason: format!(
                        "initial node {i} is a dead end for inputs {}, but SYS_INIT allows {}",
                        self.p.show_env(v),
                        self.p.show_sys(&y)
                    ),
                });
            }
            return Ok(true);
        }
        if let Some(k) = first_false(&self.p.sys_init, v, v, &mut self.p.scratch) {
            return Err(CheckError::InitialViolation {
                node: i,
                state: self.p.show(v),
                condition: format!("SYS_INIT conjunct {k}"),
            });
        }
        Ok(self.semantics == InitSemantics::Robotics)
    }

    /// The first θs-completion of the inputs held by node `i`, if any.
    fn first_sys_init(&mut self, i: usize) -> Option<Vec<u64>> {
        let mut reply: Option<Vec<u64>> = None;
        let v = self.nodes.state(i);
        self.sys_init_enum
            .for_each(&self.zeros, v, &mut self.p.ws, &mut |y| {
                reply = Some(y.to_vec());
                false
            });
        reply
    }

    /// Under Slugs semantics, with no initial dead end: checks that some input
    /// valuation of an initial node has all its θs-completions initial.
    fn check_covered_inputs(&mut self) -> Result<(), CheckError> {
        let c = self.c;
        let w = self.p.words;
        let mut keys = KeySet::new(w);
        for &i in &c.initial {
            keys.push(self.nodes.state(i as usize));
        }
        keys.finish();
        let mut first_gap: Option<Vec<u64>> = None;
        let mut buf = Vec::with_capacity(w);
        let mut tried: hashbrown::HashSet<Vec<u64>> = hashbrown::HashSet::new();
        for &i in &c.initial {
            self.p.env_part(self.nodes.state(i as usize), &mut buf);
            if !tried.insert(buf.clone()) {
                continue;
            }
            match self.uncovered_sys_init(&buf, &keys) {
                None => return Ok(()),
                Some(y) => {
                    if first_gap.is_none() {
                        first_gap = Some(y);
                    }
                }
            }
        }
        Err(CheckError::NoInitialWitness {
            semantics: semantics_name(self.semantics),
            reason: match first_gap {
                Some(y) => format!(
                    "the system may start in {}, which is not an initial node (and no other input valuation is fully covered)",
                    self.p.show(&y)
                ),
                None => "there are no initial nodes".to_string(),
            },
        })
    }

    /// A θs-completion of the inputs `x` that is not among `keys`, if any.
    fn uncovered_sys_init(&mut self, x: &[u64], keys: &KeySet) -> Option<Vec<u64>> {
        let mut gap: Option<Vec<u64>> = None;
        self.sys_init_enum
            .for_each(&self.zeros, x, &mut self.p.ws, &mut |y| {
                if keys.contains(y) {
                    true
                } else {
                    gap = Some(y.to_vec());
                    false
                }
            });
        gap
    }

    /// Checks the moves, replies and dead ends of the reachable nodes; returns the graph
    /// of the checked edges with the assumptions and guarantees as labels.
    fn check_moves(
        &mut self,
        reached: &[bool],
        report: &mut CheckReport,
    ) -> Result<Graph, CheckError> {
        let mut graph = Graph::new(self.p.assumptions.len() + self.p.guarantees.len());
        for (u, &is_reached) in reached.iter().enumerate() {
            if is_reached {
                report.reachable_nodes += 1;
                if self.dead(u) {
                    report.dead_ends += 1;
                } else {
                    self.check_node(u, &mut graph, report)?;
                }
            }
            graph.end_node();
        }
        report.edges = graph.edges();
        Ok(graph)
    }

    /// Checks the move of the reachable ordinary node `u` and its successors, adding
    /// the edges to `graph`.
    fn check_node(
        &mut self,
        u: usize,
        graph: &mut Graph,
        report: &mut CheckReport,
    ) -> Result<(), CheckError> {
        let v = self.nodes.state(u);
        if self.c.nodes[u].env_move.is_none() {
            return Err(CheckError::EnvMoveAbsent {
                node: u,
                state: self.p.show(v),
            });
        }
        let x = self.nodes.env_move(u);
        report.env_moves += 1;
        if let Some(k) = self.p.env_violation(v, x) {
            return Err(CheckError::EnvSafetyViolation {
                node: u,
                succ: None,
                state: self.p.show(v),
                env_move: self.p.show_env(x),
                conjunct: k,
            });
        }
        let replies = self.replies(u);
        if replies.count == 0 {
            return self.check_stuck(u);
        }
        let c = self.c;
        for &t in &c.nodes[u].trans {
            self.check_successor(u, t as usize, graph)?;
        }
        if let Some(y) = replies.missing {
            let v = self.nodes.state(u);
            return Err(CheckError::MissingSysReply {
                node: u,
                state: self.p.show(v),
                env_move: self.p.show_env(self.nodes.env_move(u)),
                reply: self.p.show_sys(&y),
            });
        }
        report.sys_replies += replies.count;
        Ok(())
    }

    /// Enumerates the legal system replies to node `u`'s move, noting one that no
    /// ordinary successor carries.
    fn replies(&mut self, u: usize) -> Replies {
        self.succ_keys.clear();
        for &t in &self.c.nodes[u].trans {
            if !self.c.nodes[t as usize].dead_end {
                self.succ_keys.push(self.nodes.state(t as usize));
            }
        }
        self.succ_keys.finish();
        let keys = &self.succ_keys;
        let mut count = 0usize;
        let mut missing: Option<Vec<u64>> = None;
        let (v, x) = (self.nodes.state(u), self.nodes.env_move(u));
        self.p
            .sys_replies
            .for_each(v, x, &mut self.p.trans_ws, &mut |y| {
                count += 1;
                if keys.contains(y) {
                    true
                } else {
                    missing = Some(y.to_vec());
                    false
                }
            });
        Replies { count, missing }
    }

    /// With no legal system reply to node `u`'s move, checks that its only successor is
    /// a dead end holding the move.
    fn check_stuck(&self, u: usize) -> Result<(), CheckError> {
        let trans = &self.c.nodes[u].trans;
        let x = self.nodes.env_move(u);
        let ok = trans.len() == 1
            && self.dead(trans[0] as usize)
            && self.nodes.state(trans[0] as usize) == x;
        if ok {
            return Ok(());
        }
        Err(CheckError::BadDeadEnd {
            node: u,
            state: self.p.show(self.nodes.state(u)),
            reason: format!(
                "the system has no legal reply to the move {}, so the successors must be exactly one dead end holding it (found {:?})",
                self.p.show_env(x),
                trans
            ),
        })
    }

    /// Checks that the successor `t` of node `u` is a legal system reply to its move and
    /// adds the labelled edge to `graph`.
    fn check_successor(&mut self, u: usize, t: usize, graph: &mut Graph) -> Result<(), CheckError> {
        let v = self.nodes.state(u);
        let vt = self.nodes.state(t);
        let x = self.nodes.env_move(u);
        if self.dead(t) {
            return Err(CheckError::BadDeadEnd {
                node: u,
                state: self.p.show(v),
                reason: format!(
                    "successor {t} is a dead end, but the system has legal replies to the move {}",
                    self.p.show_env(x)
                ),
            });
        }
        self.p.env_part(vt, &mut self.buf);
        if self.buf[..] != *x {
            return Err(CheckError::WrongSuccessorEnv {
                node: u,
                state: self.p.show(v),
                succ: t,
                expected: self.p.show_env(x),
                found: self.p.show_env(vt),
            });
        }
        if let Some(k) = self.p.sys_violation(v, vt) {
            return Err(CheckError::SysSafetyViolation {
                node: u,
                succ: t,
                state: self.p.show(v),
                next: self.p.show(vt),
                conjunct: k,
            });
        }
        self.p.push_labelled_edge(graph, t, v, vt);
        Ok(())
    }

    /// Checks for cycles the system would win: (a) one avoiding an assumption, (b) one
    /// meeting every guarantee.
    fn check_cycles(&self, graph: &Graph, report: &mut CheckReport) -> Result<(), CheckError> {
        let na = self.p.assumptions.len();
        let ng = self.p.guarantees.len();
        for i in 0..na {
            report.scc_passes += 1;
            let keep = |e: usize| !graph.label(e, i);
            if let Some(u) = graph.find_component(&keep, &[]) {
                return Err(CheckError::SystemWinningCycle {
                    node: u,
                    state: self.p.show(self.nodes.state(u)),
                    reason: format!("assumption {i} holds on none of its edges"),
                });
            }
        }
        report.scc_passes += 1;
        let all: Vec<usize> = (na..na + ng).collect();
        if let Some(u) = graph.find_component(&|_| true, &all) {
            return Err(CheckError::SystemWinningCycle {
                node: u,
                state: self.p.show(self.nodes.state(u)),
                reason: "every guarantee holds on some of its edges".to_string(),
            });
        }
        Ok(())
    }
}
