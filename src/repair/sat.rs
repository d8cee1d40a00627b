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
//!   pick at a choice node the environment's counter-strategy against S visits. If a
//!   set T avoided the cut, the counter-strategy would meet exactly the replies it met
//!   against S at every node it visits, so it would still win against S ∪ T, and by
//!   monotonicity against T. An empty cut is the empty clause;
//! * after a working try, shrunk to a minimal working subset M: not all of M (every
//!   superset of M works and is not minimal).
//!
//! When the clauses become unsatisfiable, every set of at most n candidates either
//! contains a reported M or fails: the minimal repairs found are all there are.

use super::game::{Attempt, RepairGame};
use super::RepairError;
use crate::game::GameError;
use varisat::{ExtendFormula, Lit, Solver};

/// What the search did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SatCounts {
    /// Games solved.
    pub solves: u64,
    /// Calls of the SAT solver.
    pub sat_calls: u64,
    /// Cuts learned from failed tries.
    pub cuts: u64,
    /// Candidates in all cuts together (their average length is this over `cuts`).
    pub cut_candidates: u64,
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

/// The search over the candidates of `game`.
pub struct SatSearch<'g> {
    game: &'g RepairGame,
    solver: Solver<'static>,
    /// The boolean of each candidate.
    lits: Vec<Lit>,
    /// Whether the empty clause was learned.
    empty: bool,
    /// Counts so far.
    pub counts: SatCounts,
}

impl<'g> SatSearch<'g> {
    /// A search for repairs of at most `n` of the `m` candidates; with `first`, each
    /// must contain one of them. `base` is the try with no candidate (its cut is
    /// learned at once).
    pub fn new(
        game: &'g RepairGame,
        m: usize,
        n: usize,
        first: Option<&[usize]>,
        base: &Attempt,
    ) -> Self {
        let mut solver = Solver::new();
        let lits: Vec<Lit> = (0..m).map(|_| solver.new_lit()).collect();
        at_most(&mut solver, &lits, n);
        let mut search = SatSearch {
            game,
            solver,
            lits,
            empty: false,
            counts: SatCounts::default(),
        };
        if let Some(first) = first {
            search.add(first.iter().map(|&c| search.lits[c]).collect());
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

    fn learn_cut(&mut self, failed: &Attempt) {
        self.counts.cuts += 1;
        self.counts.cut_candidates += failed.cut.len() as u64;
        self.add(failed.cut.iter().map(|&c| self.lits[c]).collect());
    }

    /// The next set of candidates to try, or `None` when the clauses are unsatisfiable.
    fn next_try(&mut self) -> Result<Option<Vec<usize>>, RepairError> {
        if self.empty {
            return Ok(None);
        }
        self.counts.sat_calls += 1;
        let sat = self
            .solver
            .solve()
            .map_err(|e| RepairError::Sat(e.to_string()))?;
        if !sat {
            return Ok(None);
        }
        let mut value = vec![false; self.solver_vars()];
        for l in self.solver.model().unwrap_or_default() {
            if let Some(v) = value.get_mut(l.index()) {
                *v = l.is_positive();
            }
        }
        Ok(Some(
            (0..self.lits.len())
                .filter(|&c| value.get(self.lits[c].index()).copied().unwrap_or(false))
                .collect(),
        ))
    }

    /// One more than the largest variable index of a candidate.
    fn solver_vars(&self) -> usize {
        self.lits.iter().map(|l| l.index() + 1).max().unwrap_or(0)
    }

    fn solve(&mut self, on: &[usize]) -> Result<Attempt, GameError> {
        self.counts.solves += 1;
        self.game.solve(on)
    }

    /// Drops candidates of a working set one at a time while it still works; each
    /// failed drop teaches its cut. The result is minimal: a candidate kept was needed
    /// by a superset of what is left, so by monotonicity it is needed there too.
    fn shrink(&mut self, works: Vec<usize>) -> Result<Vec<usize>, GameError> {
        let mut keep = works;
        let mut i = 0;
        while i < keep.len() {
            if keep.len() == 1 {
                // The empty set is the task without new skills: it fails.
                break;
            }
            let mut fewer = keep.clone();
            fewer.remove(i);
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

    /// Runs to the end (or until a solve stops), telling `on` every minimal repair as
    /// soon as it is known and the counts after every try; an error from `on` stops
    /// the search.
    pub fn run(
        &mut self,
        on: &mut dyn FnMut(SatEvent<'_>) -> Result<(), RepairError>,
    ) -> Result<SatEnd, RepairError> {
        while let Some(s) = self.next_try()? {
            let a = match self.solve(&s) {
                Ok(a) => a,
                Err(e) => return Ok(SatEnd::Stopped(e)),
            };
            if a.realizable {
                let minimal = match self.shrink(s) {
                    Ok(m) => m,
                    Err(e) => return Ok(SatEnd::Stopped(e)),
                };
                on(SatEvent::Found(&minimal))?;
                self.add(minimal.iter().map(|&c| !self.lits[c]).collect());
            } else {
                self.learn_cut(&a);
            }
            on(SatEvent::Tried(&self.counts))?;
        }
        Ok(SatEnd::Complete)
    }
}
