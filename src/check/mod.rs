//! Independent verification of strategies and counter-strategies.
//!
//! The checks work on the explicit strategy graphs and the spec's formulas only: they
//! enumerate environment moves, system replies and initial states with
//! [`crate::logic::enumerate::Enumerator`], evaluate every safety and liveness formula
//! on the edges, and decide the liveness part with strongly connected components
//! (iterative Tarjan). It reads the spec through the reference enumerator and plain
//! (compiled) formula evaluation only, never the solver's propagating successor search
//! (`logic::succ`), and imports nothing from [`crate::game`]: the strategies are the
//! neutral [`crate::solution`] types. The enumerator's answers are remembered under the
//! bits they depend on (a counter-strategy meets one position with many memories). A bug in the solver's successor search therefore
//! shows up as a failed check instead of fooling solver and checker alike (see the
//! test-only mutation switch in `logic::succ`). Semantics are Slugs': liveness formulas label transitions, an
//! environment without a legal move loses, a system without a legal reply loses.

mod common;
mod counter;
mod error;
#[cfg(test)]
mod mutation;
mod scc;
mod strategy;
#[cfg(test)]
mod tests;

pub use counter::check_counter_strategy;
pub use error::CheckError;
pub use strategy::check_strategy;

/// What a successful check looked at.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct CheckReport {
    /// Nodes in the checked strategy.
    pub nodes: usize,
    /// Entries of its `initial` list.
    pub initial_nodes: usize,
    /// Nodes reachable from the initial nodes (the only ones checked).
    pub reachable_nodes: usize,
    /// Edges out of reachable nodes that were checked (for counter-strategies, edges to
    /// dead ends are not counted).
    pub edges: usize,
    /// Environment moves examined: enumerated allowed moves (strategies) or the moves
    /// taken (counter-strategies).
    pub env_moves: usize,
    /// Legal system replies enumerated (counter-strategies only).
    pub sys_replies: usize,
    /// Reachable strategy nodes where the environment has no legal move (the system has
    /// won there).
    pub env_deadlocks: usize,
    /// Reachable dead ends (counter-strategies only).
    pub dead_ends: usize,
    /// SCC decompositions run for the liveness check.
    pub scc_passes: usize,
}
