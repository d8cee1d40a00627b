//! What a GR(1) solver is asked and what it answers, shared by the solvers (`game`,
//! `bdd`), the independent checker (`check`) and their users (`domains`, `repair`,
//! `cli`): the options ([`SolveOptions`], [`InitSemantics`], [`Deadline`]), the answer
//! ([`Solution`], [`SolveStats`]) and the strategies ([`Strategy`],
//! [`CounterStrategy`], with their JSON and DOT). Plain data only: nothing here solves
//! or checks, so the checker can read a solver's answer without sharing its code.

pub mod strategy;

pub use strategy::{CounterNode, CounterStrategy, Strategy, StrategyNode};

use std::time::{Duration, Instant};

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
    /// Stop exploring (the explicit solver's state limit error) beyond this many states.
    pub max_states: usize,
    /// Stop exploring (the memory limit error) when the explicit game graph, or the BDD
    /// node store, would take more than this many bytes.
    pub max_graph_bytes: usize,
    /// Build a strategy when realizable.
    pub strategy: bool,
    /// Build a counter-strategy when unrealizable.
    pub counter_strategy: bool,
    /// The BDD backend: also count both players' winning regions (`bdd::Regions`; the
    /// fixpoint then runs to the end). The explicit solver ignores it.
    pub regions: bool,
    /// Stop (with a time limit error) once this instant has passed; checked every
    /// few hundred states and edges while exploring, every few thousand decisions of a
    /// successor search, and once per fixpoint iteration.
    pub deadline: Option<Deadline>,
}

/// A point in time after which a solve gives up, with the limit it came from (for the
/// message).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Deadline {
    /// When to stop.
    pub at: Instant,
    /// The limit as the user gave it (e.g. `--time-limit 10` is 10 s).
    pub limit: Duration,
}

impl Deadline {
    /// A deadline `limit` after `start`.
    pub fn after(start: Instant, limit: Duration) -> Deadline {
        Deadline {
            // A limit too far ahead to represent is as good as 136 years.
            at: start
                .checked_add(limit)
                .unwrap_or(start + Duration::from_secs(u32::MAX.into())),
            limit,
        }
    }

    /// Whether the deadline has passed.
    pub fn passed(&self) -> bool {
        Instant::now() >= self.at
    }

    /// This deadline, or `other` when that one comes first (a slice of work inside a
    /// run with its own limit: whichever passes first stops it, with its own limit in
    /// the message).
    pub fn sooner(self, other: Option<Deadline>) -> Deadline {
        match other {
            Some(d) if d.at < self.at => d,
            _ => self,
        }
    }
}

/// Whether an optional deadline has passed.
pub(crate) fn past(deadline: Option<Deadline>) -> bool {
    deadline.is_some_and(|d| d.passed())
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            semantics: InitSemantics::Slugs,
            max_states: DEFAULT_MAX_STATES,
            max_graph_bytes: DEFAULT_MAX_GRAPH_BYTES,
            strategy: false,
            counter_strategy: false,
            regions: false,
            deadline: None,
        }
    }
}

/// Default state limit: well below what 24 GiB can hold for specs with a few hundred
/// variables and a few dozen successors per state.
pub const DEFAULT_MAX_STATES: usize = 20_000_000;

/// Default memory budget of the game graph: 12 GiB, half of this machine kind's memory,
/// leaving room for the fixpoint's working sets and strategy extraction.
pub const DEFAULT_MAX_GRAPH_BYTES: usize = 12 << 30;

/// Sizes and times of one solve.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolveStats {
    /// Reachable states (universal nodes).
    pub states: usize,
    /// Choice nodes (a state plus an environment move).
    pub choice_nodes: usize,
    /// Edges: environment moves plus system replies.
    pub edges: usize,
    /// States in the winning region.
    pub winning_states: usize,
    /// Approximate heap bytes of the game graph (states, choice nodes, edges, labels).
    pub graph_bytes: usize,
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
