//! Fast successor enumeration: the same contract as the reference
//! [`Enumerator`](crate::logic::enumerate::Enumerator) for
//! [`Target::Next`](crate::logic::enumerate::Target::Next), but built for transition
//! relations with hundreds of variables (skill games).
//!
//! Design. Every conjunct is split at its top-level conjunctions and each part is
//! converted to CNF by distribution when that stays small (`cnf`); the rest stay
//! *general* and are evaluated three-valued as in the reference. A literal is on a
//! *slot*: current variable `i` is slot `i`, next variable `i` is slot `words * 64 + i`,
//! so that the known values of one call are simply `fixed ++ base` as packed words.
//! Slots of next variables in `order` are *free* (assigned by the search); all other
//! slots are *fixed* per call.
//!
//! * Clauses over free slots only are *static*: units, binary clauses as implication
//!   lists (`l` true forces these literals), and longer clauses with occurrence lists and
//!   per-call counters of false literals. All of this is immutable across calls.
//! * Clauses that also have fixed literals are *keyed*: indexed under one fixed literal
//!   (a negative one when possible: one-hot variables are mostly false, so the clause is
//!   usually satisfied by its key and never visited). Per call, only clauses whose key is
//!   false are visited; their other fixed literals are tested (with word masks when there
//!   are many, as in frame axioms), and an unsatisfied clause shrinks to its free
//!   literals: empty means no solution, a unit is assigned at the root, longer ones
//!   become temporary clauses of this call.
//! * The search is a DFS over the order positions (false first, then true) with unit
//!   propagation on a trail; general parts are re-evaluated when one of their free
//!   variables is assigned and cut the branch when false. At a leaf every clause and
//!   every general part is satisfied, so each leaf is one solution, reported once.
//!
//! The cost per call is about the keyed clauses whose key is false plus, per solution,
//! the propagation along one DFS path, instead of the reference's re-evaluation of every
//! conjunct mentioning each assigned variable.

mod cnf;
mod split;
#[cfg(test)]
mod tests;

use crate::logic::{get_bit, set_bit, FormulaArena, Node, NodeId, Partial, Program, Tri, VarId};
use hashbrown::HashSet;
use std::time::Instant;

pub use split::SplitCache;

/// A seeded bug for mutation-testing the checker, in test builds only: while switched
/// on for a thread, propagation there skips the binary implications, so the search
/// yields successors that break binary clauses. `check` must then reject the solver's
/// answers (it never uses this module).
#[cfg(test)]
pub(crate) mod mutation {
    use std::cell::Cell;

    thread_local! {
        static DROP_BINARY: Cell<bool> = const { Cell::new(false) };
    }

    /// Switches the seeded bug on or off for the calling thread.
    pub(crate) fn set(on: bool) {
        DROP_BINARY.with(|c| c.set(on));
    }

    /// Whether the seeded bug is on for the calling thread.
    pub(crate) fn on() -> bool {
        DROP_BINARY.with(Cell::get)
    }
}

/// Keyed clauses with more remaining fixed literals than this test them with word masks.
const SMALL_FIXED: usize = 6;

/// Cliques of `!a | !b` clauses at least this large are handled as at-most-one groups.
const MIN_AMO: usize = 8;

/// Per-assignment state of a free variable.
const UNASSIGNED: u8 = 0;
const FALSE: u8 = 1;
const TRUE: u8 = 2;

/// A clause with fixed literals, reduced per call to its free literals.
#[derive(Clone, Debug)]
struct Keyed {
    /// Free literals: `keyed_free[free.0..free.1]`.
    free: (u32, u32),
    /// Other fixed literals (slot literals): `keyed_fixed[fixed.0..fixed.1]`.
    fixed: (u32, u32),
    /// When set, the other fixed literals as masks instead: positive slots at
    /// `masks[m * 4w .. m * 4w + 2w]`, negative slots in the next `2w` words.
    mask: Option<u32>,
}

/// The keyed clauses of one fixed slot.
#[derive(Clone, Debug)]
struct KeySlot {
    slot: u32,
    /// Clauses keyed on the positive literal: visited when the slot is false.
    when_false: (u32, u32),
    /// Clauses keyed on the negative literal: visited when the slot is true.
    when_true: (u32, u32),
}

/// A conjunct part that did not fit in CNF.
#[derive(Clone, Debug)]
struct General {
    program: Program,
    /// The part is the negation of the program's formula.
    negated: bool,
}

/// A conjunction prepared for fast enumeration of the next values of `order`.
#[derive(Clone, Debug)]
pub struct FastEnumerator {
    order: Vec<VarId>,
    words: usize,
    /// Some part is constant false: no solutions ever.
    always_false: bool,
    /// At-most-one group of each order position (`u32::MAX`: none). The pairwise
    /// clauses `!a | !b` of a group are not stored: a second true member is a conflict,
    /// and members are not forced false eagerly (that would cost the group's size on
    /// every true member, the quadratic part of skill games' mutual exclusion).
    amo: Vec<u32>,
    /// Static unit clauses (free literals `position * 2 + negated`).
    units: Vec<u32>,
    /// CSR by free literal: the literals a true literal forces (binary clauses).
    bin_start: Vec<u32>,
    bin: Vec<u32>,
    /// CSR of static clauses with three or more literals.
    long_start: Vec<u32>,
    long_lits: Vec<u32>,
    /// CSR by free literal: the long clauses containing it.
    occ_start: Vec<u32>,
    occ: Vec<u32>,
    key_slots: Vec<KeySlot>,
    /// Keyed clause ids, grouped by key (ranges in [`KeySlot`]).
    key_list: Vec<u32>,
    keyed: Vec<Keyed>,
    keyed_free: Vec<u32>,
    keyed_fixed: Vec<u32>,
    masks: Vec<u64>,
    general: Vec<General>,
    /// CSR by order position: general parts mentioning that variable.
    gen_start: Vec<u32>,
    gen_watch: Vec<u32>,
    /// Independent components of the constraints (for [`SplitCache`]).
    split: split::Split,
    /// Per order position: a member of an at-most-one group whose being false has no
    /// consequence (no binary implication of its negation, no long clause or general
    /// part with it). Once another member of its group is true such a position is
    /// false in every solution below, so the search leaves it unassigned (its value
    /// bit is 0) instead of deciding it: a solution of a skill game's 450 mutually
    /// exclusive skills then costs a few steps, not a walk over every open skill.
    silent: Vec<bool>,
    /// Number of at-most-one groups.
    amo_groups: usize,
}

/// Compile-time choices of [`FastEnumerator::build`].
#[derive(Clone, Copy, Debug)]
struct Tuning {
    /// Keyed clauses with more other fixed literals than this use word masks.
    small_fixed: usize,
    /// Convert to CNF at all (else every part is general).
    use_cnf: bool,
    /// Cliques of negative binary clauses at least this large become at-most-one groups.
    min_amo: usize,
}

/// A decision of the search: where the trail stood before it, and which branch is on.
#[derive(Clone, Copy, Debug)]
struct Decision {
    trail_mark: u32,
    sat_mark: u32,
    /// The order position decided.
    pos: u32,
    /// Its index in the open positions.
    idx: u32,
    flipped: bool,
}

/// Scratch memory of [`FastEnumerator::for_each`], reusable across calls and
/// enumerators (one per thread); everything is reset at the start of each call.
#[derive(Default, Debug)]
pub struct FastWorkspace {
    /// Fixed slot values: `fixed ++ base`.
    fv: Vec<u64>,
    /// The target copy's values (base with the assigned order bits).
    value: Vec<u64>,
    known: Vec<u64>,
    all_known: Vec<u64>,
    assign: Vec<u8>,
    trail: Vec<u32>,
    qhead: usize,
    nfalse: Vec<u32>,
    /// True members per at-most-one group (processed literals only).
    amo_true: Vec<u32>,
    /// Temporary clauses of this call (counter scheme, like long static clauses).
    tstart: Vec<u32>,
    tlits: Vec<u32>,
    tnfalse: Vec<u32>,
    tocc: Vec<Vec<u32>>,
    tdirty: Vec<u32>,
    root_units: Vec<u32>,
    sat: Vec<bool>,
    sat_trail: Vec<u32>,
    decisions: Vec<Decision>,
    open: Vec<u32>,
    scratch: Vec<u8>,
    /// When set, a search gives up (returning `false`, as when stopped early, and
    /// setting `interrupted`) once this instant has passed; checked every few thousand
    /// decisions, so a search without solutions cannot run past a time limit.
    pub stop_at: Option<std::time::Instant>,
    /// Whether the last search gave up because of `stop_at`.
    pub interrupted: bool,
    steps: u32,
}

/// Clauses with fixed literals, each indexed under one of them ([`Keyed`]).
struct KeyedClauses {
    /// (key slot literal, keyed clause id).
    key_pairs: Vec<(u32, u32)>,
    keyed: Vec<Keyed>,
    keyed_free: Vec<u32>,
    keyed_fixed: Vec<u32>,
    masks: Vec<u64>,
}

impl KeyedClauses {
    /// Keys the clauses `(free literals, fixed literals)` of `pending` on `words`-word
    /// states; clauses with more than `small_fixed` other fixed literals test them by
    /// word masks.
    fn new(pending: &split::Constraints, words: usize, small_fixed: usize) -> KeyedClauses {
        // Key of a keyed clause: a negative fixed literal if any (usually true, so the
        // clause is rarely visited), and among those the one in the fewest keyed
        // clauses. A literal guarding few clauses is specific (a skill's frame axioms
        // carry its own `!m` and a shared `!o` of some object's location; `!m` is true
        // in every state but the ones running that skill, `!o` fails wherever the
        // object is), so keying on it visits the clause least often.
        let mut uses = vec![0u32; words * 256];
        for (_, fixed) in pending.iter() {
            for &l in fixed {
                uses[l as usize] += 1;
            }
        }
        let mut out = KeyedClauses {
            key_pairs: Vec::new(),
            keyed: Vec::new(),
            keyed_free: Vec::new(),
            keyed_fixed: Vec::new(),
            masks: Vec::new(),
        };
        let mut fixed = Vec::new();
        for (free, all_fixed) in pending.iter() {
            fixed.clear();
            fixed.extend_from_slice(all_fixed);
            let ki = (0..fixed.len())
                .filter(|&i| fixed[i] & 1 == 1)
                .min_by_key(|&i| (uses[fixed[i] as usize], i))
                .unwrap_or(0);
            let key = fixed.swap_remove(ki);
            out.key_pairs.push((key, out.keyed.len() as u32));
            out.push(free, &fixed, words, small_fixed);
        }
        out
    }

    /// Stores one clause (its key already taken out of `fixed`).
    fn push(&mut self, free: &[u32], fixed: &[u32], words: usize, small_fixed: usize) {
        let fs = self.keyed_free.len() as u32;
        self.keyed_free.extend_from_slice(free);
        let free_r = (fs, self.keyed_free.len() as u32);
        let x = self.keyed_fixed.len() as u32;
        if fixed.len() > small_fixed {
            let w2 = 2 * words;
            let m = (self.masks.len() / (2 * w2)) as u32;
            let base = self.masks.len();
            self.masks.resize(base + 2 * w2, 0);
            for &l in fixed {
                let slot = (l >> 1) as usize;
                let at = base + if l & 1 == 1 { w2 } else { 0 } + slot / 64;
                self.masks[at] |= 1u64 << (slot % 64);
            }
            self.keyed.push(Keyed {
                free: free_r,
                fixed: (x, x),
                mask: Some(m),
            });
        } else {
            self.keyed_fixed.extend_from_slice(fixed);
            self.keyed.push(Keyed {
                free: free_r,
                fixed: (x, self.keyed_fixed.len() as u32),
                mask: None,
            });
        }
    }
}

/// Builds a CSR from (key, value) pairs with keys below `n`.
fn csr(n: usize, mut pairs: Vec<(u32, u32)>) -> (Vec<u32>, Vec<u32>) {
    pairs.sort_unstable();
    let mut start = vec![0u32; n + 1];
    for &(k, _) in &pairs {
        start[k as usize + 1] += 1;
    }
    for i in 0..n {
        start[i + 1] += start[i];
    }
    (start, pairs.into_iter().map(|(_, v)| v).collect())
}

/// The index range of row `i` of a CSR with row starts `start`.
#[inline]
fn span(start: &[u32], i: usize) -> std::ops::Range<usize> {
    start[i] as usize..start[i + 1] as usize
}

impl FastEnumerator {
    /// Prepares the conjunction of `conjuncts` for enumeration of the next-state values of
    /// the variables `order` (distinct), the current state and the next values of the
    /// other variables being given per call. `words` is the packed state width and
    /// `n_vars` the number of variables.
    pub fn new(
        arena: &FormulaArena,
        conjuncts: &[NodeId],
        order: Vec<VarId>,
        words: usize,
        n_vars: usize,
    ) -> FastEnumerator {
        Self::build(
            arena,
            conjuncts,
            order,
            words,
            n_vars,
            Tuning {
                small_fixed: SMALL_FIXED,
                use_cnf: true,
                min_amo: MIN_AMO,
            },
        )
    }

    /// [`FastEnumerator::new`] with explicit tuning (tests force the rarer paths).
    fn build(
        arena: &FormulaArena,
        conjuncts: &[NodeId],
        order: Vec<VarId>,
        words: usize,
        n_vars: usize,
        tuning: Tuning,
    ) -> FastEnumerator {
        let off = (words * 64) as u32;
        let n_free = order.len();
        let mut position = vec![u32::MAX; (words * 64).max(n_vars)];
        for (i, v) in order.iter().enumerate() {
            debug_assert_eq!(position[v.index()], u32::MAX, "order repeats a variable");
            position[v.index()] = i as u32;
        }
        let slot_of = |var: VarId, primed: bool| -> u32 {
            if primed {
                off + var.0
            } else {
                var.0
            }
        };

        // Split at top-level conjunctions: parts convert (or fail) independently.
        let mut parts: Vec<(NodeId, bool)> = Vec::new();
        let mut stack: Vec<(NodeId, bool)> = conjuncts.iter().rev().map(|&c| (c, true)).collect();
        let mut always_false = false;
        while let Some((n, pol)) = stack.pop() {
            match arena.node(n) {
                Node::Const(b) => always_false |= *b != pol,
                Node::Not(a) => stack.push((*a, !pol)),
                Node::And(cs) if pol => stack.extend(cs.iter().rev().map(|&c| (c, true))),
                Node::Or(cs) if !pol => stack.extend(cs.iter().rev().map(|&c| (c, false))),
                Node::Implies(a, b) if !pol => {
                    stack.push((*b, false));
                    stack.push((*a, true));
                }
                _ => parts.push((n, pol)),
            }
        }

        let mut conv = cnf::Converter::new(arena, slot_of);
        // Every part is converted first, so that clauses repeated across parts are
        // recognised by reference while all the parts' clauses are alive.
        let converted: Vec<Option<cnf::Cnf>> = parts
            .iter()
            .map(|&(n, pol)| tuning.use_cnf.then(|| conv.convert(n, pol)).flatten())
            .collect();
        let mut seen: HashSet<&[u32]> =
            HashSet::with_capacity(converted.iter().flatten().map(|c| c.len()).sum());
        let mut units = Vec::new();
        let mut binaries: Vec<(u32, u32)> = Vec::new();
        let mut long_start = vec![0u32];
        let mut long_lits = Vec::new();
        let mut occ_pairs = Vec::new();
        // Clauses with fixed literals: (free literals, fixed literals).
        let mut pending_keyed = split::Constraints::default();
        let mut general = Vec::new();
        let mut gen_pairs = Vec::new();
        // Every constraint's free positions and the fixed slots it reads (components).
        let mut constraints = split::Constraints::default();
        let free_lit = |l: u32| -> Option<u32> {
            let slot = l >> 1;
            if slot < off {
                return None;
            }
            let p = *position.get((slot - off) as usize)?;
            (p != u32::MAX).then_some(p * 2 + (l & 1))
        };

        let (mut free, mut fixed) = (Vec::new(), Vec::new());
        for (&(n, pol), converted) in parts.iter().zip(&converted) {
            let Some(clauses) = converted else {
                let gi = general.len() as u32;
                general.push(General {
                    program: Program::compile(arena, n),
                    negated: !pol,
                });
                let (mut watched, mut reads) = (Vec::new(), Vec::new());
                for (v, primed) in arena.support(n) {
                    match position.get(v.index()).copied() {
                        Some(p) if primed && p != u32::MAX => watched.push(p),
                        _ => reads.push(slot_of(v, primed)),
                    }
                }
                watched.sort_unstable();
                watched.dedup();
                gen_pairs.extend(watched.iter().map(|&p| (p, gi)));
                constraints.push(watched, reads);
                continue;
            };
            for c in clauses.iter() {
                if !seen.insert(c.as_slice()) {
                    continue;
                }
                free.clear();
                fixed.clear();
                for &l in c {
                    match free_lit(l) {
                        Some(f) => free.push(f),
                        None => fixed.push(l),
                    }
                }
                constraints.push(free.iter().map(|&l| l >> 1), fixed.iter().map(|&l| l >> 1));
                if !fixed.is_empty() {
                    pending_keyed.push(free.iter().copied(), fixed.iter().copied());
                    continue;
                }
                match free.len() {
                    0 => always_false = true,
                    1 => units.push(free[0]),
                    2 => {
                        // (a | b): a false forces b, b false forces a.
                        binaries.push((free[0], free[1]));
                    }
                    _ => {
                        let id = (long_start.len() - 1) as u32;
                        for &l in &free {
                            occ_pairs.push((l, id));
                        }
                        long_lits.extend_from_slice(&free);
                        long_start.push(long_lits.len() as u32);
                    }
                }
            }
        }
        let KeyedClauses {
            mut key_pairs,
            keyed,
            keyed_free,
            keyed_fixed,
            masks,
        } = KeyedClauses::new(&pending_keyed, words, tuning.small_fixed);
        units.sort_unstable();
        units.dedup();

        // Group keyed clauses by key slot.
        key_pairs.sort_unstable();
        let mut key_slots: Vec<KeySlot> = Vec::new();
        let mut key_list = Vec::with_capacity(key_pairs.len());
        let mut i = 0;
        while i < key_pairs.len() {
            let slot = key_pairs[i].0 >> 1;
            let mut ks = KeySlot {
                slot,
                when_false: (0, 0),
                when_true: (0, 0),
            };
            for neg in [0u32, 1] {
                let s = key_list.len() as u32;
                while i < key_pairs.len() && key_pairs[i].0 == slot * 2 + neg {
                    key_list.push(key_pairs[i].1);
                    i += 1;
                }
                let r = (s, key_list.len() as u32);
                if neg == 0 {
                    ks.when_false = r;
                } else {
                    ks.when_true = r;
                }
            }
            key_slots.push(ks);
        }

        let (amo, binaries) = at_most_one_groups(n_free, binaries, tuning.min_amo);
        let mut bin_pairs = Vec::with_capacity(2 * binaries.len());
        for (a, b) in binaries {
            // (a | b): a false forces b, b false forces a.
            bin_pairs.push((a ^ 1, b));
            bin_pairs.push((b ^ 1, a));
        }
        let (bin_start, bin) = csr(2 * n_free, bin_pairs);
        let (occ_start, occ) = csr(2 * n_free, occ_pairs);
        let (gen_start, gen_watch) = csr(n_free, gen_pairs);
        let silent = (0..n_free)
            .map(|p| {
                amo[p] != u32::MAX
                    && span(&bin_start, 2 * p + 1).is_empty()
                    && span(&occ_start, 2 * p).is_empty()
                    && span(&gen_start, p).is_empty()
            })
            .collect();
        let amo_groups = amo
            .iter()
            .filter(|&&g| g != u32::MAX)
            .map(|&g| g as usize + 1)
            .max()
            .unwrap_or(0);
        let order_vars: Vec<u32> = order.iter().map(|v| v.0).collect();
        let split = split::Split::new(words, &order_vars, &constraints);
        FastEnumerator {
            order,
            words,
            always_false,
            amo,
            units,
            bin_start,
            bin,
            long_start,
            long_lits,
            occ_start,
            occ,
            key_slots,
            key_list,
            keyed,
            keyed_free,
            keyed_fixed,
            masks,
            general,
            gen_start,
            gen_watch,
            split,
            silent,
            amo_groups,
        }
    }

    /// Number of independent components of the free variables (see [`SplitCache`]).
    pub fn components(&self) -> usize {
        self.split.components()
    }

    /// The variables assigned, in order.
    pub fn order(&self) -> &[VarId] {
        &self.order
    }

    /// Sizes of the compiled conjunction, for diagnostics.
    pub fn stats(&self) -> FastStats {
        FastStats {
            static_units: self.units.len(),
            binary: self.bin.len() / 2,
            long: self.long_start.len() - 1,
            keyed: self.keyed.len(),
            general: self.general.len(),
            amo_groups: self.amo_groups,
        }
    }

    /// Calls `f` with the next-state packed values for every assignment of the order
    /// variables that satisfies all conjuncts, each once (in no particular order).
    /// `fixed` is the current state; `base` gives the next values of the variables
    /// outside the order. `f` returns `false` to stop early; the result is `false` when
    /// stopped early.
    pub fn for_each(
        &self,
        fixed: &[u64],
        base: &[u64],
        ws: &mut FastWorkspace,
        f: &mut dyn FnMut(&[u64]) -> bool,
    ) -> bool {
        ws.interrupted = false;
        if self.always_false {
            return true;
        }
        if !self.setup(fixed, base, ws) {
            return true;
        }
        // Positions still open after the root propagation: the root is never undone, so
        // the search walks only these (skill games force most variables at the root).
        ws.open.clear();
        ws.open
            .extend((0..self.order.len() as u32).filter(|&p| ws.assign[p as usize] == UNASSIGNED));
        let n = ws.open.len();
        let mut i = 0usize;
        loop {
            while i < n
                && (ws.assign[ws.open[i] as usize] != UNASSIGNED || self.skip(ws, ws.open[i]))
            {
                i += 1;
            }
            // The clock is looked at every 4096 steps, solutions counted as steps: a
            // search whose work is mostly flips after solutions makes few decisions.
            ws.steps = ws.steps.wrapping_add(1);
            if ws.steps.is_multiple_of(4096) && ws.stop_at.is_some_and(|t| Instant::now() >= t) {
                ws.interrupted = true;
                return false;
            }
            if i == n {
                if !f(&ws.value[..self.words]) {
                    return false;
                }
                match self.backtrack(fixed, ws) {
                    Some(p) => i = p,
                    None => return true,
                }
            } else {
                ws.decisions.push(Decision {
                    trail_mark: ws.trail.len() as u32,
                    sat_mark: ws.sat_trail.len() as u32,
                    pos: ws.open[i],
                    idx: i as u32,
                    flipped: false,
                });
                self.assign(ws, ws.open[i] * 2 + 1);
                if !self.propagate(fixed, ws) {
                    match self.backtrack(fixed, ws) {
                        Some(p) => i = p,
                        None => return true,
                    }
                }
            }
        }
    }

    /// Whether making position `p` false has no consequence in this call: silent, and
    /// no temporary clause has `p` positive.
    #[inline]
    fn quiet_false(&self, ws: &FastWorkspace, p: u32) -> bool {
        let p = p as usize;
        self.silent[p] && ws.tocc.get(2 * p).is_none_or(|t| t.is_empty())
    }

    /// Whether open position `p` is left unassigned: silent, another member of its
    /// group is true, and no temporary clause of this call has `p` positive.
    #[inline]
    fn skip(&self, ws: &FastWorkspace, p: u32) -> bool {
        let p = p as usize;
        self.silent[p]
            && ws.amo_true[self.amo[p] as usize] > 0
            && ws.tocc.get(2 * p).is_none_or(|t| t.is_empty())
    }

    /// Resets the workspace for one call, reduces the keyed clauses and propagates the
    /// root units. `false` when the call has no solution.
    fn setup(&self, fixed: &[u64], base: &[u64], ws: &mut FastWorkspace) -> bool {
        let w = self.words;
        let n = self.order.len();
        ws.fv.clear();
        ws.fv
            .extend(fixed.iter().copied().chain(std::iter::repeat(0)).take(w));
        ws.fv
            .extend(base.iter().copied().chain(std::iter::repeat(0)).take(w));
        let om = self.split.order_mask();
        ws.value.clear();
        ws.value
            .extend(ws.fv[w..].iter().zip(om).map(|(v, m)| v & !m));
        ws.known.clear();
        ws.known.extend(om.iter().map(|m| !m));
        ws.all_known.clear();
        ws.all_known.resize(w, u64::MAX);
        ws.assign.clear();
        ws.assign.resize(n, UNASSIGNED);
        ws.trail.clear();
        ws.qhead = 0;
        ws.nfalse.clear();
        ws.nfalse.resize(self.long_start.len() - 1, 0);
        ws.amo_true.clear();
        ws.amo_true.resize(self.amo_groups, 0);
        ws.tstart.clear();
        ws.tstart.push(0);
        ws.tlits.clear();
        ws.tnfalse.clear();
        if ws.tocc.len() < 2 * n {
            ws.tocc.resize(2 * n, Vec::new());
        }
        for l in ws.tdirty.drain(..) {
            if let Some(v) = ws.tocc.get_mut(l as usize) {
                v.clear();
            }
        }
        ws.sat.clear();
        ws.sat.resize(self.general.len(), false);
        ws.sat_trail.clear();
        ws.decisions.clear();
        ws.root_units.clear();
        ws.root_units.extend_from_slice(&self.units);

        // Keyed clauses whose key literal is false under the fixed values.
        let fv = &ws.fv;
        let lit_true = |l: u32| get_bit(fv, (l >> 1) as usize) != (l & 1 == 1);
        for ks in &self.key_slots {
            let r = if get_bit(fv, ks.slot as usize) {
                ks.when_true
            } else {
                ks.when_false
            };
            'clause: for &ci in &self.key_list[r.0 as usize..r.1 as usize] {
                let k = &self.keyed[ci as usize];
                if let Some(m) = k.mask {
                    let w2 = 2 * w;
                    let pos = &self.masks[m as usize * 2 * w2..][..w2];
                    let neg = &self.masks[m as usize * 2 * w2 + w2..][..w2];
                    for i in 0..w2 {
                        if (fv[i] & pos[i]) | (!fv[i] & neg[i]) != 0 {
                            continue 'clause;
                        }
                    }
                } else if self.keyed_fixed[k.fixed.0 as usize..k.fixed.1 as usize]
                    .iter()
                    .any(|&l| lit_true(l))
                {
                    continue;
                }
                let free = &self.keyed_free[k.free.0 as usize..k.free.1 as usize];
                match free.len() {
                    0 => return false,
                    1 => ws.root_units.push(free[0]),
                    _ => {
                        let id = ws.tnfalse.len() as u32;
                        ws.tlits.extend_from_slice(free);
                        ws.tstart.push(ws.tlits.len() as u32);
                        ws.tnfalse.push(0);
                        for &l in free {
                            let list = &mut ws.tocc[l as usize];
                            if list.is_empty() {
                                ws.tdirty.push(l);
                            }
                            list.push(id);
                        }
                    }
                }
            }
        }

        // General parts already decided by the fixed values.
        for (gi, g) in self.general.iter().enumerate() {
            match self.eval(g, fixed, ws) {
                Tri::False => return false,
                Tri::True => ws.sat[gi] = true,
                Tri::Unknown => {}
            }
        }

        for i in 0..ws.root_units.len() {
            let l = ws.root_units[i];
            match self.lit_value(ws, l) {
                UNASSIGNED if l & 1 == 1 && self.quiet_false(ws, l >> 1) => {
                    // Nothing follows from this position being false: set it without the
                    // trail (the root is never undone) and without propagation.
                    let p = (l >> 1) as usize;
                    ws.assign[p] = FALSE;
                    let v = self.order[p].index();
                    set_bit(&mut ws.known, v, true);
                }
                UNASSIGNED => self.assign(ws, l),
                TRUE => {}
                _ => return false,
            }
        }
        self.propagate(fixed, ws)
    }

    /// The value of free literal `l`: `UNASSIGNED`, `TRUE` or `FALSE`.
    #[inline]
    fn lit_value(&self, ws: &FastWorkspace, l: u32) -> u8 {
        match ws.assign[(l >> 1) as usize] {
            UNASSIGNED => UNASSIGNED,
            a => {
                if (a == TRUE) != (l & 1 == 1) {
                    TRUE
                } else {
                    FALSE
                }
            }
        }
    }

    /// Makes free literal `l` true (its variable must be unassigned).
    #[inline]
    fn assign(&self, ws: &mut FastWorkspace, l: u32) {
        let p = (l >> 1) as usize;
        let val = l & 1 == 0;
        ws.assign[p] = if val { TRUE } else { FALSE };
        let v = self.order[p].index();
        set_bit(&mut ws.known, v, true);
        set_bit(&mut ws.value, v, val);
        ws.trail.push(l);
    }

    fn eval(&self, g: &General, fixed: &[u64], ws: &mut FastWorkspace) -> Tri {
        let cur = Partial {
            value: fixed,
            known: &ws.all_known,
        };
        let next = Partial {
            value: &ws.value,
            known: &ws.known,
        };
        match g.program.eval3(cur, next, &mut ws.scratch) {
            Tri::True if g.negated => Tri::False,
            Tri::False if g.negated => Tri::True,
            t => t,
        }
    }

    /// Unit propagation of the trail from `qhead`. `false` on a conflict.
    fn propagate(&self, fixed: &[u64], ws: &mut FastWorkspace) -> bool {
        #[cfg(test)]
        let binary = !mutation::on();
        #[cfg(not(test))]
        let binary = true;
        while ws.qhead < ws.trail.len() {
            let l = ws.trail[ws.qhead];
            let nl = (l ^ 1) as usize;
            let mut ok = true;
            // Counters first, for the whole occurrence lists, so that undo (which
            // decrements for every processed literal) stays exact even on a conflict.
            for i in span(&self.occ_start, nl) {
                let c = self.occ[i] as usize;
                ws.nfalse[c] += 1;
                let r = self.long_start[c] as usize..self.long_start[c + 1] as usize;
                if ok && ws.nfalse[c] as usize + 1 >= r.len() {
                    ok = self.unit_check(ws, r, true);
                }
            }
            let tl = std::mem::take(&mut ws.tocc[nl]);
            for &c in &tl {
                let c = c as usize;
                ws.tnfalse[c] += 1;
                let r = ws.tstart[c] as usize..ws.tstart[c + 1] as usize;
                if ok && ws.tnfalse[c] as usize + 1 >= r.len() {
                    ok = self.unit_check(ws, r, false);
                }
            }
            ws.tocc[nl] = tl;
            if l & 1 == 0 {
                let g = self.amo[(l >> 1) as usize];
                if g != u32::MAX {
                    ws.amo_true[g as usize] += 1;
                    ok &= ws.amo_true[g as usize] == 1;
                }
            }
            ws.qhead += 1;
            if !ok {
                return false;
            }
            for i in span(&self.bin_start, l as usize).filter(|_| binary) {
                let b = self.bin[i];
                match self.lit_value(ws, b) {
                    UNASSIGNED => self.assign(ws, b),
                    TRUE => {}
                    _ => return false,
                }
            }
            let p = (l >> 1) as usize;
            for i in span(&self.gen_start, p) {
                let gi = self.gen_watch[i] as usize;
                if ws.sat[gi] {
                    continue;
                }
                match self.eval(&self.general[gi], fixed, ws) {
                    Tri::False => return false,
                    Tri::True => {
                        ws.sat[gi] = true;
                        ws.sat_trail.push(gi as u32);
                    }
                    Tri::Unknown => {}
                }
            }
        }
        true
    }

    /// A clause with at most one literal not yet known false: satisfied, unit (assign
    /// it) or conflicting (`false`).
    fn unit_check(
        &self,
        ws: &mut FastWorkspace,
        r: std::ops::Range<usize>,
        is_static: bool,
    ) -> bool {
        let mut open = None;
        for i in r {
            let l = if is_static {
                self.long_lits[i]
            } else {
                ws.tlits[i]
            };
            match self.lit_value(ws, l) {
                TRUE => return true,
                UNASSIGNED => open = Some(l),
                _ => {}
            }
        }
        match open {
            Some(l) => {
                self.assign(ws, l);
                true
            }
            None => false,
        }
    }

    /// Undoes the trail down to `mark`.
    fn undo(&self, ws: &mut FastWorkspace, mark: usize) {
        while ws.trail.len() > mark {
            let i = ws.trail.len() - 1;
            let l = ws.trail[i];
            if i < ws.qhead {
                let nl = (l ^ 1) as usize;
                for j in span(&self.occ_start, nl) {
                    ws.nfalse[self.occ[j] as usize] -= 1;
                }
                for &c in &ws.tocc[nl] {
                    ws.tnfalse[c as usize] -= 1;
                }
                if l & 1 == 0 {
                    let g = self.amo[(l >> 1) as usize];
                    if g != u32::MAX {
                        ws.amo_true[g as usize] -= 1;
                    }
                }
            }
            let p = (l >> 1) as usize;
            ws.assign[p] = UNASSIGNED;
            let v = self.order[p].index();
            set_bit(&mut ws.known, v, false);
            set_bit(&mut ws.value, v, false);
            ws.trail.pop();
        }
        ws.qhead = ws.qhead.min(mark);
    }

    /// Backtracks to the latest decision still on its false branch and takes the true
    /// branch; returns the index in the open positions to continue from, or `None` when the search is over.
    fn backtrack(&self, fixed: &[u64], ws: &mut FastWorkspace) -> Option<usize> {
        loop {
            let d = ws.decisions.pop()?;
            self.undo(ws, d.trail_mark as usize);
            while ws.sat_trail.len() > d.sat_mark as usize {
                if let Some(g) = ws.sat_trail.pop() {
                    ws.sat[g as usize] = false;
                }
            }
            if d.flipped {
                continue;
            }
            ws.decisions.push(Decision { flipped: true, ..d });
            self.assign(ws, d.pos * 2);
            if self.propagate(fixed, ws) {
                return Some(d.idx as usize);
            }
        }
    }
}

/// Sizes of a [`FastEnumerator`]'s compiled conjunction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FastStats {
    /// Unit clauses over free variables only.
    pub static_units: usize,
    /// Binary clauses over free variables only.
    pub binary: usize,
    /// Longer clauses over free variables only.
    pub long: usize,
    /// Clauses that also mention fixed slots.
    pub keyed: usize,
    /// Conjunct parts evaluated three-valued (CNF too large).
    pub general: usize,
    /// At-most-one groups found among the binary clauses.
    pub amo_groups: usize,
}

/// Finds cliques of at least `min` variables in the graph of clauses `!a | !b` (free
/// literals), greedily, each variable in at most one clique. Returns the group of each
/// position and the binary clauses not covered by a group.
fn at_most_one_groups(
    n: usize,
    binaries: Vec<(u32, u32)>,
    min: usize,
) -> (Vec<u32>, Vec<(u32, u32)>) {
    let mut group = vec![u32::MAX; n];
    let edge = |a: u32, b: u32| (a.min(b), a.max(b));
    let mut edges: HashSet<(u32, u32)> = HashSet::new();
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n];
    for &(a, b) in &binaries {
        if a & 1 == 1 && b & 1 == 1 && edges.insert(edge(a >> 1, b >> 1)) {
            adj[(a >> 1) as usize].push(b >> 1);
            adj[(b >> 1) as usize].push(a >> 1);
        }
    }
    if min < 2 || edges.is_empty() {
        return (group, binaries);
    }
    let mut by_degree: Vec<u32> = (0..n as u32)
        .filter(|&v| adj[v as usize].len() + 1 >= min)
        .collect();
    by_degree.sort_by_key(|&v| std::cmp::Reverse(adj[v as usize].len()));
    let mut n_groups = 0u32;
    for &v in &by_degree {
        if group[v as usize] != u32::MAX {
            continue;
        }
        let mut cands: Vec<u32> = adj[v as usize]
            .iter()
            .copied()
            .filter(|&c| group[c as usize] == u32::MAX)
            .collect();
        cands.sort_by_key(|&c| std::cmp::Reverse(adj[c as usize].len()));
        let mut clique = vec![v];
        for c in cands {
            if clique.iter().all(|&m| edges.contains(&edge(m, c))) {
                clique.push(c);
            }
        }
        if clique.len() >= min {
            for &m in &clique {
                group[m as usize] = n_groups;
            }
            n_groups += 1;
        }
    }
    let rest = binaries
        .into_iter()
        .filter(|&(a, b)| {
            let (ga, gb) = (group[(a >> 1) as usize], group[(b >> 1) as usize]);
            !(a & 1 == 1 && b & 1 == 1 && ga != u32::MAX && ga == gb)
        })
        .collect();
    (group, rest)
}
