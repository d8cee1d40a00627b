//! [`Manager`] on OxiDD: one shared node store with a shared apply cache, fused
//! and-exists, and garbage collection of unreferenced nodes. It uses OxiDD's BDDs with
//! complement edges (as CUDD, which Slugs uses): negation is free, and the
//! controllable predecessor negates twice per step. Variables are reordered by group
//! sifting ([`super::sift`]) as the node count grows, as CUDD does under Slugs.

use super::manager::{Manager, Quant};
use super::sift::{self, SiftReport};
use super::BddError;
use crate::solution::Deadline;
use oxidd::bcdd::{BCDDFunction as BDDFunction, BCDDManagerRef as BDDManagerRef};
use oxidd::util::num::F64;
use oxidd::util::SatCountCache;
use oxidd::{
    BooleanFunction, BooleanFunctionQuant, BooleanOperator, Function, FunctionSubst, Manager as _,
    ManagerRef, Subst, VarNo,
};
use std::cell::Cell;
use std::time::Instant;

/// An OxiDD BDD manager with the spec's interleaved layout.
pub struct Oxidd {
    /// Kept so the manager lives as long as this value.
    _mref: BDDManagerRef,
    /// The BDD of every level (`2v` current, `2v + 1` next).
    vars: Vec<BDDFunction>,
    cubes: [BDDFunction; 4],
    shift: Subst<BDDFunction>,
    unshift: Subst<BDDFunction>,
    n_vars: usize,
    /// Position of each spec variable in the order at creation (its current copy is
    /// variable `2 * pos[v]`, wherever reordering moves it).
    pos: Vec<usize>,
    /// The node store's size.
    capacity: usize,
    /// When to reorder.
    reordering: Reordering,
    /// Live nodes at which [`Reordering::Auto`] sifts next.
    threshold: Cell<usize>,
    /// Store size (live and dead nodes) at which the live count is looked at next.
    next_check: Cell<usize>,
    /// Store size (live and dead nodes) after the last operation, so before the next.
    last_count: Cell<usize>,
    /// Sifting stops once this passes (the operation that follows reports it).
    deadline: Option<Deadline>,
    /// Live nodes beyond which operations report [`BddError::OutOfMemory`] (`None`:
    /// only when the store is really full).
    grow_at: Option<usize>,
    /// What reordering did so far.
    stats: Cell<ReorderStats>,
    /// When the manager was made (the base of [`SIFT_SHARE`]).
    created: Instant,
}

/// When the OxiDD manager reorders its variables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Reordering {
    /// Never: the order given at creation stays.
    Off,
    /// CUDD's policy: sift when the live nodes first pass [`FIRST_REORDER`], then
    /// each time they pass twice the count the last sifting left (four times after a
    /// pass that gained little), within [`SIFT_SHARE`] of the manager's time.
    #[default]
    Auto,
    /// Sift after every operation (for tests: no answer may depend on the order).
    Always,
}

/// Live nodes at which [`Reordering::Auto`] first sifts (CUDD's `DD_FIRST_REORDER`).
pub const FIRST_REORDER: usize = 4004;

/// The live nodes are looked at (collecting garbage, which clears the apply cache) at
/// most once per `capacity / GC_SHARE` new nodes, so that a look costs a small share of
/// making the nodes between looks; the stores a spec starts in are small enough (see
/// `capacities` in the parent module) that this also lets [`Reordering::Auto`] see
/// its threshold passed early in the fixpoint.
const GC_SHARE: usize = 4;

/// Nodes per apply-cache entry. Every garbage collection clears the whole cache, so its
/// size is a cost paid per collection and per sifting pass, besides its memory: a
/// quarter of the store answered the 28 classic and 21 family instances in 0.91x the
/// time of a cache as large as the store (no instance over 1.03x) at half to a third of
/// the peak RSS (cinderella_n6_k2_c13_b6: 461 to 220 MB); a sixteenth recomputed too
/// much (cinderella_n6_k2_c13_b6 1.7x, amba_4 1.2x slower).
const CACHE_SHARE: usize = 4;

/// Apply-cache entries of any store at least this large: a small store does not mean
/// a short fixpoint (moving obstacle keeps few live nodes over many iterations and
/// recomputes with a quarter cache), and clearing a cache of this size at each
/// collection is cheap.
const MIN_CACHE: usize = 1 << 20;

/// The share of a manager's lifetime that [`Reordering::Auto`] may spend sifting: a
/// pass starts only while the time spent so far is below it, and stops when it would
/// pass it. Sifting pays on orders that are far off (factory, moving obstacle from
/// the vocabulary order) and costs on specs whose BDDs are large under every order.
pub const SIFT_SHARE: f64 = 0.25;

/// Seconds a sifting pass may always take, however young the manager.
const SIFT_MIN_SECONDS: f64 = 0.05;

/// What dynamic reordering did in one manager.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct ReorderStats {
    /// Sifting passes run.
    pub passes: usize,
    /// Block swaps done over all passes.
    pub swaps: usize,
    /// Seconds spent sifting (garbage collection before it included).
    pub seconds: f64,
    /// Live nodes the last pass left.
    pub last_nodes: usize,
}

fn oom<T>(r: oxidd::util::AllocResult<T>) -> Result<T, BddError> {
    r.map_err(|_| BddError::OutOfMemory)
}

impl Oxidd {
    /// A manager for `n_vars` spec variables, the first `n_env` of them environment's,
    /// with room for `nodes` inner nodes and `threads` worker threads; spec variable `v`
    /// sits at position `pos[v]` of the order (`None`: vocabulary order).
    pub fn new(
        n_vars: usize,
        n_env: usize,
        pos: Option<Vec<usize>>,
        nodes: usize,
        threads: u32,
    ) -> Result<Oxidd, BddError> {
        let pos = pos.unwrap_or_else(|| (0..n_vars).collect());
        let levels = VarNo::try_from(2 * n_vars).map_err(|_| BddError::TooManyVariables(n_vars))?;
        let cache = (nodes / CACHE_SHARE).max(nodes.min(MIN_CACHE)).max(1 << 16);
        let mref = oxidd::bcdd::new_manager(nodes, cache, threads);
        let vars: Vec<BDDFunction> = oom(mref.with_manager_exclusive(|m| {
            m.add_vars(levels);
            (0..levels)
                .map(|l| BDDFunction::var(m, l))
                .collect::<oxidd::util::AllocResult<Vec<_>>>()
        }))?;
        let t = mref.with_manager_shared(|m| BDDFunction::t(m));
        let cube = |vs: std::ops::Range<usize>, primed: usize| -> Result<BDDFunction, BddError> {
            let mut c = t.clone();
            for v in vs {
                c = oom(c.and(&vars[2 * pos[v] + primed]))?;
            }
            Ok(c)
        };
        let cubes = [
            cube(0..n_env, 0)?,
            cube(n_env..n_vars, 0)?,
            cube(0..n_env, 1)?,
            cube(n_env..n_vars, 1)?,
        ];
        let from: Vec<VarNo> = (0..n_vars).map(|v| 2 * pos[v] as VarNo).collect();
        let to: Vec<BDDFunction> = (0..n_vars).map(|v| vars[2 * pos[v] + 1].clone()).collect();
        let back_from: Vec<VarNo> = (0..n_vars).map(|v| 2 * pos[v] as VarNo + 1).collect();
        let back_to: Vec<BDDFunction> = (0..n_vars).map(|v| vars[2 * pos[v]].clone()).collect();
        Ok(Oxidd {
            _mref: mref,
            vars,
            cubes,
            shift: Subst::new(from, to),
            unshift: Subst::new(back_from, back_to),
            n_vars,
            pos,
            capacity: nodes,
            reordering: Reordering::Off,
            threshold: Cell::new(FIRST_REORDER),
            next_check: Cell::new(FIRST_REORDER.max(nodes / GC_SHARE)),
            last_count: Cell::new(0),
            deadline: None,
            grow_at: None,
            stats: Cell::new(ReorderStats::default()),
            created: Instant::now(),
        })
    }

    /// This manager with reordering `policy`, sifting only until `deadline`.
    pub fn with_reordering(mut self, policy: Reordering, deadline: Option<Deadline>) -> Oxidd {
        self.reordering = policy;
        self.deadline = deadline;
        self
    }

    /// This manager asking for a larger store (by [`BddError::OutOfMemory`]) once more
    /// than half of this one holds live nodes.
    pub fn growing(mut self) -> Oxidd {
        self.grow_at = Some(self.capacity / 2);
        self
    }

    /// What reordering did so far.
    pub fn reorder_stats(&self) -> ReorderStats {
        self.stats.get()
    }

    /// The position of each spec variable in the current order (after reordering).
    pub fn current_order(&self) -> Vec<usize> {
        self._mref.with_manager_shared(|m| {
            self.pos
                .iter()
                .map(|&p| (m.var_to_level((2 * p) as VarNo) / 2) as usize)
                .collect()
        })
    }

    /// Seconds of sifting [`SIFT_SHARE`] still allows (negative: over the share).
    fn sift_seconds_left(&self) -> f64 {
        SIFT_SHARE * self.created.elapsed().as_secs_f64() - self.stats.get().seconds
    }

    /// Collects garbage and sifts now.
    pub fn reorder_now(&self) -> SiftReport {
        let t = Instant::now();
        let deadline = self.deadline;
        // This pass may take what keeps the total within the share (Always: no cap).
        let budget = match self.reordering {
            Reordering::Always => f64::INFINITY,
            _ => self.sift_seconds_left().max(SIFT_MIN_SECONDS),
        };
        let stop =
            move || deadline.is_some_and(|d| d.passed()) || t.elapsed().as_secs_f64() > budget;
        let report = self._mref.with_manager_exclusive(|m| {
            m.gc();
            sift::sift(m, self.capacity, &stop)
        });
        let mut st = self.stats.get();
        st.passes += 1;
        st.swaps += report.swaps;
        st.seconds += t.elapsed().as_secs_f64();
        st.last_nodes = report.after;
        self.stats.set(st);
        if std::env::var_os("TASKREPAIR_TRACE_SIFT").is_some() {
            eprintln!(
                "sift: {} -> {} nodes, {} swaps, {:.3} s",
                report.before,
                report.after,
                report.swaps,
                t.elapsed().as_secs_f64()
            );
        }
        report
    }

    /// Called after every operation: sifts when the policy says so, and reports
    /// [`BddError::OutOfMemory`] early when the live nodes pass [`Oxidd::grow_at`], so
    /// that the caller starts again in a larger store (from the order reached) instead
    /// of collecting garbage over and over near a full store.
    fn after_op(&self) -> Result<(), BddError> {
        if self.reordering == Reordering::Always {
            self.reorder_now();
        }
        let total = self
            ._mref
            .with_manager_shared(|m| m.approx_num_inner_nodes());
        self.last_count.set(total);
        if total < self.next_check.get() {
            return Ok(());
        }
        // The store's count includes dead nodes: collect them to see the live ones.
        let live = self.collect_live()?;
        let live = if self.reordering == Reordering::Auto
            && live >= self.threshold.get()
            && self.sift_seconds_left() >= 0.0
        {
            let r = self.reorder_now();
            // A pass that found little makes the next one wait longer.
            let factor = if 10 * r.after < 9 * r.before { 2 } else { 4 };
            self.threshold.set((factor * r.after).max(FIRST_REORDER));
            r.after
        } else {
            live
        };
        self.last_count.set(live);
        // The threshold is a live count, and the store's count (live and dead) only
        // reaches it after that many: the next look waits for the later of the two.
        self.next_check
            .set(self.threshold.get().max(live + self.capacity / GC_SHARE));
        Ok(())
    }

    /// Collects garbage and returns the live nodes, or [`BddError::OutOfMemory`] when
    /// they are past [`Oxidd::grow_at`] (the run goes on in a larger store).
    fn collect_live(&self) -> Result<usize, BddError> {
        let live = self._mref.with_manager_shared(|m| {
            m.gc();
            m.num_inner_nodes()
        });
        if self.grow_at.is_some_and(|g| live > g) {
            return Err(BddError::OutOfMemory);
        }
        Ok(live)
    }

    /// Runs `op`; if the node store is full, collects garbage on this thread and tries
    /// once more. OxiDD collects in a background thread woken near capacity, which on
    /// a loaded machine may not run before the store fills: without this, the same
    /// spec ran out of a 64 Mi-node store under load and fit in 16 Mi when idle.
    ///
    /// A growing store (one the run may leave for a larger) reports
    /// [`BddError::OutOfMemory`] without retrying when the retry would fill it again:
    /// when the store was at most half full before the operation (the operation made
    /// more than half a store of nodes, and a collection frees at most the dead nodes
    /// from before it), or when the live nodes are past [`Oxidd::grow_at`] after the
    /// collection.
    fn retry<T>(&self, op: impl Fn() -> oxidd::util::AllocResult<T>) -> Result<T, BddError> {
        let v = match op() {
            Ok(v) => v,
            Err(_) => {
                if self.grow_at.is_some() && self.last_count.get() <= self.capacity / 2 {
                    return Err(BddError::OutOfMemory);
                }
                self.collect_live()?;
                oom(op())?
            }
        };
        self.after_op()?;
        Ok(v)
    }

    fn cube(&self, q: Quant) -> &BDDFunction {
        match q {
            Quant::CurEnv => &self.cubes[0],
            Quant::CurSys => &self.cubes[1],
            Quant::NextEnv => &self.cubes[2],
            Quant::NextSys => &self.cubes[3],
        }
    }
}

impl Manager for Oxidd {
    type F = BDDFunction;

    fn tt(&self) -> BDDFunction {
        self._mref.with_manager_shared(|m| BDDFunction::t(m))
    }
    fn ff(&self) -> BDDFunction {
        self._mref.with_manager_shared(|m| BDDFunction::f(m))
    }
    fn var(&self, var: usize, primed: bool) -> Result<BDDFunction, BddError> {
        Ok(self.vars[2 * self.pos[var] + primed as usize].clone())
    }
    fn not(&self, a: &BDDFunction) -> Result<BDDFunction, BddError> {
        self.retry(|| a.not())
    }
    fn and(&self, a: &BDDFunction, b: &BDDFunction) -> Result<BDDFunction, BddError> {
        self.retry(|| a.and(b))
    }
    fn or(&self, a: &BDDFunction, b: &BDDFunction) -> Result<BDDFunction, BddError> {
        self.retry(|| a.or(b))
    }
    fn xor(&self, a: &BDDFunction, b: &BDDFunction) -> Result<BDDFunction, BddError> {
        self.retry(|| a.xor(b))
    }
    fn iff(&self, a: &BDDFunction, b: &BDDFunction) -> Result<BDDFunction, BddError> {
        self.retry(|| a.equiv(b))
    }
    fn implies(&self, a: &BDDFunction, b: &BDDFunction) -> Result<BDDFunction, BddError> {
        self.retry(|| a.imp(b))
    }
    fn and_exists(
        &self,
        a: &BDDFunction,
        b: &BDDFunction,
        q: Quant,
    ) -> Result<BDDFunction, BddError> {
        self.retry(|| a.apply_exists(BooleanOperator::And, b, self.cube(q)))
    }
    fn exists(&self, a: &BDDFunction, q: Quant) -> Result<BDDFunction, BddError> {
        self.retry(|| a.exists(self.cube(q)))
    }
    fn forall(&self, a: &BDDFunction, q: Quant) -> Result<BDDFunction, BddError> {
        self.retry(|| a.forall(self.cube(q)))
    }
    fn to_next(&self, a: &BDDFunction) -> Result<BDDFunction, BddError> {
        self.retry(|| a.substitute(&self.shift))
    }
    fn to_cur(&self, a: &BDDFunction) -> Result<BDDFunction, BddError> {
        self.retry(|| a.substitute(&self.unshift))
    }
    fn is_false(&self, a: &BDDFunction) -> bool {
        !a.satisfiable()
    }
    fn count_states(&self, a: &BDDFunction) -> f64 {
        let mut cache: SatCountCache<F64, std::hash::RandomState> = SatCountCache::default();
        let all = a.sat_count(2 * self.n_vars as VarNo, &mut cache).0;
        all / 2f64.powi(self.n_vars as i32)
    }
    fn nodes(&self, a: &BDDFunction) -> usize {
        a.node_count()
    }
    fn restrict(
        &self,
        a: &BDDFunction,
        fix: &[(usize, bool, bool)],
    ) -> Result<BDDFunction, BddError> {
        let mut c = self.tt();
        // Bottom level first: each literal then goes on top of the cube in O(1) (top
        // first, every conjunction would walk the whole cube built so far). Levels, not
        // variable numbers: sifting moves variables.
        let mut fix: Vec<(usize, bool, bool, u32)> = self._mref.with_manager_shared(|m| {
            fix.iter()
                .map(|&(v, p, b)| {
                    (
                        v,
                        p,
                        b,
                        m.var_to_level((2 * self.pos[v] + p as usize) as VarNo),
                    )
                })
                .collect()
        });
        fix.sort_unstable_by_key(|&(_, _, _, level)| std::cmp::Reverse(level));
        for &(v, p, b, _) in &fix {
            let lit = &self.vars[2 * self.pos[v] + p as usize];
            // `lit.imp_strict(c)` is ¬lit ∧ c.
            c = if b {
                self.retry(|| c.and(lit))?
            } else {
                self.retry(|| lit.imp_strict(&c))?
            };
        }
        self.retry(|| a.restrict(&c))
    }
    fn eval(&self, a: &BDDFunction, fix: &[(usize, bool, bool)]) -> Result<bool, BddError> {
        // One path from the root; variables `fix` leaves out read as false. Variable
        // numbers, not levels: they stay put when the order changes.
        let var_no = |v: usize, p: bool| (2 * self.pos[v] + p as usize) as VarNo;
        Ok(a.eval(fix.iter().map(|&(v, p, b)| (var_no(v, p), b))))
    }
}
