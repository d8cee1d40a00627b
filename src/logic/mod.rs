//! Propositional logic over the variables of a game: the [`Vocabulary`], formulas as a
//! hash-consed DAG ([`FormulaArena`]), their compiled evaluation ([`Program`]) and a
//! reference all-solutions enumerator ([`enumerate`]).

pub mod enumerate;
pub mod eval;
pub mod formula;
pub mod succ;
pub mod vocab;

pub use eval::{get_bit, set_bit, Partial, Program, Tri};
pub use formula::{FormulaArena, Node, NodeId, FALSE, TRUE};
pub use vocab::{Player, VarId, Variable, Vocabulary};
