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

/// A clause representation the distribution works on: a set of literals with the
/// union of two sets (`None` when it holds a literal and its negation).
trait Lits: Clone + Ord {
    /// The empty clause (false).
    fn none() -> Self;
    /// Whether this is the empty clause.
    fn is_none(&self) -> bool;
    /// Number of literals.
    fn count(&self) -> usize;
    /// The union of two clauses; `None` when it is a tautology.
    fn union(&self, other: &Self) -> Option<Self>;
    /// Sorts a set of clauses and drops duplicates; a representation may also drop
    /// clauses another one subsumes (the conjunction stays the same).
    fn normalise(clauses: &mut Vec<Self>) {
        clauses.sort_unstable();
        clauses.dedup();
    }
    /// Whether `a ∨ b` is `a` and may stand for every `a ∨ b'` (which it subsumes);
    /// only a representation that drops subsumed clauses says so.
    fn absorbs(_a: &Self, _b: &Self) -> bool {
        false
    }
}

impl Lits for Clause {
    fn none() -> Self {
        Vec::new()
    }
    fn is_none(&self) -> bool {
        self.is_empty()
    }
    fn count(&self) -> usize {
        self.len()
    }
    fn union(&self, other: &Self) -> Option<Self> {
        merge(self, other)
    }
}

/// A clause over at most [`BIT_SLOTS`] slots of one part, literal `local * 2 + negated`
/// as that bit (`local`: the slot's rank among the part's slots, so bits ascend with
/// the literals), so that a union is an `or` and a tautology a slot with both bits set.
type Bits = u128;

/// Parts reading at most this many slots are distributed as [`Bits`].
const BIT_SLOTS: usize = 64;

impl Lits for Bits {
    fn none() -> Self {
        0
    }
    fn is_none(&self) -> bool {
        *self == 0
    }
    fn count(&self) -> usize {
        self.count_ones() as usize
    }
    fn union(&self, other: &Self) -> Option<Self> {
        const POSITIVE: u128 = 0x5555_5555_5555_5555_5555_5555_5555_5555;
        let u = self | other;
        (u & (u >> 1) & POSITIVE == 0).then_some(u)
    }
    fn absorbs(a: &Self, b: &Self) -> bool {
        b & !a == 0
    }
    fn normalise(clauses: &mut Vec<Self>) {
        if clauses.contains(&0) {
            *clauses = vec![0];
            return;
        }
        // Shorter clauses first, so that every subsumer is kept before the clauses it
        // subsumes; kept clauses are filed under their lowest literal, which a clause
        // they subsume also holds.
        clauses.sort_unstable_by_key(|c| (c.count_ones(), *c));
        clauses.dedup();
        let mut under: [Vec<Bits>; 128] = std::array::from_fn(|_| Vec::new());
        clauses.retain(|&c| {
            let mut rest = c;
            while rest != 0 {
                let l = rest.trailing_zeros() as usize;
                if under[l].iter().any(|&k| k & !c == 0) {
                    return false;
                }
                rest &= rest - 1;
            }
            under[c.trailing_zeros() as usize].push(c);
            true
        });
    }
}

/// Orders bit clauses as their literal lists (ascending bits) compare
/// lexicographically: at the lowest bit where they differ, the clause holding it
/// comes first unless the other one has no higher bit (a proper prefix comes first).
fn lex_bits(a: &Bits, b: &Bits) -> std::cmp::Ordering {
    use std::cmp::Ordering;
    let d = a ^ b;
    if d == 0 {
        return Ordering::Equal;
    }
    let t = d.trailing_zeros();
    let a_has = (a >> t) & 1 == 1;
    let without = if a_has { b } else { a };
    // `without` lacks bit t: it comes first only if it has no higher bit either.
    let without_first = (without >> t) == 0;
    if a_has == without_first {
        Ordering::Greater
    } else {
        Ordering::Less
    }
}

/// Distribution of one arena's formulas into clauses of type `C`, memoising per
/// (node, polarity) so that subformulas shared between conjuncts are converted once.
/// The result of every node is its set of clauses without duplicates (and, when `C`
/// drops them, without subsumed clauses), in an order of `C`'s choosing; the budgets
/// apply to that set.
struct Distributor<'a, C, L> {
    arena: &'a FormulaArena,
    /// The unit clause of `(var, primed)` with the given sign (`true`: negated).
    lit: L,
    memo: HashMap<(NodeId, bool), Option<Rc<Vec<C>>>>,
    work: usize,
    depth: usize,
}

fn lits<C: Lits>(c: &[C]) -> usize {
    c.iter().map(|x| x.count()).sum()
}

impl<'a, C: Lits, L: Fn(VarId, bool, bool) -> C> Distributor<'a, C, L> {
    fn new(arena: &'a FormulaArena, lit: L) -> Self {
        Distributor {
            arena,
            lit,
            memo: HashMap::new(),
            work: 0,
            depth: 0,
        }
    }

    /// The clauses of `root` (of its negation when `positive` is false) under a fresh
    /// work budget, or `None` when they exceed the budget.
    fn run(&mut self, root: NodeId, positive: bool) -> Option<Rc<Vec<C>>> {
        self.work = 0;
        self.depth = 0;
        self.cnf(root, positive)
    }

    fn cnf(&mut self, n: NodeId, pol: bool) -> Option<Rc<Vec<C>>> {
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

    fn build(&mut self, n: NodeId, pol: bool) -> Option<Rc<Vec<C>>> {
        let arena = self.arena;
        match arena.node(n) {
            Node::Const(b) => Some(Rc::new(if *b == pol {
                Vec::new()
            } else {
                vec![C::none()]
            })),
            Node::Var { var, primed } => Some(Rc::new(vec![(self.lit)(*var, *primed, !pol)])),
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

    fn conj(&mut self, items: impl Iterator<Item = (NodeId, bool)>) -> Option<Rc<Vec<C>>> {
        let mut parts = Vec::new();
        for (c, p) in items {
            parts.push(self.cnf(c, p)?);
        }
        self.concat(parts)
    }

    fn concat(&mut self, parts: Vec<Rc<Vec<C>>>) -> Option<Rc<Vec<C>>> {
        if parts.len() == 1 {
            return parts.into_iter().next();
        }
        let mut out: Vec<C> = Vec::new();
        for p in &parts {
            if p.iter().any(|c| c.is_none()) {
                return Some(Rc::new(vec![C::none()]));
            }
            out.extend(p.iter().cloned());
            if out.len() > MAX_CLAUSES {
                return None;
            }
        }
        self.work += lits(&out);
        C::normalise(&mut out);
        Some(Rc::new(out))
    }

    fn disj(&mut self, items: impl Iterator<Item = (NodeId, bool)>) -> Option<Rc<Vec<C>>> {
        // The disjunction of no formula is false: one empty clause.
        let mut acc: Vec<C> = vec![C::none()];
        for (c, p) in items {
            let cl = self.cnf(c, p)?;
            if cl.is_empty() {
                // A true disjunct makes the whole disjunction true.
                return Some(Rc::new(Vec::new()));
            }
            if cl.iter().any(|c| c.is_none()) {
                // A false disjunct contributes nothing.
                continue;
            }
            if acc.len().saturating_mul(cl.len()) > 4 * MAX_CLAUSES {
                return None;
            }
            let mut next = Vec::with_capacity(acc.len() * cl.len());
            for a in &acc {
                if cl.iter().any(|b| C::absorbs(a, b)) {
                    self.work += a.count();
                    next.push(a.clone());
                    continue;
                }
                for b in cl.iter() {
                    if let Some(m) = a.union(b) {
                        self.work += m.count();
                        next.push(m);
                    }
                }
            }
            if self.work > MAX_WORK {
                return None;
            }
            C::normalise(&mut next);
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

/// Converts formulas of one arena to clauses over slots, sorted lexicographically. A
/// part reading at most [`BIT_SLOTS`] slots is distributed with clauses as bit sets over
/// its own slots (memoised within the part, subsumed clauses dropped: a disjunction of
/// cubes sharing literals then stays small); a larger one with literal lists, memoised
/// across the parts of the converter. Either is a CNF of the part, and the enumerator's
/// solutions and their order do not depend on which CNF it gets.
pub(super) struct Converter<'a, F> {
    arena: &'a FormulaArena,
    slot: F,
    wide: WideDistributor<'a>,
}

/// The distributor of parts over many slots (literal lists over the slots themselves).
type WideDistributor<'a> = Distributor<'a, Clause, Box<dyn Fn(VarId, bool, bool) -> Clause + 'a>>;

impl<'a, F: Fn(VarId, bool) -> u32 + Copy + 'a> Converter<'a, F> {
    /// A converter mapping variable `(var, primed)` to its slot with `slot`.
    pub(super) fn new(arena: &'a FormulaArena, slot: F) -> Self {
        let lit = move |v: VarId, p: bool, neg: bool| vec![slot(v, p) * 2 + neg as u32];
        Converter {
            arena,
            slot,
            wide: Distributor::new(arena, Box::new(lit)),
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
        let r = self.distribute(root, positive);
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

    /// Distribution of `root` by the representation its number of slots allows.
    fn distribute(&mut self, root: NodeId, positive: bool) -> Option<Cnf> {
        let mut slots: Vec<u32> = self
            .arena
            .support(root)
            .into_iter()
            .map(|(v, p)| (self.slot)(v, p))
            .collect();
        slots.sort_unstable();
        slots.dedup();
        if slots.len() > BIT_SLOTS {
            return self.wide.run(root, positive);
        }
        let slot = &self.slot;
        let local = |v: VarId, p: bool| -> u32 {
            let s = slot(v, p);
            slots.binary_search(&s).expect("slot in the part's support") as u32
        };
        let mut narrow = Distributor::new(self.arena, |v, p, neg: bool| -> Bits {
            1 << (local(v, p) * 2 + neg as u32)
        });
        let bits = narrow.run(root, positive)?;
        let mut sorted = bits.as_ref().clone();
        sorted.sort_unstable_by(lex_bits);
        let clauses = sorted
            .iter()
            .map(|&c| {
                let mut out = Vec::with_capacity(c.count_ones() as usize);
                let mut rest = c;
                while rest != 0 {
                    let b = rest.trailing_zeros();
                    out.push(slots[(b / 2) as usize] * 2 + (b & 1));
                    rest &= rest - 1;
                }
                out
            })
            .collect();
        Some(Rc::new(clauses))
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

    /// The value of `n` where variable `v` has bit `v` and its next copy bit `5 + v`.
    fn eval(arena: &FormulaArena, n: NodeId, at: u32) -> bool {
        let val = |v: &VarId, p: &bool| at >> (v.0 + if *p { 5 } else { 0 }) & 1 == 1;
        match arena.node(n) {
            Node::Const(b) => *b,
            Node::Var { var, primed } => val(var, primed),
            Node::Not(a) => !eval(arena, *a, at),
            Node::And(cs) => cs.iter().all(|&c| eval(arena, c, at)),
            Node::Or(cs) => cs.iter().any(|&c| eval(arena, c, at)),
            Node::Implies(a, b) => !eval(arena, *a, at) || eval(arena, *b, at),
            Node::Iff(a, b) => eval(arena, *a, at) == eval(arena, *b, at),
            Node::Xor(a, b) => eval(arena, *a, at) != eval(arena, *b, at),
        }
    }

    fn holds(cnf: &[Clause], at: u32) -> bool {
        let slot_val = |s: u32| at >> (if s >= 64 { s - 64 + 5 } else { s }) & 1 == 1;
        cnf.iter()
            .all(|c| c.iter().any(|&l| slot_val(l >> 1) != (l & 1 == 1)))
    }

    fn random_formula(arena: &mut FormulaArena, seed: &mut u64, depth: u32) -> NodeId {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let r = (*seed >> 33) as u32;
        if depth == 0 || r.is_multiple_of(7) {
            return arena.var(VarId(r / 7 % 5), r / 35 % 2 == 1);
        }
        let mut kids = |arena: &mut FormulaArena, k: usize| -> Vec<NodeId> {
            (0..k)
                .map(|_| random_formula(arena, seed, depth - 1))
                .collect()
        };
        match r / 7 % 6 {
            0 => {
                let a = kids(arena, 1)[0];
                arena.not(a)
            }
            1 => {
                let k = kids(arena, 2 + (r as usize >> 12) % 3);
                arena.and(k)
            }
            2 => {
                let k = kids(arena, 2 + (r as usize >> 12) % 3);
                arena.or(k)
            }
            3 => {
                let k = kids(arena, 2);
                arena.implies(k[0], k[1])
            }
            4 => {
                let k = kids(arena, 2);
                arena.iff(k[0], k[1])
            }
            _ => {
                let k = kids(arena, 2);
                arena.xor(k[0], k[1])
            }
        }
    }

    #[test]
    fn bit_and_list_clauses_are_the_same_function() {
        let mut arena = FormulaArena::new();
        let slot = |v: VarId, p: bool| if p { 64 + v.0 } else { v.0 };
        let mut seed = 7u64;
        let roots: Vec<NodeId> = (0..300)
            .map(|_| random_formula(&mut arena, &mut seed, 4))
            .collect();
        let mut conv = Converter::new(&arena, slot);
        for &root in &roots {
            for positive in [true, false] {
                let bits = conv.distribute(root, positive).expect("small formula");
                let list = conv.wide.run(root, positive).expect("small formula");
                // Bit clauses come in the order of the literal lists, each one sorted.
                assert!(bits.windows(2).all(|w| w[0] < w[1]));
                assert!(bits.iter().all(|c| c.windows(2).all(|w| w[0] < w[1])));
                assert!(bits.len() <= list.len());
                for at in 0..1u32 << 10 {
                    let want = eval(&arena, root, at) == positive;
                    assert_eq!(holds(&bits, at), want, "bits, root {root:?}");
                    assert_eq!(holds(&list, at), want, "lists, root {root:?}");
                }
            }
        }
    }

    #[test]
    fn bit_clauses_drop_subsumed_ones() {
        // (a & b) | (a & c): the lists keep a, (a | b), (a | c), (b | c); a subsumes two.
        let mut arena = FormulaArena::new();
        let (a, b, c) = (
            arena.var(VarId(0), false),
            arena.var(VarId(1), false),
            arena.var(VarId(2), false),
        );
        let ab = arena.and([a, b]);
        let ac = arena.and([a, c]);
        let f = arena.or([ab, ac]);
        let mut conv = Converter::new(&arena, |v: VarId, _| v.0);
        assert_eq!(
            conv.distribute(f, true).expect("small").as_ref(),
            &vec![vec![0], vec![2, 4]]
        );
        assert_eq!(conv.wide.run(f, true).expect("small").len(), 4);
    }
}
