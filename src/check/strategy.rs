//! Checking a system strategy: initial coverage, safety of every reachable edge, one
//! successor per allowed environment move, and no reachable cycle the system loses.

use super::common::{
    check_initial_indices, check_variables, first_false, pack, reachable, semantics_name, KeySet,
    Prepared,
};
use super::scc::Graph;
use super::{CheckError, CheckReport};
use crate::logic::enumerate::{Enumerator, Target};
use crate::solution::{InitSemantics, Strategy};
use crate::spec::Spec;

/// Checks that `s` is a winning strategy for the system in `spec` under `semantics`.
///
/// Verified, without any fixpoint computation:
/// * the variable names equal the spec's vocabulary, in order, and every node is well
///   formed (a 0/1 value per variable, successor indices in range);
/// * every initial node satisfies θe ∧ θs, and the initial nodes cover what the
///   semantics demands: every input valuation x with θe (Slugs), or every full
///   valuation with θe ∧ θs (robotics);
/// * from every node reachable from the initial nodes, every successor's inputs are
///   allowed by ρe, every successor satisfies ρs, and every input move x' allowed by ρe
///   has a successor carrying it;
/// * no reachable cycle satisfies every assumption on some edge while some guarantee
///   holds on none of its edges (checked per guarantee by SCCs of the graph without the
///   edges where that guarantee holds).
pub fn check_strategy(
    spec: &Spec,
    s: &Strategy,
    semantics: InitSemantics,
) -> Result<CheckReport, CheckError> {
    let p = Prepared::new(spec, semantics)?;
    check_variables(p.vocab(), &s.variables)?;
    let states = PackedStates::new(&p, s)?;
    check_initial_indices(&s.initial, s.nodes.len())?;
    let mut check = StrategyCheck::new(spec, s, semantics, p, states);
    check.check_initial_validity()?;
    check.check_initial_coverage()?;
    let reached = reachable(s.nodes.len(), &s.initial, |u| &s.nodes[u].trans);
    let mut report = CheckReport {
        nodes: s.nodes.len(),
        initial_nodes: s.initial.len(),
        ..CheckReport::default()
    };
    let graph = check.check_edges(&reached, &mut report)?;
    check.check_cycles(&graph, &mut report)?;
    Ok(report)
}

/// The nodes' packed states, `words` words each.
struct PackedStates {
    words: usize,
    states: Vec<u64>,
}

impl PackedStates {
    /// Packs every node of `s`, rejecting the first malformed one.
    fn new(p: &Prepared<'_>, s: &Strategy) -> Result<PackedStates, CheckError> {
        let n = s.nodes.len();
        let w = p.words;
        let mut states = vec![0u64; n * w];
        for (i, node) in s.nodes.iter().enumerate() {
            let bad = |reason: String| CheckError::MalformedNode { node: i, reason };
            if node.state.len() != p.n_vars {
                return Err(bad(format!(
                    "state has {} values, the spec has {} variables",
                    node.state.len(),
                    p.n_vars
                )));
            }
            pack(&node.state, &mut states[i * w..(i + 1) * w]).map_err(|k| {
                bad(format!(
                    "value {} of variable {} is not 0 or 1",
                    node.state[k], s.variables[k]
                ))
            })?;
            if let Some(t) = node.trans.iter().find(|t| **t as usize >= n) {
                return Err(bad(format!("successor {t} is out of range ({n} nodes)")));
            }
        }
        Ok(PackedStates { words: w, states })
    }

    /// The packed state of node `i`.
    fn state(&self, i: usize) -> &[u64] {
        &self.states[i * self.words..(i + 1) * self.words]
    }
}

/// What the environment may do from one node.
struct EnvMoves {
    /// Allowed moves enumerated (all of them unless one is missing).
    count: usize,
    /// An allowed move that no successor carries.
    missing: Option<Vec<u64>>,
}

/// A well-formed strategy with its nodes packed, checked against the compiled spec
/// phase by phase.
struct StrategyCheck<'a> {
    spec: &'a Spec,
    s: &'a Strategy,
    semantics: InitSemantics,
    p: Prepared<'a>,
    nodes: PackedStates,
    /// All-zero packed state.
    zeros: Vec<u64>,
    /// What the initial nodes cover, then the inputs of the successors of the node
    /// being checked.
    keys: KeySet,
    /// Scratch for the inputs of a state.
    buf: Vec<u64>,
}

impl<'a> StrategyCheck<'a> {
    /// Gathers what the phases share.
    fn new(
        spec: &'a Spec,
        s: &'a Strategy,
        semantics: InitSemantics,
        p: Prepared<'a>,
        nodes: PackedStates,
    ) -> StrategyCheck<'a> {
        let w = p.words;
        StrategyCheck {
            spec,
            s,
            semantics,
            p,
            nodes,
            zeros: vec![0u64; w],
            keys: KeySet::new(w),
            buf: Vec::with_capacity(w),
        }
    }

    /// Checks that every initial node satisfies θe ∧ θs.
    fn check_initial_validity(&mut self) -> Result<(), CheckError> {
        for &i in &self.s.initial {
            let i = i as usize;
            let v = self.nodes.state(i);
            for (name, progs) in [
                ("ENV_INIT", &self.p.env_init),
                ("SYS_INIT", &self.p.sys_init),
            ] {
                if let Some(k) = first_false(progs, v, v, &mut self.p.scratch) {
                    return Err(CheckError::InitialViolation {
                        node: i,
                        state: self.p.show(v),
                        condition: format!("{name} conjunct {k}"),
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks that the initial nodes cover every input valuation with θe (Slugs), or
    /// every full valuation with θe ∧ θs (robotics).
    fn check_initial_coverage(&mut self) -> Result<(), CheckError> {
        let init_enum = self.initial_cover();
        let keys = &self.keys;
        let mut missing: Option<Vec<u64>> = None;
        init_enum.for_each(&self.zeros, &self.zeros, &mut self.p.ws, &mut |v| {
            if keys.contains(v) {
                true
            } else {
                missing = Some(v.to_vec());
                false
            }
        });
        if let Some(v) = missing {
            return Err(CheckError::MissingInitial {
                state: match self.semantics {
                    InitSemantics::Slugs => self.p.show_env(&v),
                    InitSemantics::Robotics => self.p.show(&v),
                },
                semantics: semantics_name(self.semantics),
            });
        }
        Ok(())
    }

    /// Fills `keys` with what the initial nodes cover (their inputs under Slugs
    /// semantics, their full states under robotics) and returns the enumerator of what
    /// they must cover.
    fn initial_cover(&mut self) -> Enumerator {
        let spec = self.spec;
        let w = self.p.words;
        self.keys.clear();
        let init_enum = match self.semantics {
            InitSemantics::Slugs => {
                for &i in &self.s.initial {
                    self.p.env_part(self.nodes.state(i as usize), &mut self.buf);
                    self.keys.push(&self.buf);
                }
                let fs: Vec<_> = spec.env_init.iter().map(|l| l.formula).collect();
                let order = self.p.vocab().env_vars().collect();
                Enumerator::new(&spec.arena, &fs, order, Target::Current, w)
            }
            InitSemantics::Robotics => {
                for &i in &self.s.initial {
                    self.keys.push(self.nodes.state(i as usize));
                }
                let fs: Vec<_> = spec
                    .env_init
                    .iter()
                    .chain(&spec.sys_init)
                    .map(|l| l.formula)
                    .collect();
                let order = self.p.vocab().iter().map(|(id, _)| id).collect();
                Enumerator::new(&spec.arena, &fs, order, Target::Current, w)
            }
        };
        self.keys.finish();
        init_enum
    }

    /// Checks the edges out of the reachable nodes; returns the graph of those edges
    /// with the assumptions and guarantees as labels.
    fn check_edges(
        &mut self,
        reached: &[bool],
        report: &mut CheckReport,
    ) -> Result<Graph, CheckError> {
        let mut graph = Graph::new(self.p.assumptions.len() + self.p.guarantees.len());
        for (u, &is_reached) in reached.iter().enumerate() {
            if is_reached {
                report.reachable_nodes += 1;
                self.check_node(u, &mut graph, report)?;
            }
            graph.end_node();
        }
        report.edges = graph.edges();
        Ok(graph)
    }

    /// Checks the successors of the reachable node `u`, adding the edges to `graph`,
    /// and that every environment move allowed there has one.
    fn check_node(
        &mut self,
        u: usize,
        graph: &mut Graph,
        report: &mut CheckReport,
    ) -> Result<(), CheckError> {
        self.keys.clear();
        let s = self.s;
        for &t in &s.nodes[u].trans {
            self.check_edge(u, t as usize, graph)?;
        }
        self.keys.finish();
        let moves = self.env_moves(u);
        if let Some(x) = moves.missing {
            let v = self.nodes.state(u);
            return Err(CheckError::MissingEnvMove {
                node: u,
                state: self.p.show(v),
                env_move: self.p.show_env(&x),
            });
        }
        report.env_moves += moves.count;
        if moves.count == 0 {
            report.env_deadlocks += 1;
        }
        Ok(())
    }

    /// Checks the safety of the edge from `u` to `t`, records the inputs of `t` in
    /// `keys` and adds the labelled edge to `graph`.
    fn check_edge(&mut self, u: usize, t: usize, graph: &mut Graph) -> Result<(), CheckError> {
        let v = self.nodes.state(u);
        let vt = self.nodes.state(t);
        if let Some(k) = self.p.env_violation(v, vt) {
            return Err(CheckError::EnvSafetyViolation {
                node: u,
                succ: Some(t),
                state: self.p.show(v),
                env_move: self.p.show_env(vt),
                conjunct: k,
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
        self.p.env_part(vt, &mut self.buf);
        self.keys.push(&self.buf);
        self.p.push_labelled_edge(graph, t, v, vt);
        Ok(())
    }

    /// Enumerates the environment moves allowed at node `u`, noting one that no
    /// successor carries.
    fn env_moves(&mut self, u: usize) -> EnvMoves {
        let keys = &self.keys;
        let mut count = 0usize;
        let mut missing: Option<Vec<u64>> = None;
        let v = self.nodes.state(u);
        self.p
            .env_moves
            .for_each(v, &self.zeros, &mut self.p.trans_ws, &mut |x| {
                count += 1;
                if keys.contains(x) {
                    true
                } else {
                    missing = Some(x.to_vec());
                    false
                }
            });
        EnvMoves { count, missing }
    }

    /// Checks, for each guarantee, that none of the SCCs avoiding it meets every
    /// assumption.
    fn check_cycles(&self, graph: &Graph, report: &mut CheckReport) -> Result<(), CheckError> {
        let na = self.p.assumptions.len();
        let required: Vec<usize> = (0..na).collect();
        for j in 0..self.p.guarantees.len() {
            report.scc_passes += 1;
            let keep = |e: usize| !graph.label(e, na + j);
            if let Some(u) = graph.find_component(&keep, &required) {
                return Err(CheckError::LosingCycle {
                    node: u,
                    state: self.p.show(self.nodes.state(u)),
                    guarantee: j,
                });
            }
        }
        Ok(())
    }
}
