//! Evaluation of formulas on packed states: two-valued on full valuations and
//! three-valued on partial ones (the basis of successor enumeration).

use super::formula::{FormulaArena, Node, NodeId};

/// A (possibly partial) valuation of one copy of the variables, as packed words.
/// Bit `i` of `known` says whether variable `i` has a value; its value is bit `i` of `value`.
#[derive(Clone, Copy, Debug)]
pub struct Partial<'a> {
    /// Values (meaningful only where `known` is set).
    pub value: &'a [u64],
    /// Which variables are assigned.
    pub known: &'a [u64],
}

/// Three-valued truth: false, true, or not yet determined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tri {
    /// Definitely false under every completion.
    False,
    /// Definitely true under every completion.
    True,
    /// Depends on unassigned variables.
    Unknown,
}

/// Reads bit `i` of a packed word slice.
#[inline]
pub fn get_bit(words: &[u64], i: usize) -> bool {
    (words[i >> 6] >> (i & 63)) & 1 == 1
}

/// Sets bit `i` of a packed word slice to `v`.
#[inline]
pub fn set_bit(words: &mut [u64], i: usize, v: bool) {
    let m = 1u64 << (i & 63);
    if v {
        words[i >> 6] |= m;
    } else {
        words[i >> 6] &= !m;
    }
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Const(bool),
    Cur(u32),
    Next(u32),
    Not(u32),
    And(u32, u32),
    Or(u32, u32),
    Xor(u32, u32),
    Iff(u32, u32),
    Implies(u32, u32),
}

/// A formula compiled once into a flat list of operations over slots (one slot per
/// reachable DAG node, children before parents), so evaluation is a single loop with no
/// recursion and no pointer chasing through the arena. A small disjunction of cubes
/// (most liveness lines: `!skill | goal'`, `react -> (a & b & c)`) is also kept as word
/// masks and evaluated by those instead.
#[derive(Clone, Debug)]
pub struct Program {
    ops: Vec<Op>,
    args: Vec<u32>,
    dnf: Option<Dnf>,
}

/// A disjunction of cubes as word masks: cube `c` is `masks[cubes[c]..cubes[c+1]]`, each
/// `(word, ones, zeros)` with `word` indexing the current words, or the next ones when
/// it has [`NEXT_WORD`] set.
#[derive(Clone, Debug)]
struct Dnf {
    cubes: Vec<u32>,
    masks: Vec<(u32, u64, u64)>,
}

/// Flag on a [`Dnf`] word index for the next-state copy.
const NEXT_WORD: u32 = 1 << 31;
/// Largest disjunction kept as masks (cubes, literals); bigger ones use the operations.
const DNF_CUBES: usize = 16;
const DNF_LITERALS: usize = 512;

/// A literal: (variable, primed, positive).
type Lit = (u32, bool, bool);

/// Deepest formula tried for the mask form: the search recurses, and deep formulas
/// (which must not overflow the stack) are not small disjunctions anyway.
const DNF_DEPTH: u32 = 32;

/// The formula `n` as a small disjunction of cubes of literals, if it is one.
fn dnf_of(arena: &FormulaArena, n: NodeId, positive: bool) -> Option<Vec<Vec<Lit>>> {
    dnf_at(arena, n, positive, 0)
}

fn dnf_at(arena: &FormulaArena, n: NodeId, positive: bool, depth: u32) -> Option<Vec<Vec<Lit>>> {
    if depth > DNF_DEPTH {
        return None;
    }
    let dnf_of =
        |arena: &FormulaArena, n: NodeId, positive: bool| dnf_at(arena, n, positive, depth + 1);
    let small = |d: Vec<Vec<Lit>>| {
        (d.len() <= DNF_CUBES && d.iter().map(Vec::len).sum::<usize>() <= DNF_LITERALS).then_some(d)
    };
    // Disjunction or conjunction of (child, polarity) items.
    let any = |items: &[(NodeId, bool)]| -> Option<Vec<Vec<Lit>>> {
        let mut out = Vec::new();
        for &(c, p) in items {
            out.extend(dnf_of(arena, c, p)?);
            if out.len() > DNF_CUBES {
                return None;
            }
        }
        small(out)
    };
    let all = |items: &[(NodeId, bool)]| -> Option<Vec<Vec<Lit>>> {
        let mut out: Vec<Vec<Lit>> = vec![Vec::new()];
        for &(c, p) in items {
            let d = dnf_of(arena, c, p)?;
            if out.len() * d.len() > DNF_CUBES {
                return None;
            }
            out = out
                .iter()
                .flat_map(|a| d.iter().map(move |b| a.iter().chain(b).copied().collect()))
                .collect();
        }
        small(out)
    };
    let with =
        |cs: &[NodeId], p: bool| -> Vec<(NodeId, bool)> { cs.iter().map(|&c| (c, p)).collect() };
    match arena.node(n) {
        Node::Const(b) => Some(if *b == positive {
            vec![Vec::new()]
        } else {
            Vec::new()
        }),
        Node::Var { var, primed } => Some(vec![vec![(var.0, *primed, positive)]]),
        Node::Not(a) => dnf_of(arena, *a, !positive),
        Node::Or(cs) if positive => any(&with(cs, true)),
        Node::And(cs) if !positive => any(&with(cs, false)),
        Node::And(cs) => all(&with(cs, true)),
        Node::Or(cs) => all(&with(cs, false)),
        // a -> b is !a | b; its negation a & !b.
        Node::Implies(a, b) if positive => any(&[(*a, false), (*b, true)]),
        Node::Implies(a, b) => all(&[(*a, true), (*b, false)]),
        Node::Xor(..) | Node::Iff(..) => None,
    }
}

impl Dnf {
    fn new(cubes: &[Vec<Lit>]) -> Dnf {
        let mut d = Dnf {
            cubes: vec![0],
            masks: Vec::new(),
        };
        for cube in cubes {
            let mut words: Vec<(u32, u64, u64)> = Vec::new();
            for &(v, primed, positive) in cube {
                let w = (v >> 6) | if primed { NEXT_WORD } else { 0 };
                let bit = 1u64 << (v & 63);
                let at = match words.iter().position(|m| m.0 == w) {
                    Some(i) => i,
                    None => {
                        words.push((w, 0, 0));
                        words.len() - 1
                    }
                };
                if positive {
                    words[at].1 |= bit;
                } else {
                    words[at].2 |= bit;
                }
            }
            // A cube with `x & !x` never holds: leave it out.
            if words.iter().all(|&(_, ones, zeros)| ones & zeros == 0) {
                d.masks.extend(words);
                d.cubes.push(d.masks.len() as u32);
            }
        }
        d
    }

    #[inline]
    fn eval(&self, cur: &[u64], next: &[u64]) -> bool {
        self.cubes.windows(2).any(|c| {
            self.masks[c[0] as usize..c[1] as usize]
                .iter()
                .all(|&(w, ones, zeros)| {
                    let i = (w & !NEXT_WORD) as usize;
                    let x = if w & NEXT_WORD != 0 { next[i] } else { cur[i] };
                    x & ones == ones && x & zeros == 0
                })
        })
    }
}

impl Program {
    /// Compiles the formula `root`.
    pub fn compile(arena: &FormulaArena, root: NodeId) -> Program {
        let order = arena.reachable(root);
        let slot: hashbrown::HashMap<NodeId, u32> = order
            .iter()
            .enumerate()
            .map(|(i, n)| (*n, i as u32))
            .collect();
        let mut ops = Vec::with_capacity(order.len());
        let mut args = Vec::new();
        for n in &order {
            let op = match arena.node(*n) {
                Node::Const(b) => Op::Const(*b),
                Node::Var { var, primed } => {
                    if *primed {
                        Op::Next(var.0)
                    } else {
                        Op::Cur(var.0)
                    }
                }
                Node::Not(a) => Op::Not(slot[a]),
                Node::And(cs) | Node::Or(cs) => {
                    let start = args.len() as u32;
                    args.extend(cs.iter().map(|c| slot[c]));
                    let len = cs.len() as u32;
                    if matches!(arena.node(*n), Node::And(_)) {
                        Op::And(start, len)
                    } else {
                        Op::Or(start, len)
                    }
                }
                Node::Xor(a, b) => Op::Xor(slot[a], slot[b]),
                Node::Iff(a, b) => Op::Iff(slot[a], slot[b]),
                Node::Implies(a, b) => Op::Implies(slot[a], slot[b]),
            };
            ops.push(op);
        }
        let dnf = dnf_of(arena, root, true).map(|d| Dnf::new(&d));
        Program { ops, args, dnf }
    }

    /// Number of operations (a measure of evaluation cost).
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// True for an empty program (never produced by `compile`).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// Two-valued evaluation on full current and next valuations.
    /// `scratch` is reused between calls to avoid allocation.
    pub fn eval(&self, cur: &[u64], next: &[u64], scratch: &mut Vec<u8>) -> bool {
        if let Some(d) = &self.dnf {
            return d.eval(cur, next);
        }
        self.eval_ops(cur, next, scratch)
    }

    /// [`Program::eval`] by the operations, never by the masks.
    fn eval_ops(&self, cur: &[u64], next: &[u64], scratch: &mut Vec<u8>) -> bool {
        scratch.clear();
        scratch.resize(self.ops.len(), 0);
        for (i, op) in self.ops.iter().enumerate() {
            let v = match *op {
                Op::Const(b) => b,
                Op::Cur(v) => get_bit(cur, v as usize),
                Op::Next(v) => get_bit(next, v as usize),
                Op::Not(a) => scratch[a as usize] == 0,
                Op::And(s, l) => self.args[s as usize..(s + l) as usize]
                    .iter()
                    .all(|&c| scratch[c as usize] != 0),
                Op::Or(s, l) => self.args[s as usize..(s + l) as usize]
                    .iter()
                    .any(|&c| scratch[c as usize] != 0),
                Op::Xor(a, b) => (scratch[a as usize] != 0) != (scratch[b as usize] != 0),
                Op::Iff(a, b) => (scratch[a as usize] != 0) == (scratch[b as usize] != 0),
                Op::Implies(a, b) => scratch[a as usize] == 0 || scratch[b as usize] != 0,
            };
            scratch[i] = v as u8;
        }
        scratch.last().copied().unwrap_or(1) != 0
    }

    /// Three-valued evaluation on partial current and next valuations (Kleene logic):
    /// `True`/`False` mean every completion agrees.
    pub fn eval3(&self, cur: Partial<'_>, next: Partial<'_>, scratch: &mut Vec<u8>) -> Tri {
        const F: u8 = 0;
        const T: u8 = 1;
        const U: u8 = 2;
        scratch.clear();
        scratch.resize(self.ops.len(), U);
        let read = |p: &Partial<'_>, v: u32| {
            let i = v as usize;
            if get_bit(p.known, i) {
                get_bit(p.value, i) as u8
            } else {
                U
            }
        };
        for (i, op) in self.ops.iter().enumerate() {
            let v = match *op {
                Op::Const(b) => b as u8,
                Op::Cur(v) => read(&cur, v),
                Op::Next(v) => read(&next, v),
                Op::Not(a) => match scratch[a as usize] {
                    U => U,
                    x => 1 - x,
                },
                Op::And(s, l) => {
                    let mut r = T;
                    for &c in &self.args[s as usize..(s + l) as usize] {
                        match scratch[c as usize] {
                            F => {
                                r = F;
                                break;
                            }
                            U => r = U,
                            _ => {}
                        }
                    }
                    r
                }
                Op::Or(s, l) => {
                    let mut r = F;
                    for &c in &self.args[s as usize..(s + l) as usize] {
                        match scratch[c as usize] {
                            T => {
                                r = T;
                                break;
                            }
                            U => r = U,
                            _ => {}
                        }
                    }
                    r
                }
                Op::Xor(a, b) => match (scratch[a as usize], scratch[b as usize]) {
                    (U, _) | (_, U) => U,
                    (x, y) => (x != y) as u8,
                },
                Op::Iff(a, b) => match (scratch[a as usize], scratch[b as usize]) {
                    (U, _) | (_, U) => U,
                    (x, y) => (x == y) as u8,
                },
                Op::Implies(a, b) => match (scratch[a as usize], scratch[b as usize]) {
                    (F, _) | (_, T) => T,
                    (T, F) => F,
                    _ => U,
                },
            };
            scratch[i] = v;
        }
        match scratch.last().copied().unwrap_or(T) {
            F => Tri::False,
            T => Tri::True,
            _ => Tri::Unknown,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logic::{FormulaArena, VarId};

    /// A random formula over `vars` variables (both copies), `depth` levels deep.
    fn random_formula(a: &mut FormulaArena, rng: &mut u64, vars: u32, depth: u32) -> NodeId {
        let mut next = || {
            *rng ^= *rng << 13;
            *rng ^= *rng >> 7;
            *rng ^= *rng << 17;
            *rng
        };
        let pick = next() % if depth == 0 { 2 } else { 9 };
        match pick {
            0 | 1 => {
                let v = (next() % u64::from(vars)) as u32;
                a.var(VarId(v), next() % 2 == 0)
            }
            2 => {
                let x = random_formula(a, rng, vars, depth - 1);
                a.not(x)
            }
            3 | 4 => {
                let k = 1 + next() % 4;
                let cs: Vec<NodeId> = (0..k)
                    .map(|_| random_formula(a, rng, vars, depth - 1))
                    .collect();
                if pick == 3 {
                    a.and(cs)
                } else {
                    a.or(cs)
                }
            }
            5 => {
                let x = random_formula(a, rng, vars, depth - 1);
                let y = random_formula(a, rng, vars, depth - 1);
                a.implies(x, y)
            }
            6 => {
                let x = random_formula(a, rng, vars, depth - 1);
                let y = random_formula(a, rng, vars, depth - 1);
                a.iff(x, y)
            }
            7 => a.constant(next() % 2 == 0),
            _ => {
                let x = random_formula(a, rng, vars, depth - 1);
                let y = random_formula(a, rng, vars, depth - 1);
                a.xor(x, y)
            }
        }
    }

    /// The mask form of small disjunctions of cubes agrees with the operations on
    /// random formulas and valuations, over variables in two words.
    #[test]
    fn dnf_masks_agree_with_the_operations() {
        let mut rng = 0x2545_F491_4F6C_DD1Du64;
        let (mut with_dnf, mut scratch) = (0, Vec::new());
        for _ in 0..3000 {
            let mut a = FormulaArena::new();
            let f = random_formula(&mut a, &mut rng, 100, 3);
            let p = Program::compile(&a, f);
            with_dnf += usize::from(p.dnf.is_some());
            for _ in 0..16 {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                let cur = [rng, rng.rotate_left(17)];
                let next = [rng.rotate_left(31), !rng];
                assert_eq!(
                    p.eval(&cur, &next, &mut scratch),
                    p.eval_ops(&cur, &next, &mut scratch)
                );
            }
        }
        assert!(
            with_dnf > 1000,
            "only {with_dnf} formulas had the mask form"
        );
    }
}
