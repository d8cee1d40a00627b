//! Choosing the solver: `--backend explicit|bdd|auto`.
//!
//! `auto` first tries the explicit solver on a small exploration budget (games with few
//! reachable states, such as those built from skills, are solved there in milliseconds,
//! and only it extracts strategies and counter-strategies); a spec whose reachable
//! graph outgrows the budget (grids, counters: the classic benchmark families) goes to
//! the BDD solver, which never enumerates states.

use super::CliError;
use crate::bdd;
use crate::game::{self, GameError, Solution, SolveOptions};
use crate::spec::Spec;

/// Which solver answers.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// The explicit-state solver (graph of reachable states).
    #[default]
    Explicit,
    /// The symbolic (BDD) solver.
    Bdd,
    /// Explicit on a small budget, BDD beyond it (or explicit whenever a strategy or
    /// counter-strategy is asked for).
    Auto,
}

impl Backend {
    /// `explicit`, `bdd` or `auto`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Explicit => "explicit",
            Backend::Bdd => "bdd",
            Backend::Auto => "auto",
        }
    }
}

/// States the explicit solver may explore under `auto` before the BDD solver takes over.
/// Skill games have hundreds to a few thousand reachable states (pickplace_4x5: 1 200,
/// solved in 16 ms), grids and counters millions; exploring 20 000 states costs tens of
/// milliseconds, which is what `auto` loses on a spec that goes to the BDD solver.
pub const AUTO_MAX_STATES: usize = 20_000;

/// Graph bytes the explicit solver may use under `auto` before the BDD solver takes over.
pub const AUTO_MAX_GRAPH_BYTES: usize = 16 << 20;

/// Why a backend could not answer.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// The explicit solver stopped.
    #[error("{0}")]
    Game(#[from] GameError),
    /// The BDD solver stopped.
    #[error("{0}")]
    Bdd(bdd::BddError),
}

impl From<bdd::BddError> for SolveError {
    /// The BDD solver's time limit becomes the explicit solver's
    /// [`GameError::TimeLimit`] (no states explored), so that every command treats the
    /// one `--time-limit` alike (exit code 3, `time limit` rows); the rest stay BDD
    /// errors.
    fn from(e: bdd::BddError) -> SolveError {
        match e {
            bdd::BddError::TimeLimit { phase, limit } => SolveError::Game(GameError::TimeLimit {
                phase,
                states: 0,
                edges: 0,
                limit,
            }),
            other => SolveError::Bdd(other),
        }
    }
}

impl SolveError {
    /// Whether this is a state or memory limit of either solver (not a wrong input;
    /// the time limit is told apart by matching [`GameError::TimeLimit`]).
    pub fn is_limit(&self) -> bool {
        matches!(
            self,
            SolveError::Game(GameError::StateLimit { .. } | GameError::MemoryLimit { .. })
                | SolveError::Bdd(bdd::BddError::NodeLimit { .. })
        )
    }
}

impl From<SolveError> for CliError {
    fn from(e: SolveError) -> CliError {
        match e {
            SolveError::Game(g) => CliError::Game(g),
            SolveError::Bdd(b) => CliError::Bdd(b),
        }
    }
}

/// Solves `spec` with `backend`; returns the solution and the backend that gave it
/// (never `Auto`).
pub fn solve(
    spec: &Spec,
    backend: Backend,
    opts: &SolveOptions,
) -> Result<(Solution, Backend), SolveError> {
    match backend {
        Backend::Explicit => Ok((game::solve(spec, opts)?, Backend::Explicit)),
        Backend::Bdd => Ok((bdd::solve(spec, opts)?, Backend::Bdd)),
        Backend::Auto => {
            if opts.strategy || opts.counter_strategy {
                return Ok((game::solve(spec, opts)?, Backend::Explicit));
            }
            let small = SolveOptions {
                max_states: opts.max_states.min(AUTO_MAX_STATES),
                max_graph_bytes: opts.max_graph_bytes.min(AUTO_MAX_GRAPH_BYTES),
                ..opts.clone()
            };
            match game::solve(spec, &small) {
                Ok(sol) => Ok((sol, Backend::Explicit)),
                Err(GameError::StateLimit { .. } | GameError::MemoryLimit { .. })
                | Err(GameError::Unsupported(_)) => Ok((bdd::solve(spec, opts)?, Backend::Bdd)),
                Err(e @ GameError::TimeLimit { .. }) => Err(e.into()),
            }
        }
    }
}
