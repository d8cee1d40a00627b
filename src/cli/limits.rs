//! The resource limits every long command takes (`--max-states`, `--max-memory`,
//! `--time-limit`), flattened into each command's arguments, and the exit code they end
//! with.

use super::CliError;
use crate::game::{Deadline, GameError, SolveOptions, DEFAULT_MAX_GRAPH_BYTES, DEFAULT_MAX_STATES};
use std::time::{Duration, Instant};

/// Exit code when a resource limit (`--max-states`, `--max-memory`, `--time-limit`)
/// stopped the work; what was finished before is kept (printed or written).
pub const EXIT_LIMIT: i32 = 3;

/// `--max-states`, `--max-memory` and `--time-limit`.
#[derive(clap::Args, Debug, Clone)]
pub struct Limits {
    /// Stop beyond this many explored states.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_STATES,
          allow_hyphen_values = true, value_parser = parse_count)]
    pub max_states: usize,
    /// Memory budget in MiB of the explicit game graph or of the BDD node store; the
    /// solver stops with a clear message beyond it instead of being killed for running
    /// out of memory.
    #[arg(long, value_name = "MIB", default_value_t = DEFAULT_MAX_GRAPH_BYTES >> 20,
          allow_hyphen_values = true, value_parser = parse_count)]
    pub max_memory: usize,
    /// Stop after this many seconds of the whole command (results finished before are
    /// kept).
    #[arg(long, value_name = "SECS", allow_hyphen_values = true, value_parser = parse_seconds)]
    pub time_limit: Option<f64>,
}

/// The longest time limit accepted, in seconds (some 30,000 years).
pub const MAX_SECONDS: f64 = 1e12;

/// Parses a number of seconds in (0, [`MAX_SECONDS`]).
pub fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v > 0.0 && v.is_finite() && v < MAX_SECONDS => Ok(v),
        Ok(v) if v.is_finite() && v >= MAX_SECONDS => Err(format!(
            "'{s}' seconds is more than the largest limit, {MAX_SECONDS:e}"
        )),
        Ok(_) => Err(format!("'{s}' is not a positive number of seconds")),
        Err(_) => Err(format!("'{s}' is not a number of seconds")),
    }
}

/// Parses a count of at least one (runs, steps).
pub fn parse_positive(s: &str) -> Result<usize, String> {
    match parse_count(s)? {
        0 => Err(format!("'{s}' is zero; it must be 1 or more")),
        v => Ok(v),
    }
}

/// Parses a count in `lo..=hi`, naming the range when it is outside.
pub fn parse_count_in(s: &str, lo: usize, hi: usize) -> Result<usize, String> {
    let v = parse_count(s)?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!("'{s}' is outside {lo}..={hi}"))
    }
}

/// Parses a seed or other 64-bit whole number, 0 or more.
pub fn parse_u64(s: &str) -> Result<u64, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if v < 0 => Err(format!("'{s}' is negative; it must be 0 or more")),
        Ok(v) => u64::try_from(v).map_err(|_| format!("'{s}' is more than {}", u64::MAX)),
        Err(_) => Err(format!("'{s}' is not a whole number")),
    }
}

/// Parses a count: a whole number, 0 or more.
pub fn parse_count(s: &str) -> Result<usize, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if v < 0 => Err(format!("'{s}' is negative; a count is 0 or more")),
        Ok(v) => usize::try_from(v).map_err(|_| format!("'{s}' is too large")),
        Err(_) => Err(format!("'{s}' is not a whole number")),
    }
}

impl Limits {
    /// The deadline of a command that started at `start`, if `--time-limit` was given.
    pub fn deadline(&self, start: Instant) -> Option<Deadline> {
        self.time_limit
            .map(|s| Deadline::after(start, Duration::from_secs_f64(s)))
    }

    /// Solver options with these limits (and the deadline of a command started at
    /// `start`); the other options are the defaults.
    pub fn solve_options(&self, start: Instant) -> SolveOptions {
        SolveOptions {
            max_states: self.max_states,
            max_graph_bytes: self.max_memory.saturating_mul(1 << 20),
            deadline: self.deadline(start),
            ..SolveOptions::default()
        }
    }
}

/// Whether a solver error is one of the resource limits (ends with [`EXIT_LIMIT`]).
pub fn is_limit(e: &GameError) -> bool {
    matches!(
        e,
        GameError::StateLimit { .. } | GameError::MemoryLimit { .. } | GameError::TimeLimit { .. }
    )
}

/// The exit code for an error: [`EXIT_LIMIT`] for resource limits, else
/// [`super::EXIT_ERROR`].
pub fn exit_code(e: &CliError) -> i32 {
    match e {
        CliError::Game(g) if is_limit(g) => EXIT_LIMIT,
        CliError::Bdd(
            crate::bdd::BddError::NodeLimit { .. } | crate::bdd::BddError::StateLimit { .. },
        ) => EXIT_LIMIT,
        _ => super::EXIT_ERROR,
    }
}
