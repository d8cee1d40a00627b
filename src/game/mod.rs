//! The explicit-state GR(1) game: reachable states as packed bitsets interned to dense
//! ids, the game graph built once, linear-time attractors, the GR(1) fixpoint, and
//! strategy / counter-strategy extraction.

pub mod strategy;

pub use strategy::{CounterNode, CounterStrategy, Strategy, StrategyNode};

use crate::spec::Spec;

/// Which initial states must be winning.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum InitSemantics {
    /// Slugs' default: for every x with θe there is a y with θs and (x, y) winning.
    #[default]
    Slugs,
    /// `--sysInitRoboticsSemantics`: every (x, y) with θe ∧ θs is winning.
    Robotics,
}

/// How to solve.
#[derive(Clone, Debug)]
pub struct SolveOptions {
    /// Initial-state semantics.
    pub semantics: InitSemantics,
    /// Stop exploring (with [`GameError::StateLimit`]) beyond this many states.
    pub max_states: usize,
    /// Build a strategy when realizable.
    pub strategy: bool,
    /// Build a counter-strategy when unrealizable.
    pub counter_strategy: bool,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            semantics: InitSemantics::Slugs,
            max_states: DEFAULT_MAX_STATES,
            strategy: false,
            counter_strategy: false,
        }
    }
}

/// Default state limit: well below what 24 GiB can hold for specs with a few hundred
/// variables and a few dozen successors per state.
pub const DEFAULT_MAX_STATES: usize = 20_000_000;

/// Sizes and times of one solve.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct SolveStats {
    /// Reachable states (universal nodes).
    pub states: usize,
    /// Choice nodes (a state plus an environment move).
    pub choice_nodes: usize,
    /// Edges: environment moves plus system replies.
    pub edges: usize,
    /// States in the winning region.
    pub winning_states: usize,
    /// Seconds spent building the graph.
    pub build_seconds: f64,
    /// Seconds spent in the fixpoint and extraction.
    pub solve_seconds: f64,
}

/// The answer for one spec.
#[derive(Clone, Debug)]
pub struct Solution {
    /// Whether the system can win under the chosen semantics.
    pub realizable: bool,
    /// Sizes and times.
    pub stats: SolveStats,
    /// A winning strategy, when realizable and asked for.
    pub strategy: Option<Strategy>,
    /// A winning counter-strategy, when unrealizable and asked for.
    pub counter_strategy: Option<CounterStrategy>,
}

/// Why a solve could not finish.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum GameError {
    /// Exploration reached the state limit.
    #[error("state limit reached: explored {states} states and {edges} edges (limit --max-states {limit}); raise the limit or use a symbolic backend")]
    StateLimit {
        /// States explored when stopped.
        states: usize,
        /// Edges explored when stopped.
        edges: usize,
        /// The limit in force.
        limit: usize,
    },
}

/// Solves a spec explicitly.
pub fn solve(spec: &Spec, opts: &SolveOptions) -> Result<Solution, GameError> {
    let _ = (spec, opts);
    todo!("explicit solver")
}
