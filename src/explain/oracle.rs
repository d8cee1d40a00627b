//! Whether a spec with only some of its candidate lines is unrealizable: by one game
//! explored once and restricted per question, or by a fresh solve per question.
//!
//! The reused game is the game of the spec *without* any candidate line, explored
//! once, with every candidate safety line and goal attached as a label (an extra
//! liveness formula, so the explorer stores its value per choice node or per reply-set
//! entry and keys the reply sets by every bit it reads) and every candidate initial
//! line evaluated on each initial state. Keeping a set of candidates then only removes
//! replies, choice-level replies and initial states and picks guarantees: the sub-game
//! of `Graph::restrict_choices`, solved by the same fixpoint. That game is a superset
//! of every sub-spec's reachable game, so it can be much larger than the spec's own; it
//! is explored under a state budget and the fresh solve is used when it does not fit.

use super::lines::{with_only, Candidate, Kind};
use super::{ExplainError, Solver};
use crate::game::graph::Label;
use crate::game::restrict::Filter;
use crate::game::{self, BitSet, GameError, Graph, SolveOptions};
use crate::logic::eval::Program;
use crate::spec::{Line, Origin, Spec};
use hashbrown::HashMap;

/// Answers "is the spec with these candidates kept unrealizable?".
pub trait Oracle {
    /// Whether the spec with `candidates[i]` kept exactly where `keep[i]` is
    /// unrealizable.
    fn unrealizable(&mut self, keep: &[bool]) -> Result<bool, ExplainError>;
    /// Games solved so far.
    fn solves(&self) -> usize;
}

/// A fresh solve of the sub-spec for every question, by the caller's solver.
pub struct FreshSolve<'a> {
    spec: &'a Spec,
    candidates: &'a [Candidate],
    solver: &'a dyn Solver,
    opts: SolveOptions,
    solves: usize,
}

impl<'a> FreshSolve<'a> {
    /// Solves sub-specs of `spec` with `solver` under `opts` (strategies are never
    /// built).
    pub fn new(
        spec: &'a Spec,
        candidates: &'a [Candidate],
        solver: &'a dyn Solver,
        opts: &SolveOptions,
    ) -> Self {
        let opts = SolveOptions {
            strategy: false,
            counter_strategy: false,
            ..opts.clone()
        };
        FreshSolve {
            spec,
            candidates,
            solver,
            opts,
            solves: 0,
        }
    }
}

impl Oracle for FreshSolve<'_> {
    fn unrealizable(&mut self, keep: &[bool]) -> Result<bool, ExplainError> {
        self.solves += 1;
        let sub = with_only(self.spec, self.candidates, keep);
        Ok(!self.solver.realizable(&sub, &self.opts)?)
    }

    fn solves(&self) -> usize {
        self.solves
    }
}

/// The game of the spec without candidates, explored once, restricted per question.
pub struct ReusedGame<'a> {
    graph: Graph,
    candidates: &'a [Candidate],
    /// Guarantees of the spec without candidates (the first labels of the graph).
    base_goals: usize,
    /// For each candidate goal or safety line, its label among the graph's guarantees.
    label: Vec<Option<usize>>,
    /// For each initial state (by id), the candidate initial lines it violates.
    init_fails: HashMap<u32, Vec<usize>>,
    opts: SolveOptions,
    solves: usize,
}

impl<'a> ReusedGame<'a> {
    /// Explores the game of `spec` without its candidates, with the candidates as
    /// labels, under the limits of `explore` and `max_states`; `None` when it exceeds
    /// them (then use [`FreshSolve`]). Its questions are solved under `opts`.
    pub fn new(
        spec: &Spec,
        candidates: &'a [Candidate],
        explore: &SolveOptions,
        max_states: usize,
        opts: &SolveOptions,
    ) -> Result<Option<Self>, GameError> {
        let mut relaxed = with_only(spec, candidates, &vec![false; candidates.len()]);
        let base_goals = relaxed.sys_liveness.len();
        let mut label = vec![None; candidates.len()];
        // Goals first, then safety lines, each appended as a guarantee label.
        for kind in [Kind::Goal, Kind::Safety] {
            for (i, c) in candidates.iter().enumerate() {
                if c.kind() == kind {
                    label[i] = Some(relaxed.sys_liveness.len());
                    relaxed.sys_liveness.push(Line {
                        formula: c.line(spec).formula,
                        origin: Origin::Generated,
                    });
                }
            }
        }
        let graph = match game::graph::explore_until(
            &relaxed,
            max_states,
            explore.max_graph_bytes,
            explore.deadline,
        ) {
            Ok(g) => g,
            Err(GameError::StateLimit { .. } | GameError::MemoryLimit { .. }) => return Ok(None),
            Err(e) => return Err(e),
        };
        let init_fails = initial_failures(spec, candidates, &graph);
        let opts = SolveOptions {
            strategy: false,
            counter_strategy: false,
            ..opts.clone()
        };
        Ok(Some(ReusedGame {
            graph,
            candidates,
            base_goals,
            label,
            init_fails,
            opts,
            solves: 0,
        }))
    }

    /// States of the explored game.
    pub fn states(&self) -> usize {
        self.graph.n_states()
    }

    /// The sub-game in which the kept candidates hold.
    fn sub_game(&self, keep: &[bool]) -> Graph {
        let g = &self.graph;
        let kept_safety: Vec<&Label> = self
            .candidates
            .iter()
            .enumerate()
            .filter(|&(i, c)| keep[i] && c.kind() == Kind::Safety)
            .filter_map(|(i, _)| self.label[i].map(|l| &g.guarantees[l]))
            .collect();
        let (by_choice, by_entry): (Vec<&Label>, Vec<&Label>) = kept_safety
            .into_iter()
            .partition(|l| matches!(l, Label::Choice(_)));
        // Variant 1: a kept line fails on the choice node itself (no reply at all).
        let variant = |c: u32| u32::from(!by_choice.iter().all(|l| l.holds(c, 0)));
        let entries = |c: u32, out: &mut Vec<u32>| {
            if variant(c) == 0 {
                out.extend(
                    g.edges(c)
                        .filter(|&e| by_entry.iter().all(|l| l.holds(c, e))),
                );
            }
        };
        let filter = Filter {
            keep_choice: &|_| true,
            variant: &variant,
            entries: &entries,
        };
        let mut sub = g.restrict_choices(&filter, false);
        let mut goals: Vec<usize> = (0..self.base_goals).collect();
        goals.extend(
            self.candidates
                .iter()
                .enumerate()
                .filter(|&(i, c)| keep[i] && c.kind() == Kind::Goal)
                .filter_map(|(i, _)| self.label[i]),
        );
        let all = std::mem::take(&mut sub.graph.guarantees);
        sub.graph.guarantees = if goals.is_empty() {
            vec![Label::Choice(BitSet::full(sub.graph.n_choices()))]
        } else {
            goals.iter().map(|&j| all[j].clone()).collect()
        };
        let state_of = &sub.state_of;
        for grp in &mut sub.graph.init {
            grp.states.retain(|&s| {
                self.init_fails
                    .get(&state_of[s as usize])
                    .is_none_or(|fails| fails.iter().all(|&i| !keep[i]))
            });
        }
        sub.graph
    }
}

impl Oracle for ReusedGame<'_> {
    fn unrealizable(&mut self, keep: &[bool]) -> Result<bool, ExplainError> {
        self.solves += 1;
        let sub = self.sub_game(keep);
        let (solution, _) = game::solve_graph(&sub, &[], &self.opts)?;
        Ok(!solution.realizable)
    }

    fn solves(&self) -> usize {
        self.solves
    }
}

/// For each initial state of `graph`, the candidate initial lines of `spec` it violates
/// (states that violate none are left out).
fn initial_failures(
    spec: &Spec,
    candidates: &[Candidate],
    graph: &Graph,
) -> HashMap<u32, Vec<usize>> {
    let programs: Vec<(usize, Program)> = candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.kind() == Kind::Init)
        .map(|(i, c)| (i, Program::compile(&spec.arena, c.line(spec).formula)))
        .collect();
    let mut out = HashMap::new();
    if programs.is_empty() {
        return out;
    }
    let mut scratch = Vec::new();
    for grp in &graph.init {
        for &s in &grp.states {
            let words = graph.states.get(s);
            let fails: Vec<usize> = programs
                .iter()
                .filter(|(_, p)| !p.eval(words, words, &mut scratch))
                .map(|(i, _)| *i)
                .collect();
            if !fails.is_empty() {
                out.insert(s, fails);
            }
        }
    }
    out
}
