//! Exploration: the reachable game of a spec, built once from its initial states into a
//! [`Graph`] with interned reply sets.
//!
//! States are processed in id order (breadth-first). For each environment move x' of a
//! state v the reply-set key (x', and the bits of v that ρs and the edge-level labels
//! read) is looked up; only a new key enumerates the system's replies (through the
//! [`ReplyCache`]) and interns their targets, so a choice node whose key was seen before
//! costs one hash lookup. State ids are given in the order targets are first met, which
//! is the order of the old one-edge-per-reply exploration.

use super::bitset::BitSet;
use super::graph::{Graph, InitGroup, Label};
use super::replies::ReplyCache;
use super::states::StateStore;
use super::{past, Deadline, GameError};
use crate::logic::enumerate::{Enumerator, Target, Workspace};
use crate::logic::succ::{FastEnumerator, FastWorkspace};
use crate::logic::{set_bit, FormulaArena, NodeId, Player, Program, VarId};
use crate::spec::Spec;
use std::time::Instant;

/// A liveness formula compiled for labelling edges.
struct Goal {
    program: Program,
    /// Reads a primed variable (else it is evaluated once per state).
    primed: bool,
    /// Reads a primed system variable (else it is stored per choice node).
    reads_sys_next: bool,
}

impl Goal {
    fn new(arena: &FormulaArena, spec: &Spec, f: NodeId) -> Goal {
        Goal {
            program: Program::compile(arena, f),
            primed: arena.support(f).iter().any(|(_, p)| *p),
            reads_sys_next: mentions(arena, spec, f, Player::Sys, true),
        }
    }
}

fn mentions(arena: &FormulaArena, spec: &Spec, f: NodeId, player: Player, primed: bool) -> bool {
    arena
        .support(f)
        .iter()
        .any(|(v, p)| *p == primed && spec.vocab.player(*v) == player)
}

/// Explores the reachable game of `spec` from its initial states.
pub fn explore(spec: &Spec, max_states: usize, max_bytes: usize) -> Result<Graph, GameError> {
    explore_until(spec, max_states, max_bytes, None)
}

/// How often (in states interned or edges added) exploration looks at the clock: often
/// enough to stop within milliseconds, rarely enough to cost nothing measurable.
const CLOCK_EVERY: usize = 256;

/// Counts exploration steps and looks at the clock every [`CLOCK_EVERY`] of them.
struct Clock {
    ticks: usize,
    deadline: Option<Deadline>,
}

impl Clock {
    fn new(deadline: Option<Deadline>) -> Clock {
        Clock { ticks: 0, deadline }
    }

    /// Counts one step; true when this step looked at the clock and the deadline passed.
    fn step(&mut self) -> bool {
        self.ticks += 1;
        self.ticks.is_multiple_of(CLOCK_EVERY) && past(self.deadline)
    }
}

/// Bytes per item of the finished graph (see [`Graph::heap_bytes`]), so exploration can
/// stop before the graph outgrows its memory budget.
struct Budget {
    per_state: usize,
    per_choice: usize,
    per_set: usize,
    per_entry: usize,
    max_states: usize,
    max_bytes: usize,
}

impl Budget {
    fn over(&self, states: usize, choices: usize, sets: usize, entries: usize) -> bool {
        states > self.max_states
            || states * self.per_state
                + choices * self.per_choice
                + sets * self.per_set
                + entries * self.per_entry
                > self.max_bytes
    }
}

/// [`explore`] that also stops with [`GameError::TimeLimit`] once `deadline` has passed.
pub fn explore_until(
    spec: &Spec,
    max_states: usize,
    max_bytes: usize,
    deadline: Option<Deadline>,
) -> Result<Graph, GameError> {
    let start = Instant::now();
    let arena = &spec.arena;
    let words = spec.vocab.words();
    let env_vars: Vec<VarId> = spec.vocab.env_vars().collect();
    let sys_vars: Vec<VarId> = spec.vocab.sys_vars().collect();

    // ρe may only constrain x'; Slugs lets it mention y' too (then the system may win by
    // making the environment break its safety), which we do not support yet.
    let env_safety = spec.env_safety();
    if let Some(&f) = env_safety
        .iter()
        .find(|&&f| mentions(arena, spec, f, Player::Sys, true))
    {
        let (v, _) = arena
            .support(f)
            .into_iter()
            .find(|(v, p)| *p && spec.vocab.player(*v) == Player::Sys)
            .unwrap_or((VarId(0), true));
        return Err(GameError::Unsupported(format!(
            "environment safety mentions the next value of system variable '{}'",
            spec.vocab.name(v)
        )));
    }
    let n_vars = spec.vocab.len();
    let env_enum = FastEnumerator::new(arena, &env_safety, env_vars, words, n_vars);
    let sys_safety = spec.sys_safety();
    let sys_enum = FastEnumerator::new(arena, &sys_safety, sys_vars, words, n_vars);
    let mut replies = ReplyCache::new(arena, &sys_safety, &spec.vocab);

    let mut states = StateStore::new(words);
    let mut init = Vec::new();
    enumerate_initial(
        spec,
        &mut states,
        &mut init,
        max_states,
        max_bytes,
        deadline,
    )?;

    let goals: Vec<Goal> = spec
        .assumptions()
        .iter()
        .chain(spec.guarantees().iter())
        .map(|&f| Goal::new(arena, spec, f))
        .collect();
    let n_assumptions = spec.assumptions().len();
    // The replies after (v, x') and the entry-level labels on them depend on x' and on
    // these bits of v only: the reply set's key.
    let mut key_mask = vec![0u64; words];
    for &f in sys_safety.iter().chain(
        spec.assumptions()
            .iter()
            .chain(spec.guarantees().iter())
            .zip(&goals)
            .filter(|(_, g)| g.reads_sys_next)
            .map(|(f, _)| f),
    ) {
        for (v, primed) in arena.support(f) {
            if !primed {
                set_bit(&mut key_mask, v.index(), true);
            }
        }
    }
    let mut bits: Vec<BitSet> = vec![BitSet::new(0); goals.len()];
    let choice_goals = goals.iter().filter(|g| !g.reads_sys_next).count();
    let entry_goals = goals.len() - choice_goals;
    let budget = Budget {
        per_state: words * 8 + 16,
        per_choice: 12 + choice_goals.div_ceil(8),
        // The key, its CSR slot and its hash-index slot.
        per_set: 2 * words * 8 + 4 + 8 + 9,
        per_entry: 12 + entry_goals.div_ceil(8),
        max_states,
        max_bytes,
    };

    let mut sets = StateStore::new(2 * words);
    let mut state_choices = vec![0u32];
    let mut choice_state: Vec<u32> = Vec::new();
    let mut choice_set: Vec<u32> = Vec::new();
    let mut set_entries = vec![0u32];
    let mut entry_target: Vec<u32> = Vec::new();
    let mut n_edges = 0usize;
    let mut env_ws = FastWorkspace::default();
    env_ws.stop_at = deadline.map(|d| d.at);
    let mut sys_ws = FastWorkspace::default();
    sys_ws.stop_at = deadline.map(|d| d.at);
    let mut scratch = Vec::new();
    let zero = vec![0u64; words];
    let mut key = vec![0u64; 2 * words];
    let mut overflow = false;
    let mut timed_out = false;
    let mut clock = Clock::new(deadline);

    let mut s = 0u32;
    while (s as usize) < states.len() {
        let cur: Vec<u64> = states.get(s).to_vec();
        // Unprimed liveness formulas depend on the source state only.
        let here: Vec<Option<bool>> = goals
            .iter()
            .map(|g| (!g.primed).then(|| g.program.eval(&cur, &zero, &mut scratch)))
            .collect();
        for i in 0..words {
            key[words + i] = cur[i] & key_mask[i];
        }
        env_enum.for_each(&cur, &zero, &mut env_ws, &mut |xn: &[u64]| {
            choice_state.push(s);
            for (k, g) in goals.iter().enumerate().filter(|(_, g)| !g.reads_sys_next) {
                let v = here[k].unwrap_or_else(|| g.program.eval(&cur, xn, &mut scratch));
                bits[k].push(v);
            }
            key[..words].copy_from_slice(xn);
            let (r, new) = sets.intern(&key);
            choice_set.push(r);
            if new {
                replies.for_each(&sys_enum, &mut sys_ws, &cur, xn, &mut |next: &[u64]| {
                    let (t, _) = states.intern(next);
                    entry_target.push(t);
                    for (k, g) in goals.iter().enumerate().filter(|(_, g)| g.reads_sys_next) {
                        let v = here[k].unwrap_or_else(|| g.program.eval(&cur, next, &mut scratch));
                        bits[k].push(v);
                    }
                    if budget.over(
                        states.len(),
                        choice_state.len(),
                        sets.len(),
                        entry_target.len(),
                    ) {
                        overflow = true;
                        return false;
                    }
                    if clock.step() {
                        timed_out = true;
                        return false;
                    }
                    true
                });
                set_entries.push(entry_target.len() as u32);
                timed_out |= sys_ws.interrupted;
            }
            n_edges += (set_entries[r as usize + 1] - set_entries[r as usize]) as usize;
            if budget.over(
                states.len(),
                choice_state.len(),
                sets.len(),
                entry_target.len(),
            ) {
                overflow = true;
            }
            if clock.step() {
                timed_out = true;
            }
            !overflow && !timed_out
        });
        timed_out |= env_ws.interrupted;
        // States without environment moves add no ticks above: count the state itself.
        timed_out |= clock.step();
        if let Some(d) = deadline.filter(|_| timed_out) {
            return Err(GameError::TimeLimit {
                phase: "exploring the game",
                states: states.len(),
                edges: choice_state.len() + n_edges,
                limit: d.limit,
            });
        }
        if overflow {
            return Err(if states.len() > max_states {
                GameError::StateLimit {
                    states: states.len(),
                    edges: n_edges,
                    limit: max_states,
                }
            } else {
                GameError::MemoryLimit {
                    states: states.len(),
                    edges: n_edges,
                    limit_bytes: max_bytes,
                }
            });
        }
        state_choices.push(choice_state.len() as u32);
        s += 1;
    }

    let n_states = states.len();
    let n_sets = set_entries.len() - 1;
    let mut entry_set = vec![0u32; entry_target.len()];
    for r in 0..n_sets {
        for e in set_entries[r]..set_entries[r + 1] {
            entry_set[e as usize] = r as u32;
        }
    }
    let (set_user_start, set_users) = group_by(&choice_set, n_sets);
    let (rev_start, rev_entries) = group_by(&entry_target, n_states);
    let mut labels = goals
        .iter()
        .zip(bits)
        .map(|(g, b)| {
            if g.reads_sys_next {
                Label::Entry(b)
            } else {
                Label::Choice(b)
            }
        })
        .collect::<Vec<_>>();
    let guarantees = labels.split_off(n_assumptions);
    Ok(Graph {
        n_env: spec.vocab.n_env(),
        n_vars: spec.vocab.len(),
        states,
        state_choices,
        choice_state,
        choice_set,
        set_key: sets.into_words(),
        set_entries,
        entry_target,
        entry_set,
        set_user_start,
        set_users,
        rev_start,
        rev_entries,
        assumptions: labels,
        guarantees,
        init,
        build_seconds: start.elapsed().as_secs_f64(),
    })
}

/// Groups the indices `0..of.len()` by their value in `0..n` (a counting sort): the
/// indices with value `v` are `items[start[v]..start[v+1]]`, in increasing order.
fn group_by(of: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for &v in of {
        start[v as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; of.len()];
    for (i, &v) in of.iter().enumerate() {
        items[fill[v as usize] as usize] = i as u32;
        fill[v as usize] += 1;
    }
    (start, items)
}

/// Enumerates every x with θe and, for each, every y with θs (and the parts of θe that
/// mention system variables), interning the initial states.
fn enumerate_initial(
    spec: &Spec,
    states: &mut StateStore,
    init: &mut Vec<InitGroup>,
    max_states: usize,
    max_bytes: usize,
    deadline: Option<Deadline>,
) -> Result<(), GameError> {
    let arena = &spec.arena;
    let words = spec.vocab.words();
    let mut env_only = Vec::new();
    let mut sys_side = spec.formulas(crate::spec::Section::SysInit);
    for f in spec.formulas(crate::spec::Section::EnvInit) {
        if mentions(arena, spec, f, Player::Sys, false) {
            sys_side.push(f);
        } else {
            env_only.push(f);
        }
    }
    let x_enum = Enumerator::new(
        arena,
        &env_only,
        spec.vocab.env_vars().collect(),
        Target::Current,
        words,
    );
    let y_enum = Enumerator::new(
        arena,
        &sys_side,
        spec.vocab.sys_vars().collect(),
        Target::Current,
        words,
    );
    let zero = vec![0u64; words];
    let mut xws = Workspace::default();
    xws.stop_at = deadline.map(|d| d.at);
    let mut yws = Workspace::default();
    yws.stop_at = deadline.map(|d| d.at);
    let mut overflow = false;
    let mut timed_out = false;
    // The stored words of each state plus its id in its group (the hash index is
    // counted by `StateStore::heap_bytes` later; this is the dominant part), and of each
    // group: groups count too, since with an unsatisfiable θs every x makes an empty one.
    let per_state = words * 8 + 8;
    let per_group = words * 8 + std::mem::size_of::<InitGroup>();
    let mut clock = Clock::new(deadline);
    x_enum.for_each(&zero, &zero, &mut xws, &mut |x: &[u64]| {
        let mut group = InitGroup {
            env: x.to_vec(),
            states: Vec::new(),
        };
        y_enum.for_each(&zero, x, &mut yws, &mut |xy: &[u64]| {
            let (id, _) = states.intern(xy);
            group.states.push(id);
            if states.len() > max_states || states.len().saturating_mul(per_state) > max_bytes {
                overflow = true;
                return false;
            }
            if clock.step() {
                timed_out = true;
                return false;
            }
            true
        });
        init.push(group);
        if init.len() > max_states || states.len() * per_state + init.len() * per_group > max_bytes
        {
            overflow = true;
        }
        timed_out |= yws.interrupted;
        if clock.step() {
            timed_out = true;
        }
        !overflow && !timed_out
    });
    timed_out |= xws.interrupted;
    if let Some(d) = deadline.filter(|_| timed_out) {
        return Err(GameError::TimeLimit {
            phase: "enumerating the initial states",
            states: states.len(),
            edges: 0,
            limit: d.limit,
        });
    }
    if overflow {
        return Err(if states.len().max(init.len()) > max_states {
            GameError::StateLimit {
                states: states.len(),
                edges: 0,
                limit: max_states,
            }
        } else {
            GameError::MemoryLimit {
                states: states.len(),
                edges: 0,
                limit_bytes: max_bytes,
            }
        });
    }
    Ok(())
}
