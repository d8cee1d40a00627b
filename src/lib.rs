//! taskrepair: learn symbols from robot skill data, encode skills as GR(1)
//! specifications, synthesize controllers with an explicit-state solver, and repair
//! unrealizable tasks. See `ARCHITECTURE.md` for the module map and data flow.

#![warn(missing_docs)]

pub mod bdd;
pub mod check;
pub mod classic;
pub mod cli;
pub mod domains;
pub mod explain;
pub mod game;
pub mod learn;
pub mod logic;
pub mod plot;
pub mod repair;
pub mod skills;
pub mod solution;
pub mod spec;
