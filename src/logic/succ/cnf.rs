//! Conversion of formulas to CNF by negation normal form and distribution, with a size
//! budget. Only formulas whose CNF stays small are converted; the others are evaluated
//! three-valued by the enumerator. Distribution (not Tseitin) is used on purpose: the
//! enumerator assigns only the variables of the formula, so it cannot introduce
//! auxiliary variables without changing the set of solutions it reports.

use crate::logic::{FormulaArena, Node, NodeId, VarId};
use hashbrown::HashMap;
use std::rc::Rc;
use std::sync::{Mutex, OnceLock};

/// A clause: sorted, duplicate-free and tautology-free literals `slot * 2 + negated`.
pub(super) type Clause = Vec<u32>;
/// A conjunction of clauses, shared between the memo and its users.
pub(super) type Cnf = Rc<Vec<Clause>>;

/// At most this many clauses per subformula.
const MAX_CLAUSES: usize = 10_000;
/// At most this many literals per subformula (the frame axioms of skill games have a
/// few hundred literals per clause, times one clause per location variable).
const MAX_LITS: usize = 400_000;
/// At most this much merge work (literals produced) per converted part.
const MAX_WORK: usize = 4_000_000;
/// Recursion depth limit (deeper formulas stay general rather than risking the stack).
const MAX_DEPTH: usize = 800;

/// Formulas whose written-out form is longer than this many words are not looked up
/// in the [`Shared`] cache (writing out a formula with much sharing, such as an adder,
/// could cost more than converting it).
const MAX_KEY: usize = 4096;
/// The [`Shared`] cache holds at most this many words of keys and clauses.
const MAX_SHARED_WORDS: usize = 8 << 20;

/// Conversions kept across converters (and so across the enumerators of many specs
/// built by one process, as repair's verification builds one spec per suggestion):
/// keyed by the formula written out over slots with its polarity, holding its CNF or
/// `None` when it did not fit the budget. A hit is the exact CNF of the formula (or
/// leaves it general), whichever converter made it; the solutions of an enumerator,
/// and their order (that of its search over the variables), do not depend on which
/// parts are clauses, so the cache changes speed only.
#[derive(Default)]
struct Shared {
    map: HashMap<Vec<u32>, Option<Vec<Clause>>>,
    words: usize,
}

fn shared() -> &'static Mutex<Shared> {
    static SHARED: OnceLock<Mutex<Shared>> = OnceLock::new();
    SHARED.get_or_init(|| Mutex::new(Shared::default()))
}

/// Converts formulas of one arena, memoising per (node, polarity) so that subformulas
/// shared between conjuncts are converted once.
pub(super) struct Converter<'a, F> {
    arena: &'a FormulaArena,
    slot: F,
    memo: HashMap<(NodeId, bool), Option<Cnf>>,
    work: usize,
    depth: usize,
}

/// Merges two clauses; `None` when the union is a tautology.
fn merge(a: &[u32], b: &[u32]) -> Option<Clause> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    while i < a.len() || j < b.len() {
        let next = if j == b.len() || (i < a.len() && a[i] <= b[j]) {
            let x = a[i];
            i += 1;
            if j < b.len() && b[j] == x {
                j += 1;
            }
            x
        } else {
            let x = b[j];
            j += 1;
            x
        };
        if let Some(&last) = out.last() {
            // Literals of one slot are adjacent (slot * 2, slot * 2 + 1).
            if last ^ 1 == next {
                return None;
            }
        }
        out.push(next);
    }
    Some(out)
}

fn lits(c: &[Clause]) -> usize {
    c.iter().map(|x| x.len()).sum()
}

impl<'a, F: Fn(VarId, bool) -> u32> Converter<'a, F> {
    /// A converter mapping variable `(var, primed)` to its slot with `slot`.
    pub(super) fn new(arena: &'a FormulaArena, slot: F) -> Self {
        Converter {
            arena,
            slot,
            memo: HashMap::new(),
            work: 0,
            depth: 0,
        }
    }

    /// The CNF of `root` (of its negation when `positive` is false), or `None` when it
    /// exceeds the budget.
    pub(super) fn convert(&mut self, root: NodeId, positive: bool) -> Option<Cnf> {
        let key = self.key(root, positive);
        if let Some(k) = &key {
            let cache = shared().lock().unwrap_or_else(|p| p.into_inner());
            if let Some(hit) = cache.map.get(k) {
                return hit.clone().map(Rc::new);
            }
        }
        self.work = 0;
        self.depth = 0;
        let r = self.cnf(root, positive);
        if let Some(k) = key {
            let mut cache = shared().lock().unwrap_or_else(|p| p.into_inner());
            let words = k.len() + r.as_ref().map_or(0, |c| lits(c) + c.len());
            if cache.words + words <= MAX_SHARED_WORDS {
                cache.words += words;
                cache.map.insert(k, r.as_ref().map(|c| c.as_ref().clone()));
            }
        }
        r
    }

    /// `root` written out over slots (tags, arities, slots) after its polarity, or
    /// `None` when that is longer than [`MAX_KEY`].
    fn key(&self, root: NodeId, positive: bool) -> Option<Vec<u32>> {
        let mut out = vec![positive as u32];
        let mut stack = vec![root];
        while let Some(n) = stack.pop() {
            if out.len() > MAX_KEY {
                return None;
            }
            match self.arena.node(n) {
                Node::Const(b) => out.extend([0, *b as u32]),
                Node::Var { var, primed } => out.extend([1, (self.slot)(*var, *primed)]),
                Node::Not(a) => {
                    out.push(2);
                    stack.push(*a);
                }
                Node::And(cs) | Node::Or(cs) => {
                    let tag = if matches!(self.arena.node(n), Node::And(_)) {
                        3
                    } else {
                        4
                    };
                    out.extend([tag, cs.len() as u32]);
                    stack.extend(cs.iter().rev());
                }
                Node::Implies(a, b) | Node::Iff(a, b) | Node::Xor(a, b) => {
                    let tag = match self.arena.node(n) {
                        Node::Implies(..) => 5,
                        Node::Iff(..) => 6,
                        _ => 7,
                    };
                    out.push(tag);
                    stack.push(*b);
                    stack.push(*a);
                }
            }
        }
        Some(out)
    }

    fn cnf(&mut self, n: NodeId, pol: bool) -> Option<Cnf> {
        if let Some(r) = self.memo.get(&(n, pol)) {
            return r.clone();
        }
        if self.depth > MAX_DEPTH || self.work > MAX_WORK {
            // Not memoised: the failure is due to the context, not to the node.
            return None;
        }
        self.depth += 1;
        let r = self.build(n, pol);
        self.depth -= 1;
        let r = r.filter(|c| c.len() <= MAX_CLAUSES && lits(c) <= MAX_LITS);
        self.memo.insert((n, pol), r.clone());
        r
    }

    fn build(&mut self, n: NodeId, pol: bool) -> Option<Cnf> {
        let arena = self.arena;
        match arena.node(n) {
            Node::Const(b) => Some(Rc::new(if *b == pol {
                Vec::new()
            } else {
                vec![Vec::new()]
            })),
            Node::Var { var, primed } => {
                let s = (self.slot)(*var, *primed);
                Some(Rc::new(vec![vec![s * 2 + (!pol) as u32]]))
            }
            Node::Not(a) => self.cnf(*a, !pol),
            Node::And(cs) if pol => self.conj(cs.iter().map(|c| (*c, true))),
            Node::Or(cs) if !pol => self.conj(cs.iter().map(|c| (*c, false))),
            Node::And(cs) => self.disj(cs.iter().map(|c| (*c, false))),
            Node::Or(cs) => self.disj(cs.iter().map(|c| (*c, true))),
            Node::Implies(a, b) => {
                if pol {
                    self.disj([(*a, false), (*b, true)].into_iter())
                } else {
                    self.conj([(*a, true), (*b, false)].into_iter())
                }
            }
            Node::Iff(a, b) | Node::Xor(a, b) => {
                // a <-> b  ==  (!a | b) & (a | !b);   !(a <-> b)  ==  (a | b) & (!a | !b).
                let iff = matches!(arena.node(n), Node::Iff(..)) == pol;
                let (x, y) = if iff {
                    (
                        self.disj([(*a, false), (*b, true)].into_iter())?,
                        self.disj([(*a, true), (*b, false)].into_iter())?,
                    )
                } else {
                    (
                        self.disj([(*a, true), (*b, true)].into_iter())?,
                        self.disj([(*a, false), (*b, false)].into_iter())?,
                    )
                };
                self.concat(vec![x, y])
            }
        }
    }

    fn conj(&mut self, items: impl Iterator<Item = (NodeId, bool)>) -> Option<Cnf> {
        let mut parts = Vec::new();
        for (c, p) in items {
            parts.push(self.cnf(c, p)?);
        }
        self.concat(parts)
    }

    fn concat(&mut self, parts: Vec<Cnf>) -> Option<Cnf> {
        if parts.len() == 1 {
            return parts.into_iter().next();
        }
        let mut out: Vec<Clause> = Vec::new();
        for p in &parts {
            if p.iter().any(|c| c.is_empty()) {
                return Some(Rc::new(vec![Vec::new()]));
            }
            out.extend(p.iter().cloned());
            if out.len() > MAX_CLAUSES {
                return None;
            }
        }
        self.work += lits(&out);
        out.sort_unstable();
        out.dedup();
        Some(Rc::new(out))
    }

    fn disj(&mut self, items: impl Iterator<Item = (NodeId, bool)>) -> Option<Cnf> {
        // The disjunction of no formula is false: one empty clause.
        let mut acc: Vec<Clause> = vec![Vec::new()];
        for (c, p) in items {
            let cl = self.cnf(c, p)?;
            if cl.is_empty() {
                // A true disjunct makes the whole disjunction true.
                return Some(Rc::new(Vec::new()));
            }
            if cl.iter().any(|c| c.is_empty()) {
                // A false disjunct contributes nothing.
                continue;
            }
            if acc.len().saturating_mul(cl.len()) > 4 * MAX_CLAUSES {
                return None;
            }
            let mut next = Vec::with_capacity(acc.len() * cl.len());
            for a in &acc {
                for b in cl.iter() {
                    if let Some(m) = merge(a, b) {
                        self.work += m.len();
                        next.push(m);
                    }
                }
            }
            if self.work > MAX_WORK {
                return None;
            }
            next.sort_unstable();
            next.dedup();
            if next.len() > MAX_CLAUSES || lits(&next) > MAX_LITS {
                return None;
            }
            if next.is_empty() {
                return Some(Rc::new(Vec::new()));
            }
            acc = next;
        }
        Some(Rc::new(acc))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merge_detects_tautologies_and_duplicates() {
        assert_eq!(merge(&[2, 5], &[2, 7]), Some(vec![2, 5, 7]));
        assert_eq!(merge(&[2, 5], &[3]), None);
        assert_eq!(merge(&[], &[4]), Some(vec![4]));
    }
}
