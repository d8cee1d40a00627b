//! The few BDD operations the symbolic solver needs, behind one trait, so the fixpoint
//! is written once and the library underneath can be measured and replaced.
//!
//! Variable layout: every spec variable `v` has two BDD variables, the current copy at
//! level `2v` and the next copy at level `2v + 1` (interleaved, as Slugs allocates
//! them), environment variables first as in the [`Vocabulary`](crate::logic::Vocabulary).
//! Interleaving keeps `x ↔ x'` constraints (frame axioms, `obsx = obsx'`) linear in
//! size and makes renaming current ↔ next an order-preserving relabelling.

use super::BddError;

/// A set of BDD variables to quantify over, by role.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quant {
    /// The current copies of the environment variables (x).
    CurEnv,
    /// The current copies of the system variables (y).
    CurSys,
    /// The next copies of the environment variables (x').
    NextEnv,
    /// The next copies of the system variables (y').
    NextSys,
}

/// A BDD manager over the interleaved variables of one spec.
pub trait Manager {
    /// A handle to one Boolean function.
    type F: Clone + PartialEq;

    /// Constant true.
    fn tt(&self) -> Self::F;
    /// Constant false.
    fn ff(&self) -> Self::F;
    /// Spec variable `var`, current copy or next copy.
    fn var(&self, var: usize, primed: bool) -> Result<Self::F, BddError>;
    /// Negation.
    fn not(&self, a: &Self::F) -> Result<Self::F, BddError>;
    /// Conjunction.
    fn and(&self, a: &Self::F, b: &Self::F) -> Result<Self::F, BddError>;
    /// Disjunction.
    fn or(&self, a: &Self::F, b: &Self::F) -> Result<Self::F, BddError>;
    /// Exclusive or.
    fn xor(&self, a: &Self::F, b: &Self::F) -> Result<Self::F, BddError>;
    /// `∃ q. a ∧ b` in one pass (the relational product).
    fn and_exists(&self, a: &Self::F, b: &Self::F, q: Quant) -> Result<Self::F, BddError>;
    /// `∃ q. a`.
    fn exists(&self, a: &Self::F, q: Quant) -> Result<Self::F, BddError>;
    /// Renames every current variable to its next copy; `a` must not mention next
    /// variables (then the relabelling preserves the order).
    fn to_next(&self, a: &Self::F) -> Result<Self::F, BddError>;
    /// Renames every next variable to its current copy; `a` must not mention current
    /// variables.
    fn to_cur(&self, a: &Self::F) -> Result<Self::F, BddError>;
    /// Whether `a` and `b` are the same function. The default compares handles, which
    /// is exact for a manager with a shared unique table.
    fn same(&self, a: &Self::F, b: &Self::F) -> bool {
        a == b
    }
    /// Whether `a` is constant false.
    fn is_false(&self, a: &Self::F) -> bool;
    /// The number of current-state valuations satisfying `a` (which mentions current
    /// variables only).
    fn count_states(&self, a: &Self::F) -> f64;
    /// Number of nodes of `a` (for statistics).
    fn nodes(&self, a: &Self::F) -> usize;
    /// `a` with some variables fixed: `(spec variable, primed, value)`.
    fn restrict(&self, a: &Self::F, fix: &[(usize, bool, bool)]) -> Result<Self::F, BddError>;

    /// Whether `a` holds under `fix`, which gives a value to every variable `a` depends
    /// on (the default restricts; a library may walk the one path instead).
    fn eval(&self, a: &Self::F, fix: &[(usize, bool, bool)]) -> Result<bool, BddError> {
        Ok(!self.is_false(&self.restrict(a, fix)?))
    }

    /// Implication `a → b`, as `¬a ∨ b`.
    fn implies(&self, a: &Self::F, b: &Self::F) -> Result<Self::F, BddError> {
        let na = self.not(a)?;
        self.or(&na, b)
    }

    /// Equivalence `a ↔ b`.
    fn iff(&self, a: &Self::F, b: &Self::F) -> Result<Self::F, BddError> {
        let x = self.xor(a, b)?;
        self.not(&x)
    }

    /// `∀ q. a`, as `¬∃ q. ¬a`.
    fn forall(&self, a: &Self::F, q: Quant) -> Result<Self::F, BddError> {
        let na = self.not(a)?;
        let e = self.exists(&na, q)?;
        self.not(&e)
    }
}
