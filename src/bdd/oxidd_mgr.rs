//! [`Manager`] on OxiDD: one shared node store with a shared apply cache, fused
//! and-exists, and garbage collection of unreferenced nodes. It uses OxiDD's BDDs with
//! complement edges (as CUDD, which Slugs uses): negation is free, and the
//! controllable predecessor negates twice per step.

use super::manager::{Manager, Quant};
use super::BddError;
use oxidd::bcdd::{BCDDFunction as BDDFunction, BCDDManagerRef as BDDManagerRef};
use oxidd::util::num::F64;
use oxidd::util::SatCountCache;
use oxidd::{
    BooleanFunction, BooleanFunctionQuant, BooleanOperator, Function, FunctionSubst, Manager as _,
    ManagerRef, Subst, VarNo,
};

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
    /// Position of each spec variable in the order.
    pos: Vec<usize>,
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
        // As many cache entries as nodes: on moving_obstacle_16x16 a cache of a quarter of
        // the nodes made the solve 2-3x slower (recomputed and-exists).
        let cache = nodes.max(1 << 16);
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
        })
    }

    /// Runs `op`; if the node store is full, collects garbage on this thread and tries
    /// once more. OxiDD collects in a background thread woken near capacity, which on
    /// a loaded machine may not run before the store fills: without this, the same
    /// spec ran out of a 64 Mi-node store under load and fit in 16 Mi when idle.
    fn retry<T>(&self, op: impl Fn() -> oxidd::util::AllocResult<T>) -> Result<T, BddError> {
        match op() {
            Ok(v) => Ok(v),
            Err(_) => {
                self._mref.with_manager_shared(|m| m.gc());
                oom(op())
            }
        }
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
        // first, every conjunction would walk the whole cube built so far).
        let mut fix = fix.to_vec();
        fix.sort_unstable_by_key(|&(v, p, _)| std::cmp::Reverse(2 * self.pos[v] + p as usize));
        for &(v, p, b) in &fix {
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
