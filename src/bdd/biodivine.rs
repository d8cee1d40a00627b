//! [`Manager`] on biodivine-lib-bdd: every BDD is its own node vector, operations
//! allocate a fresh task cache each time.

use super::manager::{Manager, Quant};
use super::BddError;
use biodivine_lib_bdd::{op_function, Bdd, BddVariable, BddVariableSet};
use std::collections::HashMap;

/// A biodivine-lib-bdd variable set with the spec's interleaved layout.
pub struct Biodivine {
    set: BddVariableSet,
    n_vars: usize,
    /// Position of each spec variable in the order.
    pos: Vec<usize>,
    cubes: [Vec<BddVariable>; 4],
    shift: HashMap<BddVariable, BddVariable>,
    unshift: HashMap<BddVariable, BddVariable>,
}

fn bv(level: usize) -> BddVariable {
    BddVariable::from_index(level)
}

impl Biodivine {
    /// A manager for `n_vars` spec variables, the first `n_env` of them environment's,
    /// spec variable `v` at position `pos[v]` of the order (`None`: vocabulary order).
    pub fn new(
        n_vars: usize,
        n_env: usize,
        pos: Option<Vec<usize>>,
    ) -> Result<Biodivine, BddError> {
        let pos = pos.unwrap_or_else(|| (0..n_vars).collect());
        let levels = u16::try_from(2 * n_vars).map_err(|_| BddError::TooManyVariables(n_vars))?;
        let set = BddVariableSet::new_anonymous(levels);
        let env: Vec<usize> = (0..n_env).collect();
        let sys: Vec<usize> = (n_env..n_vars).collect();
        let cube = |vs: &[usize], primed: usize| -> Vec<BddVariable> {
            vs.iter().map(|&v| bv(2 * pos[v] + primed)).collect()
        };
        let cubes = [cube(&env, 0), cube(&sys, 0), cube(&env, 1), cube(&sys, 1)];
        let shift = (0..n_vars)
            .map(|v| (bv(2 * pos[v]), bv(2 * pos[v] + 1)))
            .collect();
        let unshift = (0..n_vars)
            .map(|v| (bv(2 * pos[v] + 1), bv(2 * pos[v])))
            .collect();
        Ok(Biodivine {
            set,
            n_vars,
            pos,
            cubes,
            shift,
            unshift,
        })
    }

    fn cube(&self, q: Quant) -> &[BddVariable] {
        match q {
            Quant::CurEnv => &self.cubes[0],
            Quant::CurSys => &self.cubes[1],
            Quant::NextEnv => &self.cubes[2],
            Quant::NextSys => &self.cubes[3],
        }
    }
}

impl Manager for Biodivine {
    type F = Bdd;

    fn tt(&self) -> Bdd {
        self.set.mk_true()
    }
    fn ff(&self) -> Bdd {
        self.set.mk_false()
    }
    fn var(&self, var: usize, primed: bool) -> Result<Bdd, BddError> {
        Ok(self.set.mk_var(bv(2 * self.pos[var] + primed as usize)))
    }
    fn not(&self, a: &Bdd) -> Result<Bdd, BddError> {
        Ok(a.not())
    }
    fn and(&self, a: &Bdd, b: &Bdd) -> Result<Bdd, BddError> {
        Ok(a.and(b))
    }
    fn or(&self, a: &Bdd, b: &Bdd) -> Result<Bdd, BddError> {
        Ok(a.or(b))
    }
    fn xor(&self, a: &Bdd, b: &Bdd) -> Result<Bdd, BddError> {
        Ok(a.xor(b))
    }
    fn and_exists(&self, a: &Bdd, b: &Bdd, q: Quant) -> Result<Bdd, BddError> {
        Ok(Bdd::binary_op_with_exists(
            a,
            b,
            op_function::and,
            self.cube(q),
        ))
    }
    fn exists(&self, a: &Bdd, q: Quant) -> Result<Bdd, BddError> {
        Ok(a.exists(self.cube(q)))
    }
    fn to_next(&self, a: &Bdd) -> Result<Bdd, BddError> {
        let mut r = a.clone();
        // SAFETY: `rename_variables` is `unsafe` only because it relabels nodes
        // without re-ordering them; it panics (never corrupts) when the relabelling
        // would break the order. Mapping level 2v to 2v + 1 in a BDD over current
        // levels only keeps every node's relative order, so the result is the same
        // function over the next copies.
        unsafe { r.rename_variables(&self.shift) };
        Ok(r)
    }
    fn to_cur(&self, a: &Bdd) -> Result<Bdd, BddError> {
        let mut r = a.clone();
        // SAFETY: as in `to_next`: level 2v + 1 to 2v over next levels only keeps the
        // relative order of every node.
        unsafe { r.rename_variables(&self.unshift) };
        Ok(r)
    }
    fn same(&self, a: &Bdd, b: &Bdd) -> bool {
        // Standalone BDDs need not list equal functions' nodes in the same order.
        a == b || a.xor(b).is_false()
    }
    fn is_false(&self, a: &Bdd) -> bool {
        a.is_false()
    }
    fn count_states(&self, a: &Bdd) -> f64 {
        // `cardinality` counts over all 2n levels; the n next copies are free.
        a.cardinality() / 2f64.powi(self.n_vars as i32)
    }
    fn nodes(&self, a: &Bdd) -> usize {
        a.size()
    }
    fn restrict(&self, a: &Bdd, fix: &[(usize, bool, bool)]) -> Result<Bdd, BddError> {
        let vals: Vec<(BddVariable, bool)> = fix
            .iter()
            .map(|&(v, p, b)| (bv(2 * self.pos[v] + p as usize), b))
            .collect();
        Ok(a.restrict(&vals))
    }
}
