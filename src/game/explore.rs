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
use crate::logic::succ::{FastEnumerator, FastWorkspace, SplitCache};
use crate::logic::{set_bit, FormulaArena, NodeId, Player, Program, VarId};
use crate::spec::Spec;
use rayon::prelude::*;
use std::sync::Mutex;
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

/// How often (in states interned) initial-state enumeration looks at the clock: often
/// enough to stop within milliseconds, rarely enough to cost nothing measurable.
const CLOCK_EVERY: usize = 256;

/// Counts steps and looks at the clock every [`CLOCK_EVERY`] of them.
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

/// States per exploration chunk: enough work to share between threads, few enough
/// that the chunk's buffered moves stay small.
const CHUNK: usize = 4096;

/// What exploration needs of the spec, shared by all threads.
struct Context<'a> {
    words: usize,
    env_enum: &'a FastEnumerator,
    sys_enum: &'a FastEnumerator,
    goals: &'a [Goal],
    /// Goals stored per choice node (they do not read y'), and per entry.
    choice_ids: &'a [usize],
    entry_ids: &'a [usize],
    key: &'a SetKey,
    /// The system safety lines decided per choice node (see `explore_chunked`).
    guard: Option<&'a FastEnumerator>,
    deadline: Option<Deadline>,
}

/// The layout of a reply set's key: the words of x' that hold environment bits, then
/// the words of the current state v that the replies and the entry-level labels read,
/// masked, then (when the spec has guard lines) one word saying whether the guard
/// fails. Only those words, so that a skill game's key is one word, not two states.
struct SetKey {
    /// (word index, environment-bit mask) of x'.
    env: Vec<(usize, u64)>,
    /// (word index, mask) of v.
    cur: Vec<(usize, u64)>,
    /// Words appended: the guard word, or a zero word so that no key is empty.
    pad: usize,
    /// Words of a state.
    words: usize,
}

impl SetKey {
    fn new(env_mask: &[u64], cur_mask: &[u64], guarded: bool) -> SetKey {
        let nonzero = |mask: &[u64]| -> Vec<(usize, u64)> {
            mask.iter()
                .enumerate()
                .filter(|(_, &m)| m != 0)
                .map(|(i, &m)| (i, m))
                .collect()
        };
        let env = nonzero(env_mask);
        let cur = nonzero(cur_mask);
        let pad = usize::from(guarded || (env.is_empty() && cur.is_empty()));
        SetKey {
            env,
            cur,
            pad,
            words: env_mask.len(),
        }
    }

    /// Words per key.
    fn len(&self) -> usize {
        self.env.len() + self.cur.len() + self.pad
    }

    /// Appends the move x' of `key` to `out`, as full state words.
    fn push_move(&self, key: &[u64], out: &mut Vec<u64>) {
        let at = out.len();
        out.resize(at + self.words, 0);
        for (k, &(i, _)) in self.env.iter().enumerate() {
            out[at + i] = key[k];
        }
    }
}

/// Scratch memory of one thread.
struct Worker {
    env_ws: FastWorkspace,
    /// Environment moves per component of ρe, keyed by the bits each component reads.
    env_cache: SplitCache,
    /// Reused per state: zero words, the unprimed choice labels, the state's words of
    /// the reply-set key.
    zero: Vec<u64>,
    here: Vec<Option<bool>>,
    masked: Vec<u64>,
    /// Reused per new reply set: its move x' as full words.
    xn: Vec<u64>,
    sys_ws: FastWorkspace,
    /// For the guard lines (see `explore_chunked`).
    guard_ws: FastWorkspace,
    scratch: Vec<u8>,
    replies: ReplyCache,
}

/// States per batch of [`Context::moves`]: one batch's buffers serve that many states
/// (no allocation per state), and a chunk still has many batches to share.
const BATCH: usize = 64;

/// The environment moves of a batch of consecutive states: per move its reply-set key
/// (x', then the state's bits under the key mask) and its choice-level label values.
#[derive(Default)]
struct Moves {
    /// Per state of the batch, the end of its moves (in moves, not words).
    ends: Vec<u32>,
    keys: Vec<u64>,
    /// Each key's hash in the reply-set store (computed here, in parallel).
    hashes: Vec<u32>,
    /// Each key's set id if the store already had it when the chunk started (looked
    /// up here, in parallel; `u32::MAX`: intern it in order).
    known: Vec<u32>,
    labels: Vec<bool>,
    interrupted: bool,
}

/// The replies of one new reply set: the targets (x', y') and their entry-level labels.
struct Replies {
    targets: Vec<u64>,
    /// Each target's hash in the state store.
    hashes: Vec<u32>,
    labels: Vec<bool>,
    interrupted: bool,
    /// More replies than the budget had room for.
    overflow: bool,
}

impl Context<'_> {
    /// The moves of states `batch`, appended to one [`Moves`]; state `s` is
    /// `cur[(s - first) * words..]`.
    fn moves_batch(
        &self,
        batch: std::ops::Range<usize>,
        (first, cur): (usize, &[u64]),
        sets: &StateStore,
        w: &mut Worker,
    ) -> Moves {
        let mut m = Moves::default();
        for s in batch {
            let at = (s - first) * self.words;
            self.moves(&cur[at..at + self.words], w, &mut m);
            m.ends.push((m.keys.len() / self.key.len()) as u32);
            if m.interrupted {
                break;
            }
        }
        m.hashes = m
            .keys
            .chunks_exact(self.key.len())
            .map(|k| sets.hash(k))
            .collect();
        m.known = m
            .keys
            .chunks_exact(self.key.len())
            .zip(&m.hashes)
            .map(|(k, &h)| sets.find_hashed(k, h).unwrap_or(u32::MAX))
            .collect();
        m
    }

    fn moves(&self, cur: &[u64], w: &mut Worker, out: &mut Moves) {
        let words = self.words;
        let Worker {
            env_ws,
            env_cache,
            zero,
            here,
            masked,
            scratch,
            guard_ws,
            ..
        } = w;
        zero.clear();
        zero.resize(words, 0);
        // Unprimed liveness formulas depend on the source state only.
        here.clear();
        here.extend(self.choice_ids.iter().map(|&k| {
            let g = &self.goals[k];
            (!g.primed).then(|| g.program.eval(cur, zero, scratch))
        }));
        masked.clear();
        masked.extend(self.key.cur.iter().map(|&(i, m)| cur[i] & m));
        let guarded = self.guard.is_some();
        if !guarded {
            masked.extend(std::iter::repeat_n(0, self.key.pad));
        }
        let Moves { keys, labels, .. } = out;
        let interrupted = past(self.deadline);
        if !interrupted {
            env_cache.for_each(self.env_enum, cur, zero, env_ws, &mut |xn: &[u64]| {
                keys.extend(self.key.env.iter().map(|&(i, m)| xn[i] & m));
                keys.extend_from_slice(masked);
                if guarded {
                    keys.push(u64::from(!self.guard_holds(cur, xn, guard_ws)));
                }
                for (j, &k) in self.choice_ids.iter().enumerate() {
                    let v = here[j].unwrap_or_else(|| self.goals[k].program.eval(cur, xn, scratch));
                    labels.push(v);
                }
                true
            });
        }
        out.interrupted |= interrupted || env_ws.interrupted;
    }

    /// Whether every guard line holds on the choice node (cur, xn).
    fn guard_holds(&self, cur: &[u64], xn: &[u64], ws: &mut FastWorkspace) -> bool {
        let Some(guard) = self.guard else {
            return true;
        };
        let mut holds = false;
        guard.for_each(cur, xn, ws, &mut |_| {
            holds = true;
            false
        });
        holds
    }

    fn replies(
        &self,
        cur: &[u64],
        xn: &[u64],
        room: usize,
        states: &StateStore,
        w: &mut Worker,
    ) -> Replies {
        let Worker {
            sys_ws,
            guard_ws,
            scratch,
            replies,
            ..
        } = w;
        let mut targets = Vec::new();
        let mut labels = Vec::new();
        let mut n = 0usize;
        let mut overflow = false;
        // One chunk can hold millions of reply sets, each a short search that resets
        // its workspace's interruption: look at the clock before each one.
        if past(self.deadline) {
            return Replies {
                targets,
                hashes: Vec::new(),
                labels,
                interrupted: true,
                overflow,
            };
        }
        if !self.guard_holds(cur, xn, guard_ws) {
            return Replies {
                targets,
                hashes: Vec::new(),
                labels,
                interrupted: false,
                overflow,
            };
        }
        replies.for_each(self.sys_enum, sys_ws, cur, xn, &mut |next: &[u64]| {
            n += 1;
            if n > room {
                overflow = true;
                return false;
            }
            targets.extend_from_slice(next);
            for &k in self.entry_ids {
                labels.push(self.goals[k].program.eval(cur, next, scratch));
            }
            true
        });
        let hashes = targets
            .chunks_exact(self.words)
            .map(|t| states.hash(t))
            .collect();
        Replies {
            targets,
            hashes,
            labels,
            interrupted: sys_ws.interrupted,
            overflow,
        }
    }
}

/// The time-limit error of exploration.
fn time_limit(deadline: Option<Deadline>, states: usize, edges: usize) -> GameError {
    GameError::TimeLimit {
        phase: "exploring the game",
        states,
        edges,
        limit: deadline.map_or(std::time::Duration::ZERO, |d| d.limit),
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
    /// How many more entries (each with a new state) surely fit, plus one; and whether
    /// the state limit (rather than the memory budget) is the tighter bound.
    fn entries_left(
        &self,
        states: usize,
        choices: usize,
        sets: usize,
        entries: usize,
    ) -> (usize, bool) {
        let used = states * self.per_state
            + choices * self.per_choice
            + sets * self.per_set
            + entries * self.per_entry;
        let by_bytes = self.max_bytes.saturating_sub(used) / (self.per_entry + self.per_state);
        let by_states = self.max_states.saturating_sub(states);
        (by_bytes.min(by_states) + 1, by_states <= by_bytes)
    }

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
    explore_chunked(spec, max_states, max_bytes, deadline, CHUNK)
}

/// [`explore_until`] with `chunk` states per parallel step (tests use small chunks to
/// cross many chunk boundaries on small games).
pub(crate) fn explore_chunked(
    spec: &Spec,
    max_states: usize,
    max_bytes: usize,
    deadline: Option<Deadline>,
    chunk: usize,
) -> Result<Graph, GameError> {
    let chunk_size = chunk.max(1);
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
    // System safety lines that read the current state but no next system value decide
    // per choice node whether the system has any reply at all; they are evaluated there
    // (the guard) and kept out of the reply enumeration and of the reply-set key, so
    // that choice nodes which differ only in bits those lines read share their replies
    // (in skill games: the mutual exclusion of the running skills, and a task's lines
    // over x and x').
    let (guard_lines, sys_safety): (Vec<NodeId>, Vec<NodeId>) =
        spec.sys_safety().into_iter().partition(|&f| {
            !mentions(arena, spec, f, Player::Sys, true)
                && arena.support(f).iter().any(|(_, primed)| !primed)
        });
    // Checked with an enumerator over no variables: it handles the at-most-one groups
    // of mutual exclusions in time linear in the running skills, where evaluating the
    // pairwise lines one by one is quadratic in the skills.
    let guard = (!guard_lines.is_empty())
        .then(|| FastEnumerator::new(arena, &guard_lines, Vec::new(), words, n_vars));
    let sys_enum = FastEnumerator::new(arena, &sys_safety, sys_vars, words, n_vars);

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
    let mut env_mask = vec![0u64; words];
    for v in spec.vocab.env_vars() {
        set_bit(&mut env_mask, v.index(), true);
    }
    let set_key = SetKey::new(&env_mask, &key_mask, guard.is_some());
    let kl = set_key.len();
    let mut bits: Vec<BitSet> = vec![BitSet::new(0); goals.len()];
    let choice_goals = goals.iter().filter(|g| !g.reads_sys_next).count();
    let entry_goals = goals.len() - choice_goals;
    let budget = Budget {
        per_state: words * 8 + 16,
        per_choice: 12 + choice_goals.div_ceil(8),
        // The key, its CSR slot and its hash-index slot.
        per_set: (kl + words) * 8 + 4 + 8 + 9,
        per_entry: 12 + entry_goals.div_ceil(8),
        max_states,
        max_bytes,
    };

    let choice_ids: Vec<usize> = (0..goals.len())
        .filter(|&k| !goals[k].reads_sys_next)
        .collect();
    let entry_ids: Vec<usize> = (0..goals.len())
        .filter(|&k| goals[k].reads_sys_next)
        .collect();
    let ctx = Context {
        words,
        env_enum: &env_enum,
        sys_enum: &sys_enum,
        goals: &goals,
        choice_ids: &choice_ids,
        entry_ids: &entry_ids,
        key: &set_key,
        guard: guard.as_ref(),
        deadline,
    };
    // One worker per thread of the pool (and one for a caller outside it), each locked
    // only by its own thread.
    let replies = ReplyCache::new(arena, &sys_safety, &spec.vocab);
    let workers: Vec<Mutex<Worker>> = (0..rayon::current_num_threads() + 1)
        .map(|_| {
            let mut w = Worker {
                env_ws: FastWorkspace::default(),
                env_cache: SplitCache::new(),
                zero: Vec::new(),
                here: Vec::new(),
                masked: Vec::new(),
                xn: Vec::new(),
                sys_ws: FastWorkspace::default(),
                guard_ws: FastWorkspace::default(),
                scratch: Vec::new(),
                replies: replies.clone(),
            };
            w.env_ws.stop_at = deadline.map(|d| d.at);
            w.sys_ws.stop_at = deadline.map(|d| d.at);
            Mutex::new(w)
        })
        .collect();
    let worker = || {
        let i = rayon::current_thread_index().unwrap_or(workers.len() - 1);
        // A worker is only ever locked by its own thread; a poisoned lock means a
        // panic elsewhere in this exploration, whose scratch state is still usable.
        workers[i.min(workers.len() - 1)]
            .lock()
            .unwrap_or_else(|p| p.into_inner())
    };

    let mut sets = StateStore::new(kl);
    let mut set_moves: Vec<u64> = Vec::new();
    let mut state_choices = vec![0u32];
    let mut choice_state: Vec<u32> = Vec::new();
    let mut choice_set: Vec<u32> = Vec::new();
    let mut set_entries = vec![0u32];
    let mut entry_target: Vec<u32> = Vec::new();
    let mut n_edges = 0usize;
    // The state limit when `by_states` or the states exceed it, else the memory budget.
    let limit_error = |by_states: bool, states: usize, edges: usize| {
        if by_states || states > max_states {
            GameError::StateLimit {
                states,
                edges,
                limit: max_states,
            }
        } else {
            GameError::MemoryLimit {
                states,
                edges,
                limit_bytes: max_bytes,
            }
        }
    };

    // States are processed in id order, a chunk at a time: the environment moves of a
    // chunk's states in parallel, then (in order) their reply sets are looked up, the
    // new sets' replies enumerated in parallel, and their targets interned in set order.
    // Set and state ids are those of a one-state-at-a-time exploration, whatever the
    // number of threads.
    //
    // While one chunk's targets are interned (serial), the moves of the next chunk's
    // states, already known, are computed on the other threads: they read only those
    // states (copied) and the reply-set store, which interning does not touch.
    type Chunk = (Vec<std::ops::Range<usize>>, Vec<Moves>);
    let moves_of = |chunk: std::ops::Range<usize>, cur: &[u64], sets: &StateStore| -> Chunk {
        let batches: Vec<std::ops::Range<usize>> = chunk
            .clone()
            .step_by(BATCH)
            .map(|b| b..(b + BATCH).min(chunk.end))
            .collect();
        let moved: Vec<Moves> = batches
            .par_iter()
            .map(|b| ctx.moves_batch(b.clone(), (chunk.start, cur), sets, &mut worker()))
            .collect();
        (batches, moved)
    };
    let mut ahead: Option<Chunk> = None;
    let mut next = 0usize;
    while next < states.len() || ahead.is_some() {
        let (batches, moved) = match ahead.take() {
            Some(a) => a,
            None => {
                let chunk = next..states.len().min(next + chunk_size);
                next = chunk.end;
                moves_of(chunk.clone(), states.words_of(chunk), &sets)
            }
        };
        let store = &states;
        if moved.iter().any(|m| m.interrupted) || past(deadline) {
            return Err(time_limit(
                deadline,
                states.len(),
                choice_state.len() + n_edges,
            ));
        }
        // (state that first met it, its batch, its move index there) of the sets new here.
        let mut fresh: Vec<(u32, u32, usize)> = Vec::new();
        let cl = choice_ids.len();
        let mut n_moves = 0usize;
        for (bi, (b, m)) in batches.iter().zip(&moved).enumerate() {
            let mut i = 0usize;
            for (s, &end) in b.clone().zip(&m.ends) {
                for i in std::mem::replace(&mut i, end as usize)..end as usize {
                    let key = &m.keys[i * kl..(i + 1) * kl];
                    choice_state.push(s as u32);
                    for (j, &k) in choice_ids.iter().enumerate() {
                        bits[k].push(m.labels[i * cl + j]);
                    }
                    let (r, new) = match m.known[i] {
                        u32::MAX => sets.intern_hashed(key, m.hashes[i]),
                        r => (r, false),
                    };
                    choice_set.push(r);
                    n_moves += 1;
                    if new {
                        set_key.push_move(key, &mut set_moves);
                        fresh.push((s as u32, bi as u32, i));
                    }
                }
                state_choices.push(choice_state.len() as u32);
                if budget.over(
                    states.len(),
                    choice_state.len(),
                    sets.len(),
                    entry_target.len(),
                ) {
                    return Err(limit_error(false, states.len(), n_edges));
                }
            }
        }
        // Replies of the new sets; each may add at most what is left of the budget.
        let (room, states_bound) = budget.entries_left(
            states.len(),
            choice_state.len(),
            sets.len(),
            entry_target.len(),
        );
        let replied: Vec<Replies> = fresh
            .par_iter()
            .map(|&(s, b, i)| {
                let key = &moved[b as usize].keys[i * kl..(i + 1) * kl];
                let mut w = worker();
                let mut xn = std::mem::take(&mut w.xn);
                xn.clear();
                set_key.push_move(key, &mut xn);
                let r = ctx.replies(store.get(s), &xn, room, store, &mut w);
                w.xn = xn;
                r
            })
            .collect();
        if replied.iter().any(|r| r.interrupted) || past(deadline) {
            return Err(time_limit(
                deadline,
                states.len(),
                choice_state.len() + n_edges,
            ));
        }
        let el = entry_ids.len();
        // Room for every target of this chunk's new sets (an upper bound on its new
        // states), so the store grows once per chunk, not while interning.
        states.reserve(replied.iter().map(|r| r.hashes.len()).sum());
        let upcoming = next..states.len().min(next + chunk_size);
        let copied = states.words_of(upcoming.clone()).to_vec();
        let (n_sets, n_choices) = (sets.len(), choice_state.len());
        let mut intern = || -> Result<(), GameError> {
            for r in &replied {
                if r.overflow {
                    // Some reply set alone has more replies than the budget has room for.
                    return Err(limit_error(states_bound, states.len(), n_edges));
                }
                for (i, next) in r.targets.chunks_exact(words).enumerate() {
                    let (t, _) = states.intern_hashed(next, r.hashes[i]);
                    entry_target.push(t);
                    for (j, &k) in entry_ids.iter().enumerate() {
                        bits[k].push(r.labels[i * el + j]);
                    }
                }
                set_entries.push(entry_target.len() as u32);
                if budget.over(states.len(), n_choices, n_sets, entry_target.len()) {
                    return Err(limit_error(false, states.len(), n_edges));
                }
            }
            for &r in &choice_set[choice_set.len() - n_moves..] {
                n_edges += (set_entries[r as usize + 1] - set_entries[r as usize]) as usize;
            }
            Ok(())
        };
        if upcoming.is_empty() {
            intern()?;
        } else {
            let (done, pre) = rayon::join(intern, || moves_of(upcoming.clone(), &copied, &sets));
            done?;
            next = upcoming.end;
            ahead = Some(pre);
        }
    }

    let n_states = states.len();
    let n_sets = set_entries.len() - 1;
    // Three independent passes over the finished arrays, side by side.
    let ((entry_set, (set_user_start, set_users)), (rev_start, rev_entries)) = rayon::join(
        || {
            rayon::join(
                || {
                    let mut entry_set = vec![0u32; entry_target.len()];
                    for r in 0..n_sets {
                        for e in set_entries[r]..set_entries[r + 1] {
                            entry_set[e as usize] = r as u32;
                        }
                    }
                    entry_set
                },
                || group_by(&choice_set, n_sets),
            )
        },
        || group_by(&entry_target, n_states),
    );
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
        set_move: set_moves,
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
pub(super) fn group_by(of: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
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
