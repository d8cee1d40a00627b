//! The repair game: the task's game with every candidate skill present, built once, in
//! which candidates are switched on and off per solve.
//!
//! The model plus every candidate is encoded with the task and explored once. A state
//! runs at most one skill (the skills' mutual exclusion), and no skill runs at the
//! start, so a candidate that is off is exactly a candidate whose states the system
//! never enters: the game of the model plus a set S of candidates is the part of the
//! whole game reachable from the initial states through states that run no skill, an
//! existing skill or a candidate of S ([`Graph::restrict`]). The environment's moves
//! are the same in both (they follow the running skill), and so are the system's
//! replies into those states (a reply choosing an existing skill has every candidate
//! false, which the encoding of S alone demands too). `tests/repair.rs` checks that the
//! sub-game has the states, choice nodes and edges of the encoded spec and its answer.

use super::index::EntryIndex;
use super::RepairError;
use crate::game::extract::{self, counter_walk};
use crate::game::fixpoint::{winning_until, Winning};
use crate::game::graph::explore_until;
use crate::game::restrict::SubGame;
use crate::game::{losing_start, BitSet, Deadline, GameError, Graph, InitSemantics, SolveOptions};
use crate::logic::get_bit;
use crate::skills::encode::encode_with_predicates;
use crate::skills::{Predicate, Skill, SkillModel};
use crate::spec::Spec;

/// No skill runs in a state.
const IDLE: u32 = u32::MAX;

/// The environment bits (the first `n_env`) of word `w` of a packed state.
fn env_mask(w: usize, n_env: usize) -> u64 {
    let lo = w * 64;
    if n_env >= lo + 64 {
        u64::MAX
    } else if n_env <= lo {
        0
    } else {
        (1u64 << (n_env - lo)) - 1
    }
}

/// The candidate running in state `s`, given the skill variable running per state and
/// the number of existing skill variables (candidates follow them).
fn candidate_running(running: &[u32], existing: usize, s: u32) -> Option<usize> {
    let k = running[s as usize];
    (k != IDLE && k as usize >= existing).then(|| k as usize - existing)
}

/// The whole repair game and what a solve needs to switch candidates.
pub struct RepairGame {
    /// The encoded spec of the model with every candidate.
    pub spec: Spec,
    /// Its explored game.
    pub graph: Graph,
    /// Variable names of the spec (environment first).
    names: Vec<String>,
    /// Skill variables of the model alone (candidates follow them).
    existing: usize,
    /// Per state: the skill variable running (`IDLE`: none).
    running: Vec<u32>,
    /// The reply sets' entries by the candidate they lead to.
    index: EntryIndex,
    /// The winning region of the whole game (every candidate on): a superset of the
    /// winning region of every sub-game, since a sub-game's winning strategy is one of
    /// the whole game's.
    upper: BitSet,
    /// Per candidate: a candidate that covers it (offers every choice it offers, with
    /// the same effect), or itself.
    cover: Vec<usize>,
    semantics: InitSemantics,
    deadline: Option<Deadline>,
}

/// What one solve with a set of candidates found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Attempt {
    /// Whether the task is realizable with the candidates on.
    pub realizable: bool,
    /// When unrealizable: the candidates that are off and that the system could pick at
    /// some choice node the environment's counter-strategy visits (sorted). Any repair
    /// that contains the candidates on must contain one of these.
    pub cut: Vec<usize>,
    /// When unrealizable: the skill variables running in counter-strategy states whose
    /// environment move leaves the system no reply (Algorithm 1's A_n.o.t.), sorted.
    pub dead_end_skills: Vec<usize>,
    /// States of the sub-game solved.
    pub states: usize,
    /// When realizable and asked for: the candidates' uses ([`RepairGame::uses`]).
    pub uses: Option<Uses>,
}

/// Per candidate of a set: the environment valuations (packed words, system bits zero)
/// at which a strategy starts it.
pub type Uses = Vec<Vec<Vec<u64>>>;

/// Names for `m` candidate skills: `new_<c>`, or `newK_<c>` for the first K such that
/// no name of the model and no word of the task starts with the prefix.
pub fn candidate_names(model: &SkillModel, task: &str, m: usize) -> Vec<String> {
    let prefix = candidate_prefix(model, task);
    (0..m).map(|c| format!("{prefix}{c}")).collect()
}

fn candidate_prefix(model: &SkillModel, task: &str) -> String {
    let mut words: Vec<&str> = task
        .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == '.' || c == '@'))
        .filter(|w| !w.is_empty())
        .collect();
    words.extend(model.symbols.iter().map(|s| s.name.as_str()));
    words.extend(model.skills.iter().map(|s| s.name.as_str()));
    (0..)
        .map(|k: u32| {
            if k == 0 {
                "new_".to_string()
            } else {
                format!("new{k}_")
            }
        })
        .find(|p| !words.iter().any(|w| w.starts_with(p.as_str())))
        .unwrap_or_default()
}

impl RepairGame {
    /// Encodes `model` with the candidate skills `candidates` (one partition each; a
    /// candidate's index is its position here) and the task, and explores the game
    /// once, within the limits of `opts` (its `deadline` also bounds every later
    /// solve). `cover[c]` is a candidate with the same effect whose precondition
    /// contains candidate c's (or c itself): while it is on, c adds nothing.
    pub fn build(
        model: &SkillModel,
        candidates: &[Skill],
        cover: &[usize],
        predicates: &[Predicate],
        task: &str,
        file: &str,
        opts: &SolveOptions,
    ) -> Result<RepairGame, RepairError> {
        let mut all = model.clone();
        all.skills.extend(candidates.iter().cloned());
        let spec = encode_with_predicates(&all, predicates, task, file)?;
        let graph = explore_until(&spec, opts.max_states, opts.max_graph_bytes, opts.deadline)?;
        let existing = model.skill_vars().len();
        let n_env = spec.vocab.n_env();
        let skills = existing + candidates.len();
        let running: Vec<u32> = (0..graph.n_states() as u32)
            .map(|s| {
                let words = graph.states.get(s);
                (0..skills)
                    .find(|&k| get_bit(words, n_env + k))
                    .map_or(IDLE, |k| k as u32)
            })
            .collect();
        let vars = spec.vocab.iter().map(|(_, v)| v.name.clone()).collect();
        let timeout = |d: Deadline| GameError::TimeLimit {
            phase: "solving the repair game",
            states: graph.n_states(),
            edges: graph.n_choices() + graph.n_entries(),
            limit: d.limit,
        };
        let upper = winning_until(&graph, opts.deadline).map_err(timeout)?.z;
        let index = EntryIndex::new(&graph, &|t| candidate_running(&running, existing, t));
        Ok(RepairGame {
            index,
            upper,
            cover: (0..candidates.len())
                .map(|c| cover.get(c).copied().unwrap_or(c))
                .collect(),
            spec,
            graph,
            names: vars,
            existing,
            running,
            semantics: opts.semantics,
            deadline: opts.deadline,
        })
    }

    /// Per factor of `model` (the model the game was built from), whether some state
    /// of the game holds none of the factor's symbols (symbols are the spec's first
    /// variables, in model order).
    pub fn gaps(&self, model: &SkillModel) -> Vec<bool> {
        let factors: Vec<Vec<usize>> = (0..model.factors.len())
            .map(|f| model.symbols_of(f))
            .collect();
        let mut gap = vec![false; factors.len()];
        for s in 0..self.graph.n_states() as u32 {
            let words = self.graph.states.get(s);
            for (f, syms) in factors.iter().enumerate() {
                if !gap[f] && !syms.iter().any(|&i| get_bit(words, i)) {
                    gap[f] = true;
                }
            }
        }
        gap
    }

    /// The name of skill variable `k` (existing skills first, then candidates).
    pub fn skill_name(&self, k: usize) -> &str {
        &self.names[self.spec.vocab.n_env() + k]
    }

    /// The candidate running in state `s` of the whole game, if any.
    fn candidate_at(&self, s: u32) -> Option<usize> {
        candidate_running(&self.running, self.existing, s)
    }

    /// The sub-game with candidates `on` (indices into the candidate space) switched on.
    pub fn sub_game(&self, on: &[usize]) -> SubGame {
        self.sub_game_limited(on, &[])
    }

    /// The environment part of state `s` of the whole game (packed words, system bits
    /// zero).
    fn env_part(&self, s: u32) -> Vec<u64> {
        let n_env = self.spec.vocab.n_env();
        self.graph
            .states
            .get(s)
            .iter()
            .enumerate()
            .map(|(w, &v)| v & env_mask(w, n_env))
            .collect()
    }

    /// Whether the environment part of state `s` is one of `allowed`.
    fn env_part_in(&self, s: u32, allowed: &[Vec<u64>]) -> bool {
        let n_env = self.spec.vocab.n_env();
        let words = self.graph.states.get(s);
        allowed.iter().any(|a| {
            a.iter()
                .zip(words)
                .enumerate()
                .all(|(w, (&x, &v))| x == v & env_mask(w, n_env))
        })
    }

    /// [`RepairGame::sub_game`] where candidate `on[i]` may only start at the
    /// environment valuations `limits[i]` when that is given: the game of a candidate
    /// whose precondition is exactly those valuations.
    fn sub_game_limited(&self, on: &[usize], limits: &[Option<Vec<Vec<u64>>>]) -> SubGame {
        let n = self.graph.n_states();
        let mut keep = BitSet::new(n);
        let mut slot = vec![usize::MAX; on.iter().max().map_or(0, |&m| m + 1)];
        for (i, &c) in on.iter().enumerate() {
            slot[c] = i;
        }
        for s in 0..n as u32 {
            let ok = match self.candidate_at(s) {
                None => true,
                Some(c) => match slot.get(c) {
                    Some(&i) if i != usize::MAX => match limits.get(i) {
                        Some(Some(allowed)) => self.env_part_in(s, allowed),
                        _ => true,
                    },
                    _ => false,
                },
            };
            if ok {
                keep.insert(s as usize);
            }
        }
        let mut on_sorted = on.to_vec();
        on_sorted.sort_unstable();
        self.graph
            .restrict_by(&keep, &|r, out| self.index.entries_for(r, &on_sorted, out))
    }

    /// Whether the task is realizable with candidates `on`, each `on[i]` started only
    /// at `limits[i]` where given (see `RepairGame::sub_game_limited`). If so, any
    /// candidates with the same effects whose preconditions hold at those valuations
    /// work too (they offer at least these choices).
    pub fn realizable_limited(
        &self,
        on: &[usize],
        limits: &[Option<Vec<Vec<u64>>>],
    ) -> Result<bool, GameError> {
        let sub = self.sub_game_limited(on, limits);
        let g = &sub.graph;
        let win = winning_until(g, self.deadline).map_err(|d| self.timeout(g, d))?;
        Ok(losing_start(g, &win.z, self.semantics).is_none())
    }

    /// When the task is realizable with candidates `on`: for each of them (in the order
    /// of `on`), the environment valuations (packed words, system bits zero) at which a
    /// winning strategy starts it. A candidate with the same effect whose precondition
    /// holds at all of these can take its place: the strategy with one renamed for the
    /// other wins too (no formula of the task names a candidate).
    pub fn uses(&self, on: &[usize]) -> Result<Option<Uses>, GameError> {
        let sub = self.sub_game(on);
        let g = &sub.graph;
        let win = winning_until(g, self.deadline).map_err(|d| self.timeout(g, d))?;
        if losing_start(g, &win.z, self.semantics).is_some() {
            return Ok(None);
        }
        Ok(Some(self.uses_in(&sub, &win, on)))
    }

    /// The uses of candidates `on` by a strategy of the realizable sub-game `sub` with
    /// winning region `win`.
    fn uses_in(&self, sub: &SubGame, win: &Winning, on: &[usize]) -> Uses {
        let g = &sub.graph;
        // Starting a candidate only where the strategy must leaves more candidates
        // whose preconditions hold wherever it does.
        let mut avoid = BitSet::new(g.n_states());
        for (i, &s) in sub.state_of.iter().enumerate() {
            if self.candidate_at(s).is_some() {
                avoid.insert(i);
            }
        }
        let machine = extract::machine(g, win, Some(&avoid));
        let mut uses: Uses = vec![Vec::new(); on.len()];
        for &(s, _) in &machine.nodes {
            let whole = sub.state_of[s as usize];
            let Some(i) = self
                .candidate_at(whole)
                .and_then(|cand| on.iter().position(|&c| c == cand))
            else {
                continue;
            };
            let words = self.env_part(whole);
            if !uses[i].contains(&words) {
                uses[i].push(words);
            }
        }
        uses
    }

    fn timeout(&self, g: &Graph, d: Deadline) -> GameError {
        GameError::TimeLimit {
            phase: "solving the repair game",
            states: g.n_states(),
            edges: g.n_choices() + g.n_entries(),
            limit: d.limit,
        }
    }

    /// Solves the task with candidates `on` switched on; when unrealizable, also the
    /// cut and the dead-end skills of the environment's counter-strategy.
    pub fn solve(&self, on: &[usize]) -> Result<Attempt, GameError> {
        self.solve_with(on, false)
    }

    /// [`RepairGame::solve`], and when realizable and `want_uses`, the candidates' uses
    /// (as [`RepairGame::uses`]) from the same fixpoint.
    pub fn solve_with(&self, on: &[usize], want_uses: bool) -> Result<Attempt, GameError> {
        let sub = self.sub_game(on);
        let g = &sub.graph;
        let win = winning_until(g, self.deadline).map_err(|d| self.timeout(g, d))?;
        let Some((start, dead)) = losing_start(g, &win.z, self.semantics) else {
            return Ok(Attempt {
                realizable: true,
                states: g.n_states(),
                uses: want_uses.then(|| self.uses_in(&sub, &win, on)),
                ..Attempt::default()
            });
        };
        let play = counter_walk(g, &win, &start, dead);
        let mut cut = Vec::new();
        let mut dead_end_skills = Vec::new();
        for (node, &c) in play.moves.iter().enumerate() {
            if c == u32::MAX {
                continue;
            }
            let whole = sub.choice_of[c as usize];
            let set = self.graph.choice_set[whole as usize];
            for &(cand, e) in self.index.candidate_entries(set) {
                let (cand, t) = (cand as usize, self.graph.entry_target[e as usize]);
                // A reply into a state that no set of candidates makes winning cannot
                // help: the environment wins from there whatever else is on. A
                // candidate whose cover is on offers nothing new: the environment
                // answers it as it answers the cover.
                if self.upper.contains(t as usize) && !on.contains(&self.cover[cand]) {
                    cut.push(cand);
                }
            }
            if g.edges(c).is_empty() {
                let k = self.running[sub.state_of[play.states[node] as usize] as usize];
                if k != IDLE {
                    dead_end_skills.push(k as usize);
                }
            }
        }
        cut.sort_unstable();
        cut.dedup();
        cut.retain(|c| !on.contains(c));
        dead_end_skills.sort_unstable();
        dead_end_skills.dedup();
        Ok(Attempt {
            realizable: false,
            cut,
            dead_end_skills,
            states: g.n_states(),
            uses: None,
        })
    }
}
