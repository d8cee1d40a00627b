//! The reachable game graph, built once by exploring from the initial states.
//!
//! Two kinds of nodes: *states* v = (x, y), where the environment moves, and *choice
//! nodes* (v, x'), where the system replies. Edges go from choice nodes to the states
//! (x', y') the system may reply with; each edge carries the liveness labels of its
//! transition (Slugs' liveness formulas are transition formulas). Everything is in flat
//! CSR arrays indexed by dense ids.

use super::bitset::BitSet;
use super::replies::ReplyCache;
use super::states::StateStore;
use super::{past, Deadline, GameError};
use crate::logic::enumerate::{Enumerator, Target, Workspace};
use crate::logic::succ::{FastEnumerator, FastWorkspace};
use crate::logic::{FormulaArena, NodeId, Player, Program, VarId};
use crate::spec::Spec;
use std::time::Instant;

/// Initial states grouped by their environment part: one group for every x with θe.
#[derive(Clone, Debug, Default)]
pub struct InitGroup {
    /// The packed environment valuation x (system bits zero).
    pub env: Vec<u64>,
    /// Every state (x, y) with θs(x, y), by id.
    pub states: Vec<u32>,
}

/// The explored game.
#[derive(Debug)]
pub struct Graph {
    /// Number of environment variables (bits `0..n_env`).
    pub n_env: usize,
    /// Number of variables.
    pub n_vars: usize,
    /// The states, interned.
    pub states: StateStore,
    /// CSR: choices of state `s` are `state_choices[s]..state_choices[s+1]`.
    pub state_choices: Vec<u32>,
    /// The state each choice node belongs to.
    pub choice_state: Vec<u32>,
    /// The environment move x' of each choice node, packed (stride = state words).
    pub choice_move: Vec<u64>,
    /// CSR: edges of choice `c` are `choice_edges[c]..choice_edges[c+1]`.
    pub choice_edges: Vec<u32>,
    /// Target state of each edge.
    pub edge_target: Vec<u32>,
    /// The choice node each edge leaves.
    pub edge_choice: Vec<u32>,
    /// CSR of incoming edges: edges into state `t` are `rev_edges[rev_start[t]..rev_start[t+1]]`.
    pub rev_start: Vec<u32>,
    /// Incoming edge ids, grouped by target.
    pub rev_edges: Vec<u32>,
    /// For each assumption, the edges on which it holds.
    pub assumption_edges: Vec<BitSet>,
    /// For each guarantee, the edges on which it holds.
    pub guarantee_edges: Vec<BitSet>,
    /// Initial states, grouped by environment part.
    pub init: Vec<InitGroup>,
    /// Seconds spent exploring.
    pub build_seconds: f64,
}

impl Graph {
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.states.len()
    }

    /// Number of choice nodes.
    pub fn n_choices(&self) -> usize {
        self.choice_state.len()
    }

    /// Number of edges (system replies).
    pub fn n_edges(&self) -> usize {
        self.edge_target.len()
    }

    /// Choice nodes of a state.
    pub fn choices(&self, s: u32) -> std::ops::Range<u32> {
        self.state_choices[s as usize]..self.state_choices[s as usize + 1]
    }

    /// Edges of a choice node.
    pub fn edges(&self, c: u32) -> std::ops::Range<u32> {
        self.choice_edges[c as usize]..self.choice_edges[c as usize + 1]
    }

    /// Edges into a state.
    pub fn incoming(&self, t: u32) -> &[u32] {
        &self.rev_edges
            [self.rev_start[t as usize] as usize..self.rev_start[t as usize + 1] as usize]
    }

    /// The environment move of a choice node.
    pub fn choice_move(&self, c: u32) -> &[u64] {
        let w = self.states.words();
        &self.choice_move[c as usize * w..(c as usize + 1) * w]
    }

    /// Approximate heap bytes of the graph.
    pub fn heap_bytes(&self) -> usize {
        let v32 = |v: &Vec<u32>| v.capacity() * 4;
        self.states.heap_bytes()
            + v32(&self.state_choices)
            + v32(&self.choice_state)
            + self.choice_move.capacity() * 8
            + v32(&self.choice_edges)
            + v32(&self.edge_target)
            + v32(&self.edge_choice)
            + v32(&self.rev_start)
            + v32(&self.rev_edges)
            + self
                .assumption_edges
                .iter()
                .chain(&self.guarantee_edges)
                .map(BitSet::heap_bytes)
                .sum::<usize>()
    }
}

/// A liveness formula compiled for labelling edges; formulas without primes are
/// evaluated once per state instead of once per edge.
struct Goal {
    program: Program,
    primed: bool,
}

impl Goal {
    fn new(arena: &FormulaArena, f: NodeId) -> Goal {
        Goal {
            program: Program::compile(arena, f),
            primed: arena.support(f).iter().any(|(_, p)| *p),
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

    let assumptions: Vec<Goal> = spec
        .assumptions()
        .iter()
        .map(|&f| Goal::new(arena, f))
        .collect();
    let guarantees: Vec<Goal> = spec
        .guarantees()
        .iter()
        .map(|&f| Goal::new(arena, f))
        .collect();
    let mut a_bits: Vec<BitSet> = vec![BitSet::new(0); assumptions.len()];
    let mut g_bits: Vec<BitSet> = vec![BitSet::new(0); guarantees.len()];
    // Bytes per state, choice node and edge of the finished graph (see `heap_bytes`),
    // so exploration can stop before the graph outgrows its memory budget.
    let per_state = words * 8 + 16;
    let per_choice = words * 8 + 12;
    let per_edge = 12 + (assumptions.len() + guarantees.len()).div_ceil(8);

    let mut state_choices = vec![0u32];
    let mut choice_state = Vec::new();
    let mut choice_move = Vec::new();
    let mut choice_edges = vec![0u32];
    let mut edge_target: Vec<u32> = Vec::new();
    let mut env_ws = FastWorkspace::default();
    env_ws.stop_at = deadline.map(|d| d.at);
    let mut sys_ws = FastWorkspace::default();
    sys_ws.stop_at = deadline.map(|d| d.at);
    let mut scratch = Vec::new();
    let zero = vec![0u64; words];
    let mut overflow = false;
    let mut timed_out = false;
    let mut clock = Clock::new(deadline);

    let mut s = 0u32;
    while (s as usize) < states.len() {
        let cur: Vec<u64> = states.get(s).to_vec();
        // Unprimed liveness formulas depend on the source state only.
        let a_here: Vec<Option<bool>> = assumptions
            .iter()
            .map(|g| (!g.primed).then(|| g.program.eval(&cur, &zero, &mut scratch)))
            .collect();
        let g_here: Vec<Option<bool>> = guarantees
            .iter()
            .map(|g| (!g.primed).then(|| g.program.eval(&cur, &zero, &mut scratch)))
            .collect();
        env_enum.for_each(&cur, &zero, &mut env_ws, &mut |xn: &[u64]| {
            choice_state.push(s);
            choice_move.extend_from_slice(xn);
            replies.for_each(&sys_enum, &mut sys_ws, &cur, xn, &mut |next: &[u64]| {
                let (t, _) = states.intern(next);
                edge_target.push(t);
                for (k, g) in assumptions.iter().enumerate() {
                    let v = a_here[k].unwrap_or_else(|| g.program.eval(&cur, next, &mut scratch));
                    a_bits[k].push(v);
                }
                for (k, g) in guarantees.iter().enumerate() {
                    let v = g_here[k].unwrap_or_else(|| g.program.eval(&cur, next, &mut scratch));
                    g_bits[k].push(v);
                }
                if states.len() > max_states
                    || states.len() * per_state
                        + choice_state.len() * per_choice
                        + edge_target.len() * per_edge
                        > max_bytes
                {
                    overflow = true;
                    return false;
                }
                if clock.step() {
                    timed_out = true;
                    return false;
                }
                true
            });
            choice_edges.push(edge_target.len() as u32);
            timed_out |= sys_ws.interrupted;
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
                edges: choice_state.len() + edge_target.len(),
                limit: d.limit,
            });
        }
        if overflow {
            return Err(if states.len() > max_states {
                GameError::StateLimit {
                    states: states.len(),
                    edges: edge_target.len(),
                    limit: max_states,
                }
            } else {
                GameError::MemoryLimit {
                    states: states.len(),
                    edges: edge_target.len(),
                    limit_bytes: max_bytes,
                }
            });
        }
        state_choices.push(choice_state.len() as u32);
        s += 1;
    }

    let n_states = states.len();
    let n_edges = edge_target.len();
    let mut edge_choice = vec![0u32; n_edges];
    for c in 0..choice_state.len() {
        for e in choice_edges[c]..choice_edges[c + 1] {
            edge_choice[e as usize] = c as u32;
        }
    }
    // Incoming edges by counting sort on the target.
    let mut rev_start = vec![0u32; n_states + 1];
    for &t in &edge_target {
        rev_start[t as usize + 1] += 1;
    }
    for i in 0..n_states {
        rev_start[i + 1] += rev_start[i];
    }
    let mut fill = rev_start.clone();
    let mut rev_edges = vec![0u32; n_edges];
    for (e, &t) in edge_target.iter().enumerate() {
        rev_edges[fill[t as usize] as usize] = e as u32;
        fill[t as usize] += 1;
    }
    Ok(Graph {
        n_env: spec.vocab.n_env(),
        n_vars: spec.vocab.len(),
        states,
        state_choices,
        choice_state,
        choice_move,
        choice_edges,
        edge_target,
        edge_choice,
        rev_start,
        rev_edges,
        assumption_edges: a_bits,
        guarantee_edges: g_bits,
        init,
        build_seconds: start.elapsed().as_secs_f64(),
    })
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
