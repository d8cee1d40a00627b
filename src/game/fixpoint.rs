//! The GR(1) fixpoint, in Slugs' transition-based form
//! (`νZ. ∩_j μY. ∪_i νX. cox((Js_j ∧ Z') ∨ Y' ∨ (¬Je_i ∧ X'))`), on the explicit graph.
//!
//! `cox(T)` holds in a state when every choice node (environment move) has an edge in
//! the transition set `T`. Each innermost greatest fixpoint is computed in time linear in
//! the graph: a counter per choice node holds how many of its edges are still good, and
//! removing a state decrements the counters of the choice nodes with edges into it.

use super::bitset::BitSet;
use super::graph::Graph;
use super::{past, Deadline};
use rayon::prelude::*;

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
}

/// The greatest fixpoint `νX. cox(good ∨ (¬Je_i ∧ X'))` where `good(e)` is
/// `(Js_j(e) ∧ Z(t)) ∨ Y(t)`, computed by counter-based removal.
pub fn nu_x(g: &Graph, z: &BitSet, y: &BitSet, goal: usize, assumption: usize) -> BitSet {
    let n = g.n_states();
    let js = &g.guarantee_edges[goal];
    let je = &g.assumption_edges[assumption];
    let good = |e: usize| {
        let t = g.edge_target[e] as usize;
        y.contains(t) || (js.contains(e) && z.contains(t))
    };
    let mut count = vec![0u32; g.n_choices()];
    let mut x = BitSet::full(n);
    let mut queue: Vec<u32> = Vec::new();
    for s in 0..n as u32 {
        let mut dead = false;
        for c in g.choices(s) {
            let k = g
                .edges(c)
                .filter(|&e| good(e as usize) || !je.contains(e as usize))
                .count() as u32;
            count[c as usize] = k;
            dead |= k == 0;
        }
        if dead {
            x.remove(s as usize);
            queue.push(s);
        }
    }
    while let Some(t) = queue.pop() {
        for &e in g.incoming(t) {
            let e = e as usize;
            // Only edges that were counted because their target was in X lose support.
            if good(e) || je.contains(e) {
                continue;
            }
            let c = g.edge_choice[e] as usize;
            count[c] -= 1;
            if count[c] == 0 {
                let s = g.choice_state[c];
                if x.remove(s as usize) {
                    queue.push(s);
                }
            }
        }
    }
    x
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
    let n = g.n_states();
    let mut y = BitSet::new(n);
    let mut rings = Vec::new();
    loop {
        if past(deadline) {
            return (y, rings, deadline);
        }
        let xs: Vec<BitSet> = (0..g.assumption_edges.len())
            .map(|i| nu_x(g, z, &y, goal, i))
            .collect();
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
            return (y, rings, None);
        }
        y = next;
    }
}

/// The winning region: the outer greatest fixpoint over Z, all guarantees of one
/// iteration computed in parallel (they only read Z).
pub fn winning(g: &Graph) -> Winning {
    fixpoint(g, None).0
}

/// [`winning`] that gives up once `deadline` has passed (checked once per outer and per
/// middle iteration), returning the deadline.
pub fn winning_until(g: &Graph, deadline: Option<Deadline>) -> Result<Winning, Deadline> {
    match fixpoint(g, deadline) {
        (w, None) => Ok(w),
        (_, Some(d)) => Err(d),
    }
}

/// The outer fixpoint; the second value is the deadline when it stopped the loop early.
fn fixpoint(g: &Graph, deadline: Option<Deadline>) -> (Winning, Option<Deadline>) {
    let n = g.n_states();
    let goals = g.guarantee_edges.len();
    let mut z = BitSet::full(n);
    let mut history = vec![z.clone()];
    let mut removed_at = vec![u32::MAX; n];
    let mut blocked_goal = vec![u32::MAX; n];
    let mut k = 0u32;
    let mut stopped = None;
    loop {
        let results: Vec<(BitSet, Vec<Ring>, Option<Deadline>)> = (0..goals)
            .into_par_iter()
            .map(|j| mu_y_until(g, &z, j, false, deadline))
            .collect();
        if let Some(d) = results.iter().find_map(|r| r.2) {
            stopped = Some(d);
            break;
        }
        let ys: Vec<BitSet> = results.into_iter().map(|r| r.0).collect();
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
    }
    let w = Winning {
        z,
        history,
        removed_at,
        blocked_goal,
    };
    (w, stopped)
}
