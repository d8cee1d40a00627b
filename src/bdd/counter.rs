//! Counter-strategies from the symbolic fixpoint, in the explicit solver's
//! [`CounterStrategy`] shape and with its memory: per node the state, the guarantee j
//! the environment blocks and the assumption i it is fulfilling next, with dead ends
//! where the system has no legal reply.
//!
//! The environment's winning region is computed as the dual of the system's fixpoint,
//! `μL. ∪_j νY. ∩_i μX. epre((L' ∨ ¬Js_j) ∧ Y' ∧ (X' ∨ Je_i))` with
//! `epre(T) = ∃x'. ρe ∧ ∀y'. (ρs → T)` (as Slugs' `--counterStrategy` does), keeping
//! its levels `L_1 ⊆ L_2 ⊆ …` and per level and goal the final `V_j = νY`. A state
//! first in level a plays for the first goal j whose `V_j` holds it: it stays in `V_j`,
//! moves only to a lower level when goal j holds, and attracts towards assumption i by
//! the layers of `μX` (the smallest layer holding the state names the move). So on any
//! play the level never increases and drops whenever the blocked goal holds, and
//! between drops every assumption is fulfilled in turn: every cycle of the
//! counter-strategy misses its goal and meets every assumption, as the checker demands.
//!
//! Only the states reached from the losing initial states are enumerated, state by
//! state, with at most `SolveOptions::max_states` nodes ([`BddError::StateLimit`]).

use super::extract::one_sat;
use super::manager::{Manager, Quant};
use super::{BddError, Game};
use crate::logic::{set_bit, Program};
use crate::solution::{CounterNode, CounterStrategy, InitSemantics, SolveOptions};
use crate::spec::Spec;
use hashbrown::HashMap;

/// The phase named in time-limit errors here.
const EXTRACTING: &str = "extracting the counter-strategy from the BDDs";

/// The environment's fixpoint: its levels and per level the final Y of every goal.
struct Levels<M: Manager> {
    /// `L_1, L_2, …` (increasing; `L_0`, the empty set, is implicit).
    sets: Vec<M::F>,
    /// `goals[a][j]`: `V_j(L_a)` with `L_a` the level below `sets[a]` (so
    /// `sets[a] = ∪_j goals[a][j]`).
    goals: Vec<Vec<M::F>>,
}

/// One layer r of an assumption's attractor: the moves `G_r(x, y, x')` whose every
/// legal reply stays in the goal's region and reaches layer r - 1 or fulfils the
/// assumption, and the states `∃x'. G_r` that have one.
struct Layer<M: Manager> {
    moves: M::F,
    states: M::F,
}

/// What the extraction works with.
struct Env<'a, M: Manager> {
    m: &'a M,
    g: &'a Game<M>,
    levels: Levels<M>,
    /// Attractor layers per (level, goal, assumption), computed when first needed.
    layers: HashMap<(usize, usize, usize), Vec<Layer<M>>>,
    /// Moves after which the system has no legal reply: `ρe ∧ ¬∃y'. ρs`.
    stuck: M::F,
    /// Variables, and environment variables (the first ones).
    n: usize,
    n_env: usize,
    /// The guarantees and assumptions compiled for evaluation on one transition (a
    /// walk down the BDD costs more).
    goal_programs: Vec<Program>,
    assumption_programs: Vec<Program>,
    /// [`Env::fresh`]'s answers by state: plays come back to the same states.
    fresh: HashMap<Vec<u8>, Key>,
    /// Words of a packed state.
    words: usize,
}

/// `epre(t) = ∃x'. ρe ∧ ∀y'. (ρs → t)`, and the moves `ρe ∧ ∀y'. (ρs → t)` it projects.
fn epre<M: Manager>(m: &M, g: &Game<M>, t: &M::F) -> Result<(M::F, M::F), BddError> {
    let nt = m.not(t)?;
    let escape = m.and_exists(&g.sys_safety, &nt, Quant::NextSys)?;
    let ok = m.not(&escape)?;
    let moves = m.and(&g.env_safety, &ok)?;
    let states = m.exists(&moves, Quant::NextEnv)?;
    Ok((moves, states))
}

/// The transitions the play blocking goal j may take: into `y`, and into the level
/// below (`lower_next`, primed) whenever goal j holds: `(L' ∨ ¬Js_j) ∧ Y'`.
fn staying<M: Manager>(
    m: &M,
    g: &Game<M>,
    lower_next: &M::F,
    j: usize,
    y: &M::F,
) -> Result<M::F, BddError> {
    let njs = m.not(&g.guarantees[j])?;
    let base = m.or(&njs, lower_next)?;
    let y_next = m.to_next(y)?;
    m.and(&base, &y_next)
}

/// The layers of `μX. epre(live ∧ (X' ∨ Je_i))`, the last one the fixpoint; with
/// `keep` false only the fixpoint (as a single layer).
fn attractor<M: Manager>(
    m: &M,
    g: &Game<M>,
    live: &M::F,
    i: usize,
    keep: bool,
) -> Result<Vec<Layer<M>>, BddError> {
    let mut x = m.ff();
    let mut out = Vec::new();
    loop {
        g.check(EXTRACTING)?;
        let x_next = m.to_next(&x)?;
        let aim = m.or(&x_next, &g.assumptions[i])?;
        let t = m.and(live, &aim)?;
        let (moves, states) = epre(m, g, &t)?;
        if m.same(&states, &x) {
            if out.is_empty() {
                out.push(Layer { moves, states });
            }
            return Ok(out);
        }
        x = states.clone();
        let layer = Layer { moves, states };
        if keep {
            out.push(layer);
        } else {
            out = vec![layer];
        }
    }
}

/// `νY. ∩_i μX. epre((L' ∨ ¬Js_j) ∧ Y' ∧ (X' ∨ Je_i))`, from `top`, a superset of it
/// that the operator does not leave (the environment's whole region).
fn goal_region<M: Manager>(
    m: &M,
    g: &Game<M>,
    lower_next: &M::F,
    j: usize,
    top: &M::F,
) -> Result<M::F, BddError> {
    let mut y = top.clone();
    loop {
        let live = staying(m, g, lower_next, j, &y)?;
        let mut good = y.clone();
        for i in 0..g.assumptions.len() {
            let x = attractor(m, g, &live, i, false)?;
            if let Some(last) = x.last() {
                good = m.and(&good, &last.states)?;
            }
        }
        if m.same(&good, &y) {
            return Ok(y);
        }
        y = good;
    }
}

/// The environment's levels up to the first that holds every state of `needed`
/// (the counter-strategy's starts: levels never increase along its plays). `top` is
/// the environment's region, the complement of the system's.
fn levels<M: Manager>(
    m: &M,
    g: &Game<M>,
    top: &M::F,
    needed: &M::F,
) -> Result<Levels<M>, BddError> {
    let mut lv = Levels {
        sets: Vec::new(),
        goals: Vec::new(),
    };
    let mut lower = m.ff();
    loop {
        let outside = m.not(&lower)?;
        if m.is_false(&m.and(needed, &outside)?) {
            return Ok(lv);
        }
        let lower_next = m.to_next(&lower)?;
        let mut union = m.ff();
        let mut per_goal = Vec::with_capacity(g.guarantees.len());
        for j in 0..g.guarantees.len() {
            let v = goal_region(m, g, &lower_next, j, top)?;
            union = m.or(&union, &v)?;
            per_goal.push(v);
        }
        if m.same(&union, &lower) {
            // The least fixpoint is the environment's region, which holds the starts.
            return Err(internal("the environment's fixpoint misses a losing state"));
        }
        lv.sets.push(union.clone());
        lv.goals.push(per_goal);
        lower = union;
    }
}

/// An error for a broken invariant of the construction (a solver bug).
fn internal(what: &str) -> BddError {
    BddError::Unsupported(format!(
        "counter-strategy extraction: {what} (internal error)"
    ))
}

/// Every valuation of `vars` (spec variable, primed) satisfying `f` (which depends on no
/// other variables), as 0/1 values in `vars` order, appended to `out`; fails with
/// [`BddError::StateLimit`] (limit `limit`) once `out` would hold more than `cap`.
fn all_sat_capped<M: Manager>(
    m: &M,
    f: &M::F,
    vars: &[(usize, bool)],
    (cap, limit): (usize, usize),
    cur: &mut Vec<u8>,
    out: &mut Vec<Vec<u8>>,
) -> Result<(), BddError> {
    if m.is_false(f) {
        return Ok(());
    }
    let Some(&(v, p)) = vars.get(cur.len()) else {
        if out.len() >= cap {
            return Err(BddError::StateLimit { limit });
        }
        out.push(cur.clone());
        return Ok(());
    };
    for b in [false, true] {
        let r = m.restrict(f, &[(v, p, b)])?;
        cur.push(b as u8);
        all_sat_capped(m, &r, vars, (cap, limit), cur, out)?;
        cur.pop();
    }
    Ok(())
}

/// Every formula of `fs` compiled.
fn compile(spec: &Spec, fs: &[crate::logic::NodeId]) -> Vec<Program> {
    fs.iter()
        .map(|&f| Program::compile(&spec.arena, f))
        .collect()
}

/// The memory of a node: a state with its level, blocked goal and pursued assumption,
/// or a dead end at the environment's inputs.
#[derive(Clone, PartialEq, Eq, Hash)]
enum Key {
    Live {
        state: Vec<u8>,
        level: usize,
        goal: usize,
        assumption: usize,
    },
    Dead {
        inputs: Vec<u8>,
    },
}

/// `(variable, primed, value)` for every value of `bits`, variables from `first` on.
fn fix(bits: &[u8], primed: bool, first: usize) -> Vec<(usize, bool, bool)> {
    bits.iter()
        .enumerate()
        .map(|(k, &b)| (first + k, primed, b == 1))
        .collect()
}

/// The first index in `0..n` where the monotone predicate `at` holds, if any.
fn first_true(
    n: usize,
    mut at: impl FnMut(usize) -> Result<bool, BddError>,
) -> Result<Option<usize>, BddError> {
    let (mut lo, mut hi) = (0, n);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if at(mid)? {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    Ok((lo < n).then_some(lo))
}

impl<M: Manager> Env<'_, M> {
    /// Whether the set `f` (over current variables) holds state `s`.
    fn holds(&self, f: &M::F, s: &[u8]) -> Result<bool, BddError> {
        self.m.eval(f, &fix(s, false, 0))
    }

    /// The memory a state starts with: its level, the first goal whose region at that
    /// level holds it, the first assumption.
    fn fresh(&mut self, s: &[u8]) -> Result<Key, BddError> {
        if let Some(k) = self.fresh.get(s) {
            return Ok(k.clone());
        }
        let sets = &self.levels.sets;
        let level = first_true(sets.len(), |a| self.holds(&sets[a], s))?
            .ok_or_else(|| internal("a play left the environment's region"))?;
        let goals = &self.levels.goals[level];
        for (goal, v) in goals.iter().enumerate() {
            if self.holds(v, s)? {
                let key = Key::Live {
                    state: s.to_vec(),
                    level,
                    goal,
                    assumption: 0,
                };
                self.fresh.insert(s.to_vec(), key.clone());
                return Ok(key);
            }
        }
        Err(internal(
            "a state of a level is in none of its goals' regions",
        ))
    }

    /// `bits` as a packed state.
    fn pack(&self, bits: &[u8]) -> Vec<u64> {
        let mut w = vec![0u64; self.words];
        for (k, &b) in bits.iter().enumerate() {
            set_bit(&mut w, k, b == 1);
        }
        w
    }

    /// The attractor layers of (level, goal, assumption).
    fn layers(&mut self, level: usize, goal: usize, i: usize) -> Result<&[Layer<M>], BddError> {
        let key = (level, goal, i);
        if !self.layers.contains_key(&key) {
            let (m, g) = (self.m, self.g);
            let lower = match level.checked_sub(1) {
                Some(b) => self.levels.sets[b].clone(),
                None => m.ff(),
            };
            let lower_next = m.to_next(&lower)?;
            let live = staying(m, g, &lower_next, goal, &self.levels.goals[level][goal])?;
            let layers = attractor(m, g, &live, i, true)?;
            self.layers.insert(key, layers);
        }
        Ok(self.layers.get(&key).map_or(&[], |v| &v[..]))
    }

    /// The environment's move (its next inputs) at `s` under the memory: from the
    /// smallest attractor layer holding `s`, one after which the system is stuck if
    /// there is one.
    fn env_move(
        &mut self,
        s: &[u8],
        level: usize,
        goal: usize,
        i: usize,
    ) -> Result<Vec<u8>, BddError> {
        let m = self.m;
        let at = fix(s, false, 0);
        let stuck = m.restrict(&self.stuck, &at)?;
        let layers = self.layers(level, goal, i)?;
        let r = first_true(layers.len(), |r| m.eval(&layers[r].states, &at))?
            .ok_or_else(|| internal("a state outside its goal's attractor"))?;
        let moves = m.restrict(&layers[r].moves, &at)?;
        let next_env: Vec<(usize, bool)> = (0..self.n_env).map(|v| (v, true)).collect();
        let fast = m.and(&moves, &stuck)?;
        let pick = match one_sat(m, &fast, &next_env)? {
            Some(x) => x,
            None => one_sat(m, &moves, &next_env)?
                .ok_or_else(|| internal("an attractor layer without a move"))?,
        };
        Ok(pick.into_iter().map(u8::from).collect())
    }
}

/// Where the counter-strategy starts: the losing initial states, or the environment's
/// inputs for which no initial system value exists; and the set of those states.
struct Starts<M: Manager> {
    states: Vec<Vec<u8>>,
    dead: Option<Vec<u8>>,
    set: M::F,
}

/// The initial states that fail the semantics' condition on the system's region `z`:
/// under Slugs' semantics every θs-completion of one input valuation none of whose
/// completions is winning (or that input valuation alone when it has none), under the
/// robotics semantics one losing state of θe ∧ θs.
fn starts<M: Manager>(
    m: &M,
    g: &Game<M>,
    z: &M::F,
    sem: InitSemantics,
    (n, n_env, limit): (usize, usize, usize),
) -> Result<Starts<M>, BddError> {
    let cur =
        |vs: std::ops::Range<usize>| -> Vec<(usize, bool)> { vs.map(|v| (v, false)).collect() };
    let to_u8 = |v: Vec<bool>| -> Vec<u8> { v.into_iter().map(u8::from).collect() };
    match sem {
        InitSemantics::Slugs => {
            let good = m.and_exists(&g.sys_init, z, Quant::CurSys)?;
            let ng = m.not(&good)?;
            let bad = m.and(&g.env_init, &ng)?;
            let x = one_sat(m, &bad, &cur(0..n_env))?
                .map(to_u8)
                .ok_or_else(|| internal("no losing initial inputs"))?;
            let completions = m.restrict(&g.sys_init, &fix(&x, false, 0))?;
            let mut ys = Vec::new();
            all_sat_capped(
                m,
                &completions,
                &cur(n_env..n),
                (limit, limit),
                &mut Vec::new(),
                &mut ys,
            )?;
            if ys.is_empty() {
                return Ok(Starts {
                    states: Vec::new(),
                    dead: Some(x),
                    set: m.ff(),
                });
            }
            let states: Vec<Vec<u8>> = ys
                .into_iter()
                .map(|y| x.iter().copied().chain(y).collect())
                .collect();
            let set = cube(m, &x)?;
            let set = m.and(&set, &g.sys_init)?;
            Ok(Starts {
                states,
                dead: None,
                set,
            })
        }
        InitSemantics::Robotics => {
            let init = m.and(&g.env_init, &g.sys_init)?;
            let nz = m.not(z)?;
            let bad = m.and(&init, &nz)?;
            let s = one_sat(m, &bad, &cur(0..n))?
                .map(to_u8)
                .ok_or_else(|| internal("no losing initial state"))?;
            let set = cube(m, &s)?;
            Ok(Starts {
                states: vec![s],
                dead: None,
                set,
            })
        }
    }
}

/// The conjunction of the current-copy literals of the first variables with values
/// `bits`.
fn cube<M: Manager>(m: &M, bits: &[u8]) -> Result<M::F, BddError> {
    let mut c = m.tt();
    for (v, &b) in bits.iter().enumerate() {
        let lit = m.var(v, false)?;
        let lit = if b == 1 { lit } else { m.not(&lit)? };
        c = m.and(&c, &lit)?;
    }
    Ok(c)
}

/// The environment's winning strategy from the losing initial states, given the
/// system's exact winning region `z` (the complete fixpoint) of an unrealizable spec,
/// in the explicit [`CounterStrategy`] shape; at most `opts.max_states` nodes.
pub fn counter_strategy<M: Manager>(
    m: &M,
    g: &Game<M>,
    z: &M::F,
    spec: &Spec,
    opts: &SolveOptions,
) -> Result<CounterStrategy, BddError> {
    if g.env_reads_next_sys {
        return Err(BddError::Unsupported(
            "counter-strategies when environment safety reads next system values".into(),
        ));
    }
    let (n, n_env, limit) = (spec.vocab.len(), spec.vocab.n_env(), opts.max_states);
    let start = starts(m, g, z, opts.semantics, (n, n_env, limit))?;
    let top = m.not(z)?;
    let no_reply = m.exists(&g.sys_safety, Quant::NextSys)?;
    let no_reply = m.not(&no_reply)?;
    let mut env = Env {
        m,
        g,
        levels: levels(m, g, &top, &start.set)?,
        layers: HashMap::new(),
        stuck: m.and(&g.env_safety, &no_reply)?,
        n,
        n_env,
        goal_programs: compile(spec, &spec.guarantees()),
        assumption_programs: compile(spec, &spec.assumptions()),
        fresh: HashMap::new(),
        words: spec.vocab.words(),
    };
    let mut b = Builder {
        ids: HashMap::new(),
        nodes: Vec::new(),
        todo: Vec::new(),
        limit,
    };
    let mut initial = Vec::new();
    if let Some(x) = start.dead {
        initial.push(b.node(Key::Dead { inputs: x })?);
    }
    for s in &start.states {
        let key = env.fresh(s)?;
        let id = b.node(key)?;
        if !initial.contains(&id) {
            initial.push(id);
        }
    }
    let mut head = 0;
    while head < b.todo.len() {
        g.check(EXTRACTING)?;
        let (key, me) = b.todo[head].clone();
        head += 1;
        let Key::Live {
            state,
            level,
            goal,
            assumption,
        } = key
        else {
            continue;
        };
        let x = env.env_move(&state, level, goal, assumption)?;
        let trans = successors(&mut env, &mut b, (&state, &x), (level, goal, assumption))?;
        let node = &mut b.nodes[me as usize];
        node.env_move = Some(x);
        node.trans = trans;
    }
    Ok(CounterStrategy {
        variables: spec.vocab.iter().map(|(_, v)| v.name.clone()).collect(),
        n_env,
        nodes: b.nodes,
        initial,
    })
}

/// The successors of a live node at `state` after the environment's move `x`: one per
/// legal system reply, with the memory moved on (to the reached state's own after the
/// blocked goal holds, to the next assumption after the pursued one holds), or the
/// dead end at `x` when the system has no reply.
fn successors<M: Manager>(
    env: &mut Env<'_, M>,
    b: &mut Builder,
    (state, x): (&[u8], &[u8]),
    (level, goal, i): (usize, usize, usize),
) -> Result<Vec<u32>, BddError> {
    let (m, g) = (env.m, env.g);
    let mut at = fix(state, false, 0);
    at.extend(fix(x, true, 0));
    let replies_f = m.restrict(&g.sys_safety, &at)?;
    let next_sys: Vec<(usize, bool)> = (env.n_env..env.n).map(|v| (v, true)).collect();
    let mut replies = Vec::new();
    all_sat_capped(
        m,
        &replies_f,
        &next_sys,
        (b.limit, b.limit),
        &mut Vec::new(),
        &mut replies,
    )?;
    if replies.is_empty() {
        return Ok(vec![b.node(Key::Dead { inputs: x.to_vec() })?]);
    }
    let mut trans = Vec::with_capacity(replies.len());
    let cur = env.pack(state);
    let mut scratch = Vec::new();
    for y in replies {
        let t: Vec<u8> = x.iter().copied().chain(y).collect();
        let next = env.pack(&t);
        let key = if env.goal_programs[goal].eval(&cur, &next, &mut scratch) {
            env.fresh(&t)?
        } else {
            let fulfilled = env.assumption_programs[i].eval(&cur, &next, &mut scratch);
            Key::Live {
                state: t,
                level,
                goal,
                assumption: if fulfilled {
                    (i + 1) % g.assumptions.len()
                } else {
                    i
                },
            }
        };
        trans.push(b.node(key)?);
    }
    Ok(trans)
}

/// The nodes built so far, by memory.
struct Builder {
    ids: HashMap<Key, u32>,
    nodes: Vec<CounterNode>,
    todo: Vec<(Key, u32)>,
    /// The most nodes allowed (`--max-states`).
    limit: usize,
}

impl Builder {
    /// The node of `key`, added (and queued) if new.
    fn node(&mut self, key: Key) -> Result<u32, BddError> {
        if let Some(&id) = self.ids.get(&key) {
            return Ok(id);
        }
        if self.nodes.len() >= self.limit {
            return Err(BddError::StateLimit { limit: self.limit });
        }
        let id = self.nodes.len() as u32;
        let (state, dead_end, assumption, guarantee) = match &key {
            Key::Live {
                state,
                goal,
                assumption,
                ..
            } => (state.clone(), false, *assumption as u32, *goal as u32),
            Key::Dead { inputs } => (inputs.clone(), true, 0, 0),
        };
        self.nodes.push(CounterNode {
            state,
            assumption,
            guarantee,
            dead_end,
            env_move: None,
            trans: Vec::new(),
        });
        self.ids.insert(key.clone(), id);
        self.todo.push((key, id));
        Ok(id)
    }
}

#[cfg(test)]
#[path = "counter_tests.rs"]
mod tests;
