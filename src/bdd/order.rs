//! A static variable order for the BDD solver, by the FORCE heuristic (Aloul, Markov,
//! Sakallah): variables that occur in the same spec lines are pulled together.
//!
//! The vocabulary order (environment first) can be exponentially bad: in the factory
//! family every environment line `p_k' <-> ... arm1 = k ...` reads the system's arm
//! positions, which sit at the bottom, so the conjunction of these lines has to
//! remember every `p_k` above them. Slugs escapes by dynamic reordering (sifting); a
//! cheap static order from the lines' supports does the same here. Current and next
//! copies stay adjacent (interleaved); only the order of spec variables changes.

use crate::logic::Node;
use crate::spec::{Section, Spec};

/// FORCE iterations; the order converges in a few dozen on spec-sized inputs.
const ROUNDS: usize = 50;

/// Position of each spec variable in the order.
pub fn force_order(spec: &Spec) -> Vec<usize> {
    let n = spec.vocab.len();
    let mut edges: Vec<Vec<usize>> = Vec::new();
    for sec in Section::FORMULAS {
        for line in spec.section(sec) {
            // Each top-level conjunct is its own constraint.
            let mut vars: Vec<usize> = spec
                .arena
                .support(line.formula)
                .into_iter()
                .map(|(v, _)| v.index())
                .collect();
            vars.sort_unstable();
            vars.dedup();
            if vars.len() > 1 {
                edges.push(vars);
            }
        }
    }
    let mut pos: Vec<f64> = (0..n).map(|v| v as f64).collect();
    let mut order: Vec<usize> = (0..n).collect();
    for _ in 0..ROUNDS {
        let cog: Vec<f64> = edges
            .iter()
            .map(|e| e.iter().map(|&v| pos[v]).sum::<f64>() / e.len() as f64)
            .collect();
        let mut sum = vec![0f64; n];
        let mut cnt = vec![0usize; n];
        for (e, c) in edges.iter().zip(&cog) {
            for &v in e {
                sum[v] += c;
                cnt[v] += 1;
            }
        }
        let target: Vec<f64> = (0..n)
            .map(|v| {
                if cnt[v] == 0 {
                    pos[v]
                } else {
                    sum[v] / cnt[v] as f64
                }
            })
            .collect();
        let mut next = order.clone();
        // Stable on ties: bits of one integer keep their relative order.
        next.sort_by(|&a, &b| {
            target[a]
                .total_cmp(&target[b])
                .then(pos[a].total_cmp(&pos[b]))
        });
        let changed = next != order;
        order = next;
        for (k, &v) in order.iter().enumerate() {
            pos[v] = k as f64;
        }
        if !changed {
            break;
        }
    }
    positions(&order)
}

/// Position of each spec variable with the system's variables first, each player's in
/// declaration order. In the factory family every environment line `p_k' <-> ... arm1
/// = k ...` reads the arms (system variables): with them on top each line is a small
/// chain under every arm valuation, and the environment's relation of 9x3 has 45,000
/// nodes against FORCE's 917,000.
pub fn sys_first_order(spec: &Spec) -> Vec<usize> {
    let (n, n_env) = (spec.vocab.len(), spec.vocab.n_env());
    (0..n)
        .map(|v| {
            if v >= n_env {
                v - n_env
            } else {
                v + (n - n_env)
            }
        })
        .collect()
}

/// Position of each spec variable with the bits of related integers interleaved, most
/// significant bit first, aligned by significance: integers (of two bits or more)
/// whose bits meet in one formula node (`robx < obsx`, `robx' + 1 <= robx + movx`:
/// comparators and adders combine bit k of both) form a block, and blocks and the
/// remaining variables follow declaration order (a block where its first member is
/// declared). On moving_obstacle_24x24 the blocks are {obsx, robx, movx} and {obsy,
/// roby, movy}: ρe ∧ ρs has 1.9 k nodes against FORCE's 22 k, the winning region's
/// iterates a fifth of the nodes, and the fixpoint runs 19x faster. Without such
/// blocks (integers never compared with each other) only the bit order changes, MSB
/// first, which also helped there (5.5 s to 3.9 s).
pub fn interleaved_order(spec: &Spec) -> Vec<usize> {
    interleaved_with(spec, &Integers::of(spec))
}

/// [`interleaved_order`] over integers already found.
fn interleaved_with(spec: &Spec, ints: &Integers) -> Vec<usize> {
    let int_of = &ints.int_of;
    let mut blocks = related_ints(spec, ints);
    let n = spec.vocab.len();
    // Declaration order of units: a block at its first declared bit, other
    // variables alone.
    let mut order: Vec<usize> = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    for v in 0..n {
        if placed[v] {
            continue;
        }
        let Some(k) = int_of[v] else {
            placed[v] = true;
            order.push(v);
            continue;
        };
        let root = blocks.find(k);
        let members: Vec<&Vec<usize>> = (0..ints.bits.len())
            .filter(|&m| blocks.find(m) == root)
            .map(|m| &ints.bits[m])
            .collect();
        let width = members.iter().map(|bits| bits.len()).max().unwrap_or(0);
        for bit in (0..width).rev() {
            for bits in &members {
                if let Some(&b) = bits.get(bit) {
                    if b < n && !placed[b] {
                        placed[b] = true;
                        order.push(b);
                    }
                }
            }
        }
    }
    positions(&order)
}

/// [`interleaved_order`] with the selectors on top: the integers (or single
/// variables) whose current value is read by more than half of the transition lines
/// (the lines of ρe and ρs that read a current value and constrain a next one), where
/// those lines constrain the next values of at least two other integers. Such a
/// variable is a multiplexer's select line: Cinderella's `e`, the pair of buckets
/// emptied, guards every bucket's update `(e = i | e = i-1) -> y_i' = x_i'`. Below
/// the buckets, every node of a bucket has to remember which of the six choices is
/// being followed; on top, it splits the relation once into six simple ones. On
/// cinderella_n6_k2_c13_b6 the largest `∃y'. ρs ∧ Z'` has 52 k nodes on top against
/// 2.28 M at the bottom. `None` when the spec has no selector.
pub fn selectors_first_order(spec: &Spec) -> Option<OnTop> {
    let ints = Integers::of(spec);
    let int_of = &ints.int_of;
    let n = spec.vocab.len();
    // A unit is an integer of two bits or more (`n + k` for integer `k`) or a single
    // variable (its index).
    let unit = |v: usize| int_of[v].map_or(v, |k| n + k);
    let mut lines = 0usize;
    let mut reads: hashbrown::HashMap<usize, usize> = hashbrown::HashMap::new();
    let mut targets: hashbrown::HashMap<usize, hashbrown::HashSet<usize>> =
        hashbrown::HashMap::new();
    for sec in TRANSITION_SECTIONS {
        for line in spec.section(sec) {
            let support = spec.arena.support(line.formula);
            let next: hashbrown::HashSet<usize> = support
                .iter()
                .filter(|(_, primed)| *primed)
                .map(|(v, _)| unit(v.index()))
                .collect();
            let read: hashbrown::HashSet<usize> = support
                .iter()
                .filter(|(_, primed)| !*primed)
                .map(|(v, _)| unit(v.index()))
                .collect();
            if next.is_empty() || read.is_empty() {
                continue;
            }
            lines += 1;
            for &u in &read {
                *reads.entry(u).or_default() += 1;
                targets
                    .entry(u)
                    .or_default()
                    .extend(next.iter().filter(|&&w| w != u));
            }
        }
    }
    let is_selector = |u: usize| {
        2 * reads.get(&u).copied().unwrap_or(0) > lines
            && targets.get(&u).is_some_and(|t| t.len() >= 2)
    };
    // The inverse of the positions: the variables from the top down.
    let order = positions(&interleaved_with(spec, &ints));
    let (mut top, rest): (Vec<usize>, Vec<usize>) =
        order.into_iter().partition(|&v| is_selector(unit(v)));
    if top.is_empty() {
        return None;
    }
    let count = top.len();
    top.extend(rest);
    Some(OnTop {
        pos: positions(&top),
        count,
    })
}

/// An order that puts chosen variables on top ([`selectors_first_order`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OnTop {
    /// Position of each spec variable.
    pub pos: Vec<usize>,
    /// How many variables are the chosen ones (those at positions `0..count`).
    pub count: usize,
}

impl OnTop {
    /// Whether the order `other` has the same variables on top, in any order among
    /// them.
    pub fn same_top(&self, other: &[usize]) -> bool {
        self.pos
            .iter()
            .zip(other)
            .all(|(&mine, &theirs)| (mine < self.count) == (theirs < self.count))
    }
}

/// The sections whose lines relate a state to the next.
const TRANSITION_SECTIONS: [Section; 4] = [
    Section::EnvTrans,
    Section::SysTrans,
    Section::EnvTransHard,
    Section::SysTransHard,
];

/// The integers of at least two bits, as the orders see them.
struct Integers {
    /// Each integer's bits (spec variable indices), least significant first.
    bits: Vec<Vec<usize>>,
    /// The integer (index into `bits`) of each spec variable that is one of its bits.
    int_of: Vec<Option<usize>>,
}

impl Integers {
    /// The declared integers of `spec`, or, when it declares none (a `.slugsin` file),
    /// those whose bits are named as Slugs' compiler names them.
    fn of(spec: &Spec) -> Integers {
        let bits: Vec<Vec<usize>> = if spec.ints.is_empty() {
            compiled_ints(spec)
        } else {
            spec.ints
                .iter()
                .map(|iv| iv.bits.iter().map(|b| b.index()).collect())
                .collect()
        };
        let bits: Vec<Vec<usize>> = bits.into_iter().filter(|b| b.len() >= 2).collect();
        let mut int_of: Vec<Option<usize>> = vec![None; spec.vocab.len()];
        for (k, bs) in bits.iter().enumerate() {
            for &b in bs {
                if let Some(slot) = int_of.get_mut(b) {
                    *slot = Some(k);
                }
            }
        }
        Integers { bits, int_of }
    }
}

/// The integers Slugs' compiler wrote as booleans: `x: 0...6` becomes `x@0.0.6`,
/// `x@1`, `x@2`, least significant first. Each is the run of variables `base@k` for
/// k = 0, 1, … from one named `base@0.min.max`, up to the first missing k.
fn compiled_ints(spec: &Spec) -> Vec<Vec<usize>> {
    let mut index: hashbrown::HashMap<&str, usize> = hashbrown::HashMap::new();
    for (id, v) in spec.vocab.iter() {
        index.insert(v.name.as_str(), id.index());
    }
    let mut ints = Vec::new();
    for (id, v) in spec.vocab.iter() {
        let Some((base, range)) = v.name.rsplit_once('@') else {
            continue;
        };
        let mut parts = range.split('.');
        let lowest_bit = parts.next() == Some("0")
            && parts.clone().count() == 2
            && parts.all(|p| p.trim_start_matches('-').parse::<i64>().is_ok());
        if !lowest_bit {
            continue;
        }
        let mut bits = vec![id.index()];
        while let Some(&b) = index.get(format!("{base}@{}", bits.len()).as_str()) {
            bits.push(b);
        }
        ints.push(bits);
    }
    ints
}

/// Disjoint sets of integers (indices into [`Integers::bits`]), with path halving.
struct UnionFind(Vec<usize>);

impl UnionFind {
    /// The representative of `a`'s set.
    fn find(&mut self, mut a: usize) -> usize {
        let uf = &mut self.0;
        while uf[a] != a {
            uf[a] = uf[uf[a]];
            a = uf[a];
        }
        a
    }

    /// Merges the sets of `a` and `b`.
    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        self.0[ra] = rb;
    }
}

/// The blocks of related integers: two integers are related when their bits (or
/// negated bits) are direct children of one formula node.
fn related_ints(spec: &Spec, ints: &Integers) -> UnionFind {
    let int_of = &ints.int_of;
    let mut uf = UnionFind((0..ints.bits.len()).collect());
    let arena = &spec.arena;
    let literal_int = |c: &crate::logic::NodeId| -> Option<usize> {
        let var = match arena.node(*c) {
            Node::Var { var, .. } => var,
            Node::Not(a) => match arena.node(*a) {
                Node::Var { var, .. } => var,
                _ => return None,
            },
            _ => return None,
        };
        int_of.get(var.index()).copied().flatten()
    };
    for id in 0..arena.len() {
        let kids = arena.children(crate::logic::NodeId(id as u32));
        let mut first: Option<usize> = None;
        for k in kids.iter().filter_map(literal_int) {
            match first {
                None => first = Some(k),
                Some(f) => uf.union(f, k),
            }
        }
    }
    uf
}

/// The position of each variable in `order` (the inverse permutation).
fn positions(order: &[usize]) -> Vec<usize> {
    let mut out = vec![0usize; order.len()];
    for (k, &v) in order.iter().enumerate() {
        out[v] = k;
    }
    out
}
