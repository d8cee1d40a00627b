//! The explicit-state GR(1) game: reachable states as packed bitsets interned to dense
//! ids, the game graph built once, linear-time attractors, the GR(1) fixpoint, and
//! strategy / counter-strategy extraction.

mod bitset;
mod counters;
mod explore;
pub mod extract;
pub mod fixpoint;
pub mod graph;
mod replies;
pub mod restrict;
mod states;

pub use bitset::BitSet;
pub use graph::{Graph, Label};

// The answer types live in the neutral `solution` module, which the checker and the
// BDD backend share without depending on this solver; they stay reachable here under
// their old paths.
pub(crate) use crate::solution::past;
pub use crate::solution::strategy;
pub use crate::solution::{
    CounterNode, CounterStrategy, Deadline, InitSemantics, Solution, SolveOptions, SolveStats,
    Strategy, StrategyNode, DEFAULT_MAX_GRAPH_BYTES, DEFAULT_MAX_STATES,
};

use crate::spec::Spec;
use std::time::{Duration, Instant};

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
    /// Exploration reached the memory budget.
    #[error("memory limit reached: explored {states} states and {edges} edges, the graph would exceed {} MiB; use a symbolic backend", limit_bytes >> 20)]
    MemoryLimit {
        /// States explored when stopped.
        states: usize,
        /// Edges explored when stopped.
        edges: usize,
        /// The budget in force.
        limit_bytes: usize,
    },
    /// The time limit passed (while exploring or solving).
    #[error("{}", time_limit_message(phase, *states, *edges, *limit))]
    TimeLimit {
        /// What was running: `enumerating the initial states`, `exploring the game` or
        /// `solving the game`.
        phase: &'static str,
        /// States explored when stopped.
        states: usize,
        /// Edges explored when stopped.
        edges: usize,
        /// The limit in force.
        limit: Duration,
    },
    /// A construct the explicit solver does not handle.
    #[error("not supported by the explicit solver: {0}")]
    Unsupported(String),
}

/// The time limit's message; a solve that explores no states (the BDD backend's) says
/// nothing of states.
fn time_limit_message(phase: &str, states: usize, edges: usize, limit: Duration) -> String {
    let explored = if states == 0 && edges == 0 {
        String::new()
    } else {
        format!(": explored {states} states and {edges} edges")
    };
    format!(
        "time limit reached while {phase}{explored} (limit --time-limit {})",
        limit.as_secs_f64()
    )
}

/// Sizes and work counts of one explicit solve beyond [`SolveStats`] (for `bench`).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Profile {
    /// Distinct reply sets (shared by the choice nodes with the same key).
    pub reply_sets: usize,
    /// Stored reply-set entries (what is kept of the edges).
    pub entries: usize,
    /// Entries and choice nodes the fixpoint's counters looked at.
    pub edge_visits: u64,
    /// Seconds of the fixpoint alone (without extraction).
    pub fixpoint_seconds: f64,
    /// Whether the fixpoint stopped early once the answer was known (then
    /// `winning_states` counts an outer iterate, a superset of the winning region).
    pub early_exit: bool,
    /// Worker threads of the rayon pool the solve ran in.
    pub threads: usize,
}

/// Solves a spec explicitly.
///
/// Without a counter-strategy asked for, the fixpoint stops as soon as an outer iterate
/// fails the initial condition (the answer is then unrealizable), and
/// `stats.winning_states` counts that iterate.
pub fn solve(spec: &Spec, opts: &SolveOptions) -> Result<Solution, GameError> {
    solve_profiled(spec, opts).map(|(s, _)| s)
}

/// Initial states that fail the semantics' condition on `z`, if any: (the states the
/// environment starts from, an initial group without states).
pub fn losing_start(
    g: &Graph,
    z: &BitSet,
    semantics: InitSemantics,
) -> Option<(Vec<u32>, Option<usize>)> {
    match semantics {
        InitSemantics::Slugs => g.init.iter().enumerate().find_map(|(gi, grp)| {
            (!grp.states.iter().any(|&s| z.contains(s as usize)))
                .then(|| (grp.states.clone(), grp.states.is_empty().then_some(gi)))
        }),
        InitSemantics::Robotics => g
            .init
            .iter()
            .flat_map(|grp| grp.states.iter())
            .find(|&&s| !z.contains(s as usize))
            .map(|&s| (vec![s], None)),
    }
}

/// [`solve`] that also returns the [`Profile`] of the run.
pub fn solve_profiled(spec: &Spec, opts: &SolveOptions) -> Result<(Solution, Profile), GameError> {
    let g = graph::explore_until(spec, opts.max_states, opts.max_graph_bytes, opts.deadline)?;
    let names: Vec<String> = spec.vocab.iter().map(|(_, v)| v.name.clone()).collect();
    solve_graph(&g, &names, opts)
}

/// Solves an explored game (`names`: the variables, environment first, for the
/// strategy files); the limits on exploration in `opts` do not apply.
pub fn solve_graph(
    g: &Graph,
    names: &[String],
    opts: &SolveOptions,
) -> Result<(Solution, Profile), GameError> {
    let t = Instant::now();
    let timeout = |d: Deadline| GameError::TimeLimit {
        phase: "solving the game",
        states: g.n_states(),
        edges: g.n_choices() + g.n_edges(),
        limit: d.limit,
    };
    let lost = |z: &BitSet| losing_start(g, z, opts.semantics).is_some();
    // A counter-strategy needs the exact winning region; otherwise an iterate that
    // already fails the initial condition decides.
    let decided: Option<fixpoint::Decided<'_>> = (!opts.counter_strategy).then_some(&lost);
    let win = fixpoint::winning_or_lost(g, opts.deadline, decided).map_err(timeout)?;
    let fixpoint_seconds = t.elapsed().as_secs_f64();

    let losing = losing_start(g, &win.z, opts.semantics);
    let realizable = losing.is_none();
    let strategy = (realizable && opts.strategy).then(|| extract::strategy(g, &win, names));
    let counter_strategy = match (&losing, opts.counter_strategy) {
        (Some((start, dead)), true) => {
            Some(extract::counter_strategy(g, &win, names, start, *dead))
        }
        _ => None,
    };
    let stats = SolveStats {
        states: g.n_states(),
        choice_nodes: g.n_choices(),
        edges: g.n_choices() + g.n_edges(),
        winning_states: win.z.count(),
        graph_bytes: g.heap_bytes(),
        build_seconds: g.build_seconds,
        solve_seconds: t.elapsed().as_secs_f64(),
    };
    let profile = Profile {
        reply_sets: g.n_sets(),
        entries: g.n_entries(),
        edge_visits: win.visits,
        fixpoint_seconds,
        early_exit: !win.complete,
        threads: rayon::current_num_threads(),
    };
    Ok((
        Solution {
            realizable,
            stats,
            strategy,
            counter_strategy,
        },
        profile,
    ))
}

#[cfg(test)]
mod tests;
