//! The starting variable order: candidate orders translated in growing probe stores,
//! the smallest transition relation winning. [`LayoutProbe`] keeps its progress
//! between calls, so that `--backend auto` can give it one time slice per round and
//! never redo a translation whose outcome is already known.

use super::{order, BddError, Game, Manager, Oxidd};
use crate::solution::Deadline;
use crate::spec::Spec;
use std::time::{Duration, Instant};

/// Node stores of the order probe, smallest first: every candidate order is translated
/// in the smallest, and those that outgrow it in the next, until one fits. A bad order
/// then costs about what the best one does (on the small Cinderella rungs the best
/// relation has 1.8 k nodes, and filling one store of 1 Mi nodes with a bad one cost
/// ten times the whole solve); the largest bounds the probe of a spec no order suits.
pub const PROBE_STORES: [usize; 4] = [1 << 14, 1 << 16, 1 << 18, 1 << 20];

/// Specs of at most this many variables are not probed: every order translates them
/// at once, and FORCE is taken.
pub const UNPROBED_VARS: usize = 16;

/// How the variables are laid out for one spec.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Position of each spec variable in the order.
    pub pos: Vec<usize>,
    /// Whether ρe joins the system's side of cox (`None`: decide after translating).
    pub joint: Option<bool>,
    /// Nodes of ρe ∧ ρs under the chosen order, when probed (`None`: not probed, or
    /// no candidate fitted the probe store).
    pub probed_nodes: Option<usize>,
}

/// What one [`LayoutProbe::run`] found.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The BDD backend looks able to handle the spec (at most [`UNPROBED_VARS`]
    /// variables, or a candidate's safety sections fit a probe store): solve from
    /// this layout.
    Tractable(Layout),
    /// Every candidate outgrew the largest probe store: the transition relations
    /// alone are too large for BDDs to pay (specs built from many skills).
    Intractable,
    /// The deadline passed first; a later run resumes where this one stopped.
    OutOfTime,
}

/// A resumable probe of the candidate orders system-first
/// ([`order::sys_first_order`]), related integers bit-interleaved
/// ([`order::interleaved_order`]), FORCE ([`order::force_order`]) and selectors first
/// ([`order::selectors_first_order`]) in the stores [`PROBE_STORES`]: of the
/// candidates that fit the smallest store any fits, the one with the smallest ρe ∧ ρs
/// wins (once one fits, the others get a store of twice its size: they must beat it,
/// and factory_13x3's losers filled 1 Mi nodes). On the families this picks
/// interleaved for moving obstacle and system-first for factory; on Cinderella,
/// selectors first.
///
/// Invariant: `pending[..next]` were translated at level `level` (each either fitted,
/// and `best` holds the smallest, or outgrew it and is in `outgrown`); a translation
/// cut by the deadline left `next` where it was, so it is tried again whole.
/// `LayoutProbe::default()` has nothing computed or translated yet.
#[derive(Default)]
pub struct LayoutProbe {
    /// The candidate orders (distinct), computed by the first run that probes: empty
    /// before it, so that a probe never run (auto's explicit first round answered)
    /// costs nothing.
    candidates: Vec<Vec<usize>>,
    /// Index into [`PROBE_STORES`] of the store being tried.
    level: usize,
    /// Candidates (indices) to translate at this level.
    pending: Vec<usize>,
    /// How many of `pending` are done.
    next: usize,
    /// Candidates that outgrew this level's store.
    outgrown: Vec<usize>,
    /// The smallest fit at this level: its nodes and candidate.
    best: Option<(usize, usize)>,
    /// How long the last translation cut by a deadline had run: a later run with no
    /// more time than this would be cut at the same point.
    cut_after: Option<Duration>,
}

impl LayoutProbe {
    /// How long the last translation cut by a deadline had run (`None`: none was).
    pub fn cut_after(&self) -> Option<Duration> {
        self.cut_after
    }

    /// Translates candidates until one level settles the verdict or `deadline`
    /// passes (then [`Verdict::OutOfTime`], unless a candidate already fits).
    pub fn run(&mut self, spec: &Spec, deadline: Option<Deadline>) -> Result<Verdict, BddError> {
        if spec.vocab.len() <= UNPROBED_VARS {
            return Ok(Verdict::Tractable(unprobed(spec)));
        }
        if self.candidates.is_empty() {
            self.candidates = candidate_orders(spec);
            self.pending = (0..self.candidates.len()).collect();
        }
        while self.level < PROBE_STORES.len() {
            if let Some(v) = self.run_level(spec, deadline)? {
                return Ok(v);
            }
            self.pending = std::mem::take(&mut self.outgrown);
            self.next = 0;
            self.level += 1;
        }
        Ok(Verdict::Intractable)
    }

    /// Translates this level's pending candidates: `Some` verdict when one fits or
    /// time runs out, `None` when all outgrew the store.
    fn run_level(
        &mut self,
        spec: &Spec,
        deadline: Option<Deadline>,
    ) -> Result<Option<Verdict>, BddError> {
        let store = PROBE_STORES[self.level];
        while let Some(&c) = self.pending.get(self.next) {
            // Once one fits, the others must beat it: twice its size (plus room for
            // the variables) bounds their store.
            let cap = self
                .best
                .map_or(store, |(size, _)| store.min(2 * size + (1 << 16)));
            let started = Instant::now();
            match probe_order(spec, &self.candidates[c], cap, deadline) {
                Ok(Some(size)) => {
                    if self.best.is_none_or(|(b, _)| size < b) {
                        self.best = Some((size, c));
                    }
                }
                Ok(None) => self.outgrown.push(c),
                // Out of time with a candidate in hand: take it.
                Err(BddError::TimeLimit { .. }) if self.best.is_some() => break,
                Err(BddError::TimeLimit { .. }) => {
                    self.cut_after = Some(started.elapsed());
                    return Ok(Some(Verdict::OutOfTime));
                }
                Err(e) => return Err(e),
            }
            self.next += 1;
        }
        Ok(self.best.map(|(size, c)| {
            Verdict::Tractable(Layout {
                pos: self.candidates[c].clone(),
                joint: None,
                probed_nodes: Some(size),
            })
        }))
    }
}

/// The candidate orders of `spec`, each once.
fn candidate_orders(spec: &Spec) -> Vec<Vec<usize>> {
    let mut candidates: Vec<Vec<usize>> = Vec::new();
    for pos in [
        order::sys_first_order(spec),
        order::interleaved_order(spec),
        order::force_order(spec),
    ] {
        if !candidates.contains(&pos) {
            candidates.push(pos);
        }
    }
    // Selectors first only where no other candidate has them on top already: in
    // factory the selectors are the system's variables, which system-first puts on
    // top, and the variant's relation is as large (46.4 k nodes against 46.5 k on
    // 9x3) while its translation costs the probe a few tenths of a second.
    if let Some(sel) = order::selectors_first_order(spec) {
        if !candidates.iter().any(|c| sel.same_top(c)) {
            candidates.push(sel.pos);
        }
    }
    candidates
}

/// The layout of a spec that is not probed, or whose probe found no fit: FORCE.
fn unprobed(spec: &Spec) -> Layout {
    Layout {
        pos: order::force_order(spec),
        joint: None,
        probed_nodes: None,
    }
}

/// Picks the starting variable order (sifting refines it during the solve, see
/// [`super::sift`]; a good start saves most of that work) with one [`LayoutProbe`]
/// run to the end or to `deadline` (then [`BddError::TimeLimit`]); FORCE when no
/// candidate fits the largest probe store.
pub fn choose_layout(spec: &Spec, deadline: Option<Deadline>) -> Result<Layout, BddError> {
    match LayoutProbe::default().run(spec, deadline)? {
        Verdict::Tractable(l) => Ok(l),
        Verdict::Intractable => Ok(unprobed(spec)),
        Verdict::OutOfTime => {
            super::check_deadline(deadline, "building the BDDs")?;
            // Only a passed deadline cuts a translation short.
            Ok(unprobed(spec))
        }
    }
}

/// The nodes of ρe ∧ ρs of `spec` under the order `pos`, translated in a store of
/// `cap` nodes; `None` when they outgrow it.
fn probe_order(
    spec: &Spec,
    pos: &[usize],
    cap: usize,
    deadline: Option<Deadline>,
) -> Result<Option<usize>, BddError> {
    let (n, n_env) = (spec.vocab.len(), spec.vocab.n_env());
    let m = match Oxidd::new(n, n_env, Some(pos.to_vec()), cap, 1) {
        Err(BddError::OutOfMemory) => return Ok(None),
        other => other?,
    };
    let joint =
        Game::new_until(&m, spec, deadline).and_then(|g| m.and(&g.env_safety, &g.sys_safety));
    match joint {
        Ok(j) => Ok(Some(m.nodes(&j))),
        Err(BddError::OutOfMemory) => Ok(None),
        Err(e) => Err(e),
    }
}
