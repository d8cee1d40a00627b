//! The SAT-guided search: every minimal repair of at most n candidates, found with an
//! incremental SAT solver (varisat) over one boolean per candidate that learns a cut
//! from every failed try.
//!
//! Soundness rests on monotonicity: a new skill only adds choices for the system (and
//! starts inactive), so a set of candidates that fails fails with every subset, and a
//! set that works works with every superset. The clauses:
//! * at most n candidates (a sequential counter);
//! * with Algorithm 1's restriction, at least one candidate built from A_n.o.t.;
//! * after a failed try S, the cut: some candidate outside S that the system could
//!   pick at a choice node the environment's counter-strategy against S visits (see
//!   [`super::game`]). If a set T avoided the cut, the counter-strategy would meet
//!   exactly the replies it met against S at every node it visits, so it would still
//!   win against S ∪ T, and by monotonicity against T. An empty cut is the empty
//!   clause;
//! * after a working try, shrunk to a minimal working subset M: not all of M (every
//!   superset of M works and is not minimal).
//!
//! Candidates with the same effect form a class, and the class's *cover* (that effect
//! with the union of the class's preconditions) offers every choice any of them
//! offers. Tries with covers prune whole classes at once:
//! * before a set S is solved, its abstraction (each candidate replaced by its cover)
//!   is: if that fails, so does every set whose candidates have those effects, and its
//!   cut (which leaves out the covered candidates) says so;
//! * when S fails but its abstraction works, each candidate in turn is replaced by its
//!   cover: a failure rules out the others with any candidate of that class.
//!
//! A working minimal M also gives its *siblings* without solving them: a strategy for
//! M starts each candidate c only at some valuations; a candidate of c's class whose
//! precondition holds at all of them can replace c, since the strategy with one
//! renamed for the other still wins. Each sibling set is checked minimal (its subsets
//! fail by a learned cut, or by a solve) before it is reported.
//!
//! When the clauses become unsatisfiable, every set of at most n candidates either
//! contains a reported M or fails: the minimal repairs found are all there are.

use super::candidates::CandidateSpace;
use super::game::{Attempt, RepairGame, Uses};
use super::RepairError;
use crate::game::GameError;
use hashbrown::{HashMap, HashSet};
use varisat::{ExtendFormula, Lit, Solver};

/// What the search did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SatCounts {
    /// Games solved.
    pub solves: u64,
    /// Calls of the SAT solver.
    pub sat_calls: u64,
    /// Tries proposed by the bitset search over the same clauses (n ≤ 2), without a
    /// SAT call.
    pub proposals: u64,
    /// Cuts learned from failed tries.
    pub cuts: u64,
    /// Candidates in all cuts together (their average length is this over `cuts`).
    pub cut_candidates: u64,
    /// Minimal repairs found as siblings of another, without a search of their own.
    pub siblings: u64,
}

/// What the search tells its caller as it goes.
pub enum SatEvent<'a> {
    /// A minimal repair (sorted candidate indices).
    Found(&'a [usize]),
    /// A try is done; the counts so far.
    Tried(&'a SatCounts),
}

/// How a search ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SatEnd {
    /// The clauses are unsatisfiable: every minimal repair up to n was reported.
    Complete,
    /// A solve ran out of time (the error says where); the repairs reported are some
    /// of them.
    Stopped(GameError),
}

/// Sequential-counter encoding of "at most `n` of `xs`" (Sinz 2005): `s[i][j]` says
/// that at least j + 1 of the first i + 1 literals are true.
fn at_most(solver: &mut Solver<'_>, xs: &[Lit], n: usize) {
    if n == 0 {
        for &x in xs {
            solver.add_clause(&[!x]);
        }
        return;
    }
    if xs.len() <= n {
        return;
    }
    let s: Vec<Vec<Lit>> = (0..xs.len())
        .map(|_| (0..n).map(|_| solver.new_lit()).collect())
        .collect();
    for (i, &x) in xs.iter().enumerate() {
        solver.add_clause(&[!x, s[i][0]]);
        if i == 0 {
            for &sj in &s[0][1..] {
                solver.add_clause(&[!sj]);
            }
            continue;
        }
        for j in 0..n {
            solver.add_clause(&[!s[i - 1][j], s[i][j]]);
            if j > 0 {
                solver.add_clause(&[!x, !s[i - 1][j - 1], s[i][j]]);
            }
        }
        solver.add_clause(&[!x, !s[i - 1][n - 1]]);
    }
}

/// The members of `set` as a bitset over `m` candidates.
fn bitset(m: usize, set: &[usize]) -> Vec<u64> {
    let mut bits = vec![0u64; m.div_ceil(64)];
    for &c in set {
        bits[c / 64] |= 1 << (c % 64);
    }
    bits
}

/// The search over the candidates of `game`.
pub struct SatSearch<'g> {
    game: &'g RepairGame,
    space: &'g CandidateSpace,
    /// Per candidate, its class's cover (a candidate index of the game).
    cover: &'g [usize],
    solver: Solver<'static>,
    /// The boolean of each candidate.
    lits: Vec<Lit>,
    /// Whether the empty clause was learned.
    empty: bool,
    /// The cuts learned, as membership bitsets over the candidates: a set that misses
    /// one of them is known to fail without a solve.
    cut_sets: Vec<Vec<u64>>,
    /// Abstractions (sets of covers) known to work.
    abstractions: HashSet<Vec<usize>>,
    /// The minimal repairs reported.
    found: HashSet<Vec<usize>>,
    /// At most this many candidates per try.
    n: usize,
    /// The minimal repairs found of one candidate, and per candidate the others it
    /// forms one with (bitsets), for proposing tries of at most two candidates.
    found_single: Vec<u64>,
    found_pair: Vec<Vec<u64>>,
    /// Auxiliary literals standing for "one of these candidates" (see
    /// [`SatSearch::add_positive`]), by their sorted candidates.
    parts: HashMap<Vec<usize>, Lit>,
    /// Counts so far.
    pub counts: SatCounts,
}

/// Tries the inner steps can end with: a solve stopped, or the caller stopped.
enum Halt {
    Game(GameError),
    Caller(RepairError),
}

impl From<GameError> for Halt {
    fn from(e: GameError) -> Halt {
        Halt::Game(e)
    }
}

impl<'g> SatSearch<'g> {
    /// A search for repairs of at most `n` of the candidates of `space`, whose covers
    /// in `game` are `cover`; with `first`, each must contain one of them. `base` is the
    /// try with no candidate (its cut is learned at once).
    pub fn new(
        game: &'g RepairGame,
        space: &'g CandidateSpace,
        cover: &'g [usize],
        n: usize,
        first: Option<&[usize]>,
        base: &Attempt,
    ) -> Self {
        let m = space.len();
        let mut solver = Solver::new();
        let lits: Vec<Lit> = (0..m).map(|_| solver.new_lit()).collect();
        at_most(&mut solver, &lits, n);
        let mut search = SatSearch {
            game,
            space,
            cover,
            solver,
            lits,
            empty: false,
            cut_sets: Vec::new(),
            abstractions: HashSet::new(),
            found: HashSet::new(),
            n,
            found_single: vec![0; m.div_ceil(64)],
            found_pair: vec![Vec::new(); m],
            parts: HashMap::new(),
            counts: SatCounts::default(),
        };
        if let Some(first) = first {
            search.add_positive(first);
            search.cut_sets.push(bitset(m, first));
        }
        search.learn_cut(base);
        search
    }

    fn add(&mut self, clause: Vec<Lit>) {
        if clause.is_empty() {
            self.empty = true;
        }
        self.solver.add_clause(&clause);
    }

    /// Learns the cut of a failed try. Covers are not SAT variables: a set of
    /// candidates meets the cut exactly when it meets its candidates.
    fn learn_cut(&mut self, failed: &Attempt) {
        let m = self.lits.len();
        let cut: Vec<usize> = failed.cut.iter().copied().filter(|&c| c < m).collect();
        self.counts.cuts += 1;
        self.counts.cut_candidates += cut.len() as u64;
        self.cut_sets.push(bitset(m, &cut));
        self.add_positive(&cut);
    }

    /// Adds the clause "one of `cands`". Cuts have hundreds of candidates, and the SAT
    /// solver's watched-literal search over a long clause with most of its literals
    /// false costs time linear in the clause at every step; so the clause is split by
    /// precondition set (a cut holds or misses the candidates of one precondition set
    /// together, mostly) into parts, each an auxiliary literal that implies one of its
    /// candidates, and the clause is over the parts. Parts with the same candidates are
    /// one literal, shared by every cut that has them.
    fn add_positive(&mut self, cands: &[usize]) {
        let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
        for &c in cands {
            let p = self.space.candidates[c].precondition;
            match groups.iter_mut().find(|(q, _)| *q == p) {
                Some((_, g)) => g.push(c),
                None => groups.push((p, vec![c])),
            }
        }
        let mut clause = Vec::with_capacity(groups.len());
        for (_, mut g) in groups {
            g.sort_unstable();
            if g.len() == 1 {
                clause.push(self.lits[g[0]]);
                continue;
            }
            let lit = match self.parts.get(&g) {
                Some(&l) => l,
                None => {
                    let z = self.solver.new_lit();
                    let mut def: Vec<Lit> = vec![!z];
                    def.extend(g.iter().map(|&c| self.lits[c]));
                    self.solver.add_clause(&def);
                    self.parts.insert(g, z);
                    z
                }
            };
            clause.push(lit);
        }
        self.add(clause);
    }

    /// Whether a learned cut shows that `set` (candidates) fails: it misses one.
    fn known_to_fail(&self, set: &[usize]) -> bool {
        self.cut_sets
            .iter()
            .any(|bits| set.iter().all(|&c| bits[c / 64] >> (c % 64) & 1 == 0))
    }

    /// A try of at most two candidates that meets every cut and contains no repair
    /// found, by bitsets, or `None` when there is none (then the clauses are
    /// unsatisfiable: these are all of them for n ≤ 2). Every such pair meets the
    /// smallest cut, so its first candidate is taken from there, and the second must
    /// be in every cut the first misses.
    fn propose(&self) -> Option<Vec<usize>> {
        let m = self.lits.len();
        let words = m.div_ceil(64);
        let full = {
            let mut f = vec![u64::MAX; words];
            if !m.is_multiple_of(64) {
                f[words - 1] = (1u64 << (m % 64)) - 1;
            }
            f
        };
        let meet = |skip: Option<usize>| -> Vec<u64> {
            let mut out = full.clone();
            for cut in &self.cut_sets {
                if skip.is_some_and(|a| cut[a / 64] >> (a % 64) & 1 == 1) {
                    continue;
                }
                for (o, c) in out.iter_mut().zip(cut) {
                    *o &= c;
                }
            }
            for (o, f) in out.iter_mut().zip(&self.found_single) {
                *o &= !f;
            }
            out
        };
        let first_bit = |bits: &[u64]| {
            bits.iter()
                .enumerate()
                .find(|(_, &w)| w != 0)
                .map(|(i, &w)| i * 64 + w.trailing_zeros() as usize)
        };
        if self.n >= 1 {
            if let Some(a) = first_bit(&meet(None)) {
                return Some(vec![a]);
            }
        }
        if self.n < 2 {
            return None;
        }
        let smallest = self
            .cut_sets
            .iter()
            .min_by_key(|c| c.iter().map(|w| w.count_ones()).sum::<u32>())?;
        for a in (0..m).filter(|&a| smallest[a / 64] >> (a % 64) & 1 == 1) {
            if self.found_single[a / 64] >> (a % 64) & 1 == 1 {
                continue;
            }
            let mut others = meet(Some(a));
            others[a / 64] &= !(1 << (a % 64));
            for (o, f) in others.iter_mut().zip(&self.found_pair[a]) {
                *o &= !f;
            }
            if let Some(b) = first_bit(&others) {
                let mut pair = vec![a, b];
                pair.sort_unstable();
                return Some(pair);
            }
        }
        None
    }

    /// Clauses implied by the others that make the SAT solver's proof short once
    /// [`SatSearch::propose`] finds no try: for a candidate a of the smallest cut, "a
    /// implies one of the candidates in every cut a misses" (a try has at most two
    /// candidates, so the other one must meet those cuts). With the blocking clauses
    /// each such a then fails by propagation alone, and so does the smallest cut.
    fn add_pair_lemmas(&mut self) {
        let m = self.lits.len();
        let Some(smallest) = self
            .cut_sets
            .iter()
            .min_by_key(|c| c.iter().map(|w| w.count_ones()).sum::<u32>())
            .cloned()
        else {
            return;
        };
        for a in (0..m).filter(|&a| smallest[a / 64] >> (a % 64) & 1 == 1) {
            let mut others = vec![u64::MAX; m.div_ceil(64)];
            for cut in &self.cut_sets {
                if cut[a / 64] >> (a % 64) & 1 == 0 {
                    for (o, c) in others.iter_mut().zip(cut) {
                        *o &= c;
                    }
                }
            }
            let mut clause = vec![!self.lits[a]];
            clause.extend(
                (0..m)
                    .filter(|&b| b != a && others[b / 64] >> (b % 64) & 1 == 1)
                    .map(|b| self.lits[b]),
            );
            self.solver.add_clause(&clause);
        }
    }

    /// Calls the SAT solver.
    fn satisfiable(&mut self) -> Result<bool, RepairError> {
        self.counts.sat_calls += 1;
        self.solver
            .solve()
            .map_err(|e| RepairError::Sat(e.to_string()))
    }

    /// The next set of candidates to try, or `None` when the clauses are unsatisfiable.
    /// For at most two candidates per try, the bitset search proposes it; the SAT
    /// solver decides when that finds none (and always for more than two).
    fn next_try(&mut self) -> Result<Option<Vec<usize>>, RepairError> {
        if self.empty {
            return Ok(None);
        }
        if self.n <= 2 {
            if let Some(s) = self.propose() {
                self.counts.proposals += 1;
                return Ok(Some(s));
            }
            self.add_pair_lemmas();
        }
        if !self.satisfiable()? {
            return Ok(None);
        }
        let vars = self.lits.iter().map(|l| l.index() + 1).max().unwrap_or(0);
        let mut value = vec![false; vars];
        for l in self.solver.model().unwrap_or_default() {
            if let Some(v) = value.get_mut(l.index()) {
                *v = l.is_positive();
            }
        }
        Ok(Some(
            (0..self.lits.len())
                .filter(|&c| value[self.lits[c].index()])
                .collect(),
        ))
    }

    fn solve(&mut self, on: &[usize]) -> Result<Attempt, GameError> {
        self.counts.solves += 1;
        self.game.solve(on)
    }

    /// `set` with the candidates at positions `abstracted` replaced by their covers,
    /// sorted.
    fn abstracted(&self, set: &[usize], abstracted: &[usize]) -> Vec<usize> {
        let mut out: Vec<usize> = set
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                if abstracted.contains(&i) {
                    self.cover[c]
                } else {
                    c
                }
            })
            .collect();
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Whether the abstraction of `set` works; a failure teaches its cut.
    fn abstraction_works(&mut self, set: &[usize]) -> Result<bool, GameError> {
        let all: Vec<usize> = (0..set.len()).collect();
        let abs = self.abstracted(set, &all);
        if self.abstractions.contains(&abs) {
            return Ok(true);
        }
        let a = self.solve(&abs)?;
        if a.realizable {
            self.abstractions.insert(abs);
        } else {
            self.learn_cut(&a);
        }
        Ok(a.realizable)
    }

    /// After `set` failed (with a working abstraction): each candidate replaced by its
    /// cover in turn; every failure teaches its cut.
    fn refute_by_classes(&mut self, set: &[usize]) -> Result<(), GameError> {
        if set.len() < 2 {
            return Ok(());
        }
        for i in 0..set.len() {
            let mixed = self.abstracted(set, &[i]);
            let a = self.solve(&mixed)?;
            if !a.realizable {
                self.learn_cut(&a);
            }
        }
        Ok(())
    }

    /// Drops candidates of a working set one at a time while it still works; each
    /// failed drop teaches its cut. The result is minimal: a candidate kept was needed
    /// by a superset of what is left, so by monotonicity it is needed there too.
    fn shrink(&mut self, works: Vec<usize>) -> Result<Vec<usize>, GameError> {
        let mut keep = works;
        let mut i = 0;
        while i < keep.len() {
            let mut fewer = keep.clone();
            fewer.remove(i);
            // The empty set is the task without new skills: it fails.
            if fewer.is_empty() || self.known_to_fail(&fewer) {
                i += 1;
                continue;
            }
            let a = self.solve(&fewer)?;
            if a.realizable {
                keep = fewer;
            } else {
                self.learn_cut(&a);
                i += 1;
            }
        }
        Ok(keep)
    }

    /// Whether every proper subset of the working set `set` fails (known from a cut,
    /// or solved).
    fn is_minimal(&mut self, set: &[usize]) -> Result<bool, GameError> {
        for i in 0..set.len() {
            let mut fewer = set.to_vec();
            fewer.remove(i);
            if fewer.is_empty() || self.known_to_fail(&fewer) {
                continue;
            }
            let a = self.solve(&fewer)?;
            if a.realizable {
                return Ok(false);
            }
            self.learn_cut(&a);
        }
        Ok(true)
    }

    /// The sets that replace candidates of the minimal repair `minimal` by siblings
    /// (itself included), sorted.
    fn sibling_sets(
        &mut self,
        minimal: &[usize],
        known: Option<Uses>,
    ) -> Result<Vec<Vec<usize>>, GameError> {
        let uses = match known {
            Some(u) => u,
            None => {
                self.counts.solves += 1;
                match self.game.uses(minimal)? {
                    Some(u) => u,
                    None => return Ok(vec![minimal.to_vec()]),
                }
            }
        };
        let uses = self.fewest_uses(minimal, uses)?;
        let mut options: Vec<Vec<usize>> = Vec::new();
        for (i, &c) in minimal.iter().enumerate() {
            let effect = self.space.candidates[c].effect;
            let sib: Vec<usize> = self
                .space
                .class(effect)
                .into_iter()
                .filter(|&d| d == c || uses[i].iter().all(|w| self.space.applicable(d, w)))
                .collect();
            options.push(sib);
        }
        let mut out: Vec<Vec<usize>> = vec![Vec::new()];
        for opts in &options {
            let mut next = Vec::with_capacity(out.len() * opts.len());
            for partial in &out {
                for &d in opts {
                    if !partial.contains(&d) {
                        let mut p = partial.clone();
                        p.push(d);
                        next.push(p);
                    }
                }
            }
            out = next;
        }
        for s in &mut out {
            s.sort_unstable();
        }
        out.retain(|s| s.len() == minimal.len());
        out.sort();
        out.dedup();
        Ok(out)
    }

    /// Whether dropping valuation `k` from `uses` (the uses of candidate `c`) would make
    /// a candidate of c's class a sibling that is not one now: one whose precondition
    /// misses valuation k and holds at every other.
    fn drop_gains(&self, c: usize, uses: &[Vec<u64>], k: usize) -> bool {
        let space = self.space;
        space
            .class(space.candidates[c].effect)
            .into_iter()
            .filter(|&d| d != c && !space.applicable(d, &uses[k]))
            .any(|d| {
                uses.iter()
                    .enumerate()
                    .all(|(j, w)| j == k || space.applicable(d, w))
            })
    }

    /// Drops valuations from each candidate's uses while the task stays realizable
    /// with every candidate limited to its uses: fewer uses, more siblings. A drop
    /// that would add no sibling is not tried (a sibling it would have enabled only
    /// together with another drop is left to the search, which finds it as a repair
    /// of its own).
    fn fewest_uses(&mut self, set: &[usize], uses: Uses) -> Result<Uses, GameError> {
        let mut limits: Vec<Option<Vec<Vec<u64>>>> = uses.into_iter().map(Some).collect();
        for i in 0..limits.len() {
            let mut k = 0;
            while limits[i]
                .as_ref()
                .is_some_and(|u| k < u.len() && u.len() > 1)
            {
                if !limits[i]
                    .as_ref()
                    .is_some_and(|u| self.drop_gains(set[i], u, k))
                {
                    k += 1;
                    continue;
                }
                let mut fewer = limits.clone();
                if let Some(u) = fewer[i].as_mut() {
                    u.remove(k);
                }
                self.counts.solves += 1;
                if self.game.realizable_limited(set, &fewer)? {
                    limits = fewer;
                } else {
                    k += 1;
                }
            }
        }
        Ok(limits.into_iter().map(Option::unwrap_or_default).collect())
    }

    /// Reports a working minimal set and its minimal sibling sets (a sibling's own
    /// strategy is the renamed one, so it has no siblings beyond these).
    fn report(
        &mut self,
        minimal: Vec<usize>,
        uses: Option<Uses>,
        on: &mut dyn FnMut(SatEvent<'_>) -> Result<(), RepairError>,
    ) -> Result<(), Halt> {
        self.found_one(&minimal, on)?;
        for sib in self.sibling_sets(&minimal, uses)? {
            if self.found.contains(&sib) || !self.is_minimal(&sib)? {
                continue;
            }
            self.counts.siblings += 1;
            self.found_one(&sib, on)?;
        }
        Ok(())
    }

    /// Reports one minimal repair and blocks it.
    fn found_one(
        &mut self,
        set: &[usize],
        on: &mut dyn FnMut(SatEvent<'_>) -> Result<(), RepairError>,
    ) -> Result<(), Halt> {
        on(SatEvent::Found(set)).map_err(Halt::Caller)?;
        let clause: Vec<Lit> = set.iter().map(|&c| !self.lits[c]).collect();
        self.add(clause);
        self.found.insert(set.to_vec());
        match *set {
            [a] => self.found_single[a / 64] |= 1 << (a % 64),
            [a, b] => {
                let words = self.lits.len().div_ceil(64);
                for (x, y) in [(a, b), (b, a)] {
                    let row = &mut self.found_pair[x];
                    if row.is_empty() {
                        row.resize(words, 0);
                    }
                    row[y / 64] |= 1 << (y % 64);
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// One try of the set `s` the SAT solver chose.
    fn attempt(
        &mut self,
        s: Vec<usize>,
        on: &mut dyn FnMut(SatEvent<'_>) -> Result<(), RepairError>,
    ) -> Result<(), Halt> {
        if !self.abstraction_works(&s)? {
            return Ok(());
        }
        self.counts.solves += 1;
        let a = self.game.solve_with(&s, true)?;
        if a.realizable {
            let minimal = self.shrink(s.clone())?;
            // The try's own strategy gives the uses when nothing was dropped.
            let uses = if minimal == s { a.uses } else { None };
            self.report(minimal, uses, on)?;
        } else {
            self.learn_cut(&a);
            self.refute_by_classes(&s)?;
        }
        Ok(())
    }

    /// Runs to the end (or until a solve stops), telling `on` every minimal repair as
    /// soon as it is known and the counts after every try; an error from `on` stops
    /// the search.
    pub fn run(
        &mut self,
        on: &mut dyn FnMut(SatEvent<'_>) -> Result<(), RepairError>,
    ) -> Result<SatEnd, RepairError> {
        while let Some(s) = self.next_try()? {
            match self.attempt(s, on) {
                Ok(()) => {}
                Err(Halt::Game(e)) => return Ok(SatEnd::Stopped(e)),
                Err(Halt::Caller(e)) => return Err(e),
            }
            on(SatEvent::Tried(&self.counts))?;
        }
        Ok(SatEnd::Complete)
    }
}
