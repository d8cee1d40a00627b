//! The GR(1) fixpoint, in Slugs' transition-based form
//! (`νZ. ∩_j μY. ∪_i νX. cox((Js_j ∧ Z') ∨ Y' ∨ (¬Je_i ∧ X'))`), on the explicit graph.
//!
//! `cox(T)` holds in a state when every choice node (environment move) has an edge in
//! the transition set `T`. Each innermost greatest fixpoint is computed in time linear in
//! the graph: a counter per choice node holds how many of its edges are still good, and
//! removing a state decrements the counters of the choice nodes with edges into it.

use super::bitset::AtomicBits;
use super::bitset::BitSet;
use super::counters::{ClassMap, SetCounters};
use super::graph::Graph;
use super::{past, Deadline};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};

/// One iteration of the middle least fixpoint for one guarantee: the `Y` it started
/// from and the `X_i` it found for every assumption.
#[derive(Clone, Debug)]
pub struct Ring {
    /// `Y` before this iteration (ring 0 starts from the empty set).
    pub y: BitSet,
    /// `X_i` of this iteration, per assumption.
    pub x: Vec<BitSet>,
}

/// The winning region and what strategy and counter-strategy extraction need.
#[derive(Clone, Debug)]
pub struct Winning {
    /// The winning states Z.
    pub z: BitSet,
    /// Z after each outer iteration: `history[0]` is every state, the last is `z`.
    pub history: Vec<BitSet>,
    /// For a losing state: the outer iteration k with the state in `history[k]` but not
    /// in `history[k+1]`; `u32::MAX` for winning states.
    pub removed_at: Vec<u32>,
    /// For a losing state: a guarantee j whose `Y_j(history[k])` misses it.
    pub blocked_goal: Vec<u32>,
    /// Entries and choice nodes the counters looked at (attractor work).
    pub visits: u64,
    /// False when the loop stopped early because the answer was decided: `z` is then an
    /// outer iterate, a superset of the winning region.
    pub complete: bool,
}

/// Removal rounds with at least this many states run on the thread pool; smaller
/// ones serially (spawning tasks for a few states costs more than it saves).
pub const PAR_FRONTIER: usize = 4096;

/// The threshold in force (see [`set_parallel_frontier`]).
static PAR_FRONTIER_NOW: AtomicUsize = AtomicUsize::new(PAR_FRONTIER);

/// Sets the smallest removal round run on the thread pool (`1`: every round,
/// `usize::MAX`: none), for tests and measurements of the parallel path. Results do not
/// depend on it (greatest fixpoints are unique), only the time does.
pub fn set_parallel_frontier(n: usize) {
    PAR_FRONTIER_NOW.store(n.max(1), Relaxed);
}

/// Whether outer iterations start each νX from the previous iteration's (see
/// [`set_recycling`]).
static RECYCLE: AtomicBool = AtomicBool::new(true);

/// Turns recycling of the previous outer iteration's X on or off, for tests and
/// measurements: results do not depend on it, only the work does.
pub fn set_recycling(on: bool) {
    RECYCLE.store(on, Relaxed);
}

fn par_frontier() -> usize {
    PAR_FRONTIER_NOW.load(Relaxed)
}

/// The classes of choice nodes for guarantee `goal` and every assumption (class bit 0:
/// Js_j at the choice node, bit 1: Je_i), as [`nu_x`] needs them.
pub fn goal_classes(g: &Graph, goal: usize) -> Vec<ClassMap> {
    let js = &g.guarantees[goal];
    g.assumptions
        .par_iter()
        .map(|je| ClassMap::new(g, |c| js.class_bit(c) as u8 | (je.class_bit(c) as u8) << 1))
        .collect()
}

/// The greatest fixpoint `νX. cox(good ∨ (¬Je_i ∧ X'))` where `good(e)` is
/// `(Js_j(e) ∧ Z(t)) ∨ Y(t)`, computed by counter-based removal.
pub fn nu_x(g: &Graph, z: &BitSet, y: &BitSet, goal: usize, assumption: usize) -> BitSet {
    let classes = goal_classes(g, goal);
    nu_x_counted(g, &classes[assumption], z, y, goal, assumption, None, None).0
}

/// The starting counters of one assumption's νX from every state, kept from one ring
/// of μY to the next. From every state an edge counts when it is good or does not
/// fulfil the assumption; between rings only Y grows, so only the entries into the
/// states that joined Y can start counting: updating the kept counters costs those
/// entries, where counting afresh costs every entry of every set.
#[derive(Default)]
struct StartCounts {
    /// The counters (four per set) and the Y they are for.
    kept: Option<(Vec<u32>, BitSet)>,
}

/// [`nu_x`] over precomputed classes, with the number of entries and choice nodes it
/// looked at. From every state (`start` is `None`), `reuse` keeps the starting counters
/// for the next call with a larger Y.
#[allow(clippy::too_many_arguments)]
fn nu_x_counted(
    g: &Graph,
    classes: &ClassMap,
    z: &BitSet,
    y: &BitSet,
    goal: usize,
    assumption: usize,
    start: Option<&BitSet>,
    reuse: Option<&mut StartCounts>,
) -> (BitSet, u64) {
    let par_frontier = par_frontier();
    let n = g.n_states();
    let js = &g.guarantees[goal];
    let je = &g.assumptions[assumption];
    // Good relative to a Y: into Y, or fulfilling the guarantee into Z.
    let good_for = |y: &BitSet, k: u8, e: u32| {
        let t = g.entry_target[e as usize] as usize;
        y.contains(t) || (js.in_class(k & 1 != 0, e) && z.contains(t))
    };
    let good = |k: u8, e: u32| good_for(y, k, e);
    let fair = |k: u8, e: u32| je.in_class(k & 2 != 0, e);
    // Only edges that were counted because their target was in X lose support.
    let lost = |k: u8, e: u32| !good(k, e) && !fair(k, e);
    // From X0 (every state, or a superset of the answer from the previous outer
    // iteration), an edge counts when it is good or does not fulfil the assumption and
    // leads into X0. States outside X0 are out from the start: nothing was counted for
    // them, so they need no propagation.
    let x0 = start.cloned().unwrap_or_else(|| BitSet::full(n));
    let initially = |k: u8, e: u32| {
        good(k, e) || (!fair(k, e) && x0.contains(g.entry_target[e as usize] as usize))
    };
    let mut counters = match (start, reuse) {
        (None, Some(reuse)) => {
            let mut counters = match reuse.kept.take() {
                Some((count, old_y)) => {
                    let mut c = SetCounters::from_counts(classes, &count, 0);
                    // An entry into a state new in Y counts now; it counted before
                    // exactly when it was good or unfair then.
                    let mut visits = 0u64;
                    for t in y.iter() {
                        if !old_y.contains(t) {
                            for &e in g.incoming(t as u32) {
                                c.gain(g, e, |k, e| !good_for(&old_y, k, e) && fair(k, e));
                                visits += 1;
                            }
                        }
                    }
                    c.add_visits(visits);
                    c
                }
                None => SetCounters::new(g, classes, initially),
            };
            reuse.kept = Some((counters.counts(), y.clone()));
            counters
        }
        _ => SetCounters::new(g, classes, initially),
    };
    let mut x = AtomicBits::from_set(x0.clone());
    let mut frontier: Vec<u32> = Vec::new();
    // Choice nodes are numbered in state order, so this scan walks X word by word.
    for c in 0..g.n_choices() as u32 {
        if counters.is_zero(g, c) {
            let s = g.choice_state[c as usize];
            if x.remove_mut(s as usize) {
                frontier.push(s);
            }
        }
    }
    // Removal in rounds: the states removed in one round are the next round's
    // frontier. A large round runs on the pool (atomic counters and removals), a small
    // one serially; either way each state is removed once and each counter reaches
    // zero once, so X is the same.
    let mut next: Vec<u32> = Vec::new();
    while !frontier.is_empty() {
        if frontier.len() >= par_frontier && rayon::current_num_threads() > 1 {
            let (shared, xs) = (&counters, &x);
            let parts: Vec<(Vec<u32>, u64)> = frontier
                .par_chunks(1024)
                .map(|part| {
                    let (mut out, mut visits) = (Vec::new(), 0u64);
                    for &t in part {
                        for &e in g.incoming(t) {
                            visits += shared.lose_shared(g, e, lost, |c| {
                                let s = g.choice_state[c as usize];
                                if xs.remove(s as usize) {
                                    out.push(s);
                                }
                            });
                        }
                    }
                    (out, visits)
                })
                .collect();
            next.clear();
            for (out, v) in parts {
                counters.add_visits(v);
                next.extend_from_slice(&out);
            }
        } else {
            next.clear();
            for &t in &frontier {
                for &e in g.incoming(t) {
                    counters.lose(g, e, lost, |c| {
                        let s = g.choice_state[c as usize];
                        if x.remove_mut(s as usize) {
                            next.push(s);
                        }
                    });
                }
            }
        }
        std::mem::swap(&mut frontier, &mut next);
    }
    (x.into_set(), counters.visits())
}

/// The middle least fixpoint `μY. ∪_i νX_i` for guarantee `goal` relative to `z`;
/// with `record`, also every iteration's rings (for strategy extraction).
pub fn mu_y(g: &Graph, z: &BitSet, goal: usize, record: bool) -> (BitSet, Vec<Ring>) {
    let (y, rings, _) = mu_y_until(g, z, goal, record, None);
    (y, rings)
}

/// [`mu_y`] that gives up once `deadline` has passed (checked once per iteration): the
/// third value is then `Some(deadline)` and the first two are unfinished.
pub fn mu_y_until(
    g: &Graph,
    z: &BitSet,
    goal: usize,
    record: bool,
    deadline: Option<Deadline>,
) -> (BitSet, Vec<Ring>, Option<Deadline>) {
    let classes = goal_classes(g, goal);
    let m = mu_y_run(g, &classes, z, goal, record, deadline, None);
    (m.y, m.rings, m.stopped)
}

/// What one middle fixpoint found, with its work count.
struct MuY {
    y: BitSet,
    rings: Vec<Ring>,
    /// Every ring's `X_i` (kept when recycling, for the next outer iteration).
    xs: Vec<Vec<BitSet>>,
    stopped: Option<Deadline>,
    visits: u64,
}

fn mu_y_run(
    g: &Graph,
    classes: &[ClassMap],
    z: &BitSet,
    goal: usize,
    record: bool,
    deadline: Option<Deadline>,
    recycle: Option<&[Vec<BitSet>]>,
) -> MuY {
    let n = g.n_states();
    let mut y = BitSet::new(n);
    let mut rings = Vec::new();
    let mut visits = 0;
    let mut kept: Vec<Vec<BitSet>> = Vec::new();
    let mut starts: Vec<StartCounts> = (0..g.assumptions.len())
        .map(|_| StartCounts::default())
        .collect();
    loop {
        if past(deadline) {
            return MuY {
                y,
                rings,
                xs: kept,
                stopped: deadline,
                visits,
            };
        }
        // The assumptions' fixpoints only read Y and Z: in parallel.
        // Recycling: the previous outer iteration's X of this ring (or of its last ring,
        // where it needed fewer) is a superset of this one's, since Z and so every Y_r
        // only shrank; the greatest fixpoint may start from it.
        let ring = kept.len();
        let start = recycle.and_then(|p| p.get(ring).or(p.last()));
        // Once Y holds every state, every edge is good, so every X_i is every state
        // (no state has a choice without replies: it could never have joined Y). That
        // ring only confirms Y is stable: it is not computed.
        let y_full = n > 0 && y.count() == n;
        let found: Vec<(BitSet, u64)> = starts
            .par_iter_mut()
            .enumerate()
            .map(|(i, reuse)| {
                if y_full {
                    return (BitSet::full(n), 0);
                }
                let x0 = start.and_then(|s| s.get(i));
                nu_x_counted(g, &classes[i], z, &y, goal, i, x0, Some(reuse))
            })
            .collect();
        visits += found.iter().map(|f| f.1).sum::<u64>();
        let xs: Vec<BitSet> = found.into_iter().map(|f| f.0).collect();
        if recycle.is_some() {
            kept.push(xs.clone());
        }
        let mut next = y.clone();
        for x in &xs {
            next.union_with(x);
        }
        let stable = next == y;
        if record {
            rings.push(Ring {
                y: y.clone(),
                x: xs,
            });
        }
        if stable {
            return MuY {
                y,
                rings,
                xs: kept,
                stopped: None,
                visits,
            };
        }
        y = next;
    }
}

/// The winning region: the outer greatest fixpoint over Z, all guarantees of one
/// iteration computed in parallel (they only read Z).
pub fn winning(g: &Graph) -> Winning {
    fixpoint(g, None, None).0
}

/// [`winning`] that gives up once `deadline` has passed (checked once per outer and per
/// middle iteration), returning the deadline.
pub fn winning_until(g: &Graph, deadline: Option<Deadline>) -> Result<Winning, Deadline> {
    winning_or_lost(g, deadline, None)
}

/// A test on the current outer iterate Z; true means the answer is already known.
pub type Decided<'a> = &'a (dyn Fn(&BitSet) -> bool + Sync);

/// [`winning_until`] that also stops as soon as `decided(Z)` holds for an outer iterate
/// Z. Z only shrinks, so a condition that fails on Z (e.g. "the initial states are
/// winning") fails on the winning region too: the returned [`Winning`] then has
/// `complete == false` and its `z` is that iterate, a superset of the winning region.
pub fn winning_or_lost(
    g: &Graph,
    deadline: Option<Deadline>,
    decided: Option<Decided<'_>>,
) -> Result<Winning, Deadline> {
    match fixpoint(g, deadline, decided) {
        (w, None) => Ok(w),
        (_, Some(d)) => Err(d),
    }
}

/// The outer fixpoint; the second value is the deadline when it stopped the loop early.
fn fixpoint(
    g: &Graph,
    deadline: Option<Deadline>,
    decided: Option<Decided<'_>>,
) -> (Winning, Option<Deadline>) {
    let n = g.n_states();
    let goals = g.guarantees.len();
    let mut z = BitSet::full(n);
    let mut history = vec![z.clone()];
    let mut removed_at = vec![u32::MAX; n];
    let mut blocked_goal = vec![u32::MAX; n];
    let mut k = 0u32;
    let mut stopped = None;
    let mut visits = 0u64;
    let mut complete = !decided.is_some_and(|d| d(&z));
    // Classes per (guarantee, assumption), shared by every outer iteration.
    let classes: Vec<Vec<ClassMap>> = if complete {
        (0..goals)
            .into_par_iter()
            .map(|j| goal_classes(g, j))
            .collect()
    } else {
        Vec::new()
    };
    // Per guarantee, the previous outer iteration's rings' X (empty: none yet).
    let recycling = RECYCLE.load(Relaxed);
    let mut previous: Vec<Vec<Vec<BitSet>>> = vec![Vec::new(); goals];
    while complete {
        let results: Vec<MuY> = (0..goals)
            .into_par_iter()
            .map(|j| {
                let p = recycling.then_some(previous[j].as_slice());
                mu_y_run(g, &classes[j], &z, j, false, deadline, p)
            })
            .collect();
        visits += results.iter().map(|r| r.visits).sum::<u64>();
        if let Some(d) = results.iter().find_map(|r| r.stopped) {
            stopped = Some(d);
            break;
        }
        let mut ys: Vec<BitSet> = Vec::with_capacity(goals);
        for (j, r) in results.into_iter().enumerate() {
            ys.push(r.y);
            previous[j] = r.xs;
        }
        let mut next = z.clone();
        for y in &ys {
            next.intersect_with(y);
        }
        if next == z {
            break;
        }
        for s in z.iter() {
            if !next.contains(s) {
                removed_at[s] = k;
                blocked_goal[s] = ys.iter().position(|y| !y.contains(s)).unwrap_or(0) as u32;
            }
        }
        z = next;
        history.push(z.clone());
        k += 1;
        complete = !decided.is_some_and(|d| d(&z));
    }
    let w = Winning {
        z,
        history,
        removed_at,
        blocked_goal,
        visits,
        complete,
    };
    (w, stopped)
}
