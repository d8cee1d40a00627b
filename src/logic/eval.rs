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
/// recursion and no pointer chasing through the arena.
#[derive(Clone, Debug)]
pub struct Program {
    ops: Vec<Op>,
    args: Vec<u32>,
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
        Program { ops, args }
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
