//! Choosing the solver: `--backend explicit|bdd|auto`.
//!
//! `auto` first tries the explicit solver on a small exploration budget (games with few
//! reachable states, such as those built from skills, are solved there in milliseconds);
//! a spec whose reachable graph outgrows the budget goes to the BDD solver if its safety
//! sections translate into BDDs within a probe store (grids, counters: the classic
//! benchmark families), else back to the explicit solver without that budget (large
//! skill games, where BDDs blow up), and to the BDD solver after all if that graph
//! outgrows the state or memory budget.

use super::CliError;
use crate::bdd;
use crate::game::{self, Deadline, GameError, Solution, SolveOptions};
use crate::solution::past;
use crate::spec::Spec;
use std::time::{Duration, Instant};

/// Which solver answers.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Backend {
    /// The explicit-state solver (graph of reachable states).
    #[default]
    Explicit,
    /// The symbolic (BDD) solver.
    Bdd,
    /// Explicit on a small budget, BDD beyond it when the BDD translation is
    /// tractable, else explicit.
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

/// Graph bytes the explicit solver may use under `auto` before the BDD solver is
/// considered: 2 MiB, about 110 000 edges, explored in some 20-50 ms. Every skill game
/// up to pickplace_3x6 (2 400 states, 1 MB) fits; the classic families pass it within
/// their first thousands of states. 16 MiB cost moving_obstacle_12x12 1.2 s before the
/// BDD solver's 0.8 s.
pub const AUTO_MAX_GRAPH_BYTES: usize = 2 << 20;

/// How long `auto` lets [`bdd::LayoutProbe`] probe the BDD translation after an
/// explicit round ran out of its budget, as a multiple of the time that round took:
/// the two backends take turns (`solve_auto`), so whichever answers, the other's
/// tries cost a bounded multiple of its time. The probe is decided by nodes (a
/// translation that fits the probe store is tractable) and the time only stops
/// translations that crawl (skill games: pickplace_4x8 does not translate within
/// 1 Mi nodes in 12 s), so the slice scales with how fast this machine is right now.
pub const AUTO_BDD_PROBE_FACTOR: u32 = 8;

/// The shortest and longest BDD probe of one `auto` round, whatever the explicit
/// round took.
pub const AUTO_BDD_PROBE_RANGE: (Duration, Duration) =
    (Duration::from_millis(100), Duration::from_secs(30));

/// How much each `auto` round multiplies the explicit solver's state and graph
/// budgets by: geometric, so the rounds before the last cost at most a seventh of it.
pub const AUTO_ROUND_GROWTH: usize = 8;

/// Seconds of `auto`'s first explicit round, growing [`AUTO_ROUND_GROWTH`]-fold with
/// each round but the last (which has only the user's limit). A first round normally
/// reaches its state or graph budget in 20-50 ms; one whose states each take long to
/// expand passes this first (cinderella_n8_k3_c10_b7, 6 435 environment moves per
/// state, took 21 s to reach 20 000 states while the BDD solver answers in 0.07 s),
/// and the BDD probe gets its turn.
pub const AUTO_FIRST_ROUND_TIME: Duration = Duration::from_millis(250);

/// Graph bytes the explicit solver may use under `auto` in its last round: skill games
/// fit in far less; a spec whose graph grows past it goes to the BDD solver (genbuf_8
/// and up: the explicit graph passes 2 GB within a minute, BDDs answer in seconds).
pub const AUTO_EXPLICIT_BYTES: usize = 1 << 30;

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
                | SolveError::Bdd(
                    bdd::BddError::NodeLimit { .. } | bdd::BddError::StateLimit { .. }
                )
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

/// A solution, the backend that gave it (never `Auto`), and from the BDD backend,
/// when asked, the sizes of both winning regions.
#[derive(Debug)]
pub struct Solved {
    /// The answer.
    pub solution: Solution,
    /// Who answered.
    pub used: Backend,
    /// From the BDD backend with `regions`: the winning regions' sizes.
    pub regions: Option<bdd::Regions>,
}

/// Solves `spec` with `backend`; returns the solution and the backend that gave it
/// (never `Auto`).
pub fn solve(
    spec: &Spec,
    backend: Backend,
    opts: &SolveOptions,
) -> Result<(Solution, Backend), SolveError> {
    solve_detailed(spec, backend, opts, false).map(|s| (s.solution, s.used))
}

/// [`solve`]; with `regions`, a BDD solve also counts both winning regions (the
/// complete fixpoint, no early stop, plus a reachability pass).
pub fn solve_detailed(
    spec: &Spec,
    backend: Backend,
    opts: &SolveOptions,
    regions: bool,
) -> Result<Solved, SolveError> {
    let by_bdd_in = |layout: Option<bdd::Layout>| -> Result<Solved, SolveError> {
        let o = SolveOptions {
            regions: opts.regions || regions,
            ..opts.clone()
        };
        let (solution, regions) = match layout {
            Some(l) => bdd::solve_regions_in(spec, &o, l)?,
            None => bdd::solve_regions(spec, &o)?,
        };
        Ok(Solved {
            solution,
            used: Backend::Bdd,
            regions,
        })
    };
    let by_bdd = || by_bdd_in(None);
    let explicit = |o: &SolveOptions| -> Result<Solved, GameError> {
        Ok(Solved {
            solution: game::solve(spec, o)?,
            used: Backend::Explicit,
            regions: None,
        })
    };
    match backend {
        Backend::Explicit => Ok(explicit(opts)?),
        Backend::Bdd => by_bdd(),
        Backend::Auto => solve_auto(spec, opts, &by_bdd_in, &explicit),
    }
}

/// `auto`: the explicit solver and a probe of the BDD translation take turns, the
/// explicit budget growing [`AUTO_ROUND_GROWTH`]-fold per round from
/// [`AUTO_MAX_STATES`], [`AUTO_MAX_GRAPH_BYTES`] and [`AUTO_FIRST_ROUND_TIME`] up to
/// [`AUTO_EXPLICIT_BYTES`] (the last round has no time slice of its own), and
/// each probe getting [`AUTO_BDD_PROBE_FACTOR`] times the round's explicit time. The
/// first backend to answer (explicit) or to look tractable (the BDD solver then
/// solves from the probe's order) wins; after the last round the BDD solver gets
/// the spec. Both backends extract strategies and counter-strategies (the BDD one
/// enumerating only the states they reach), so the choice does not depend on what
/// was asked.
fn solve_auto(
    spec: &Spec,
    opts: &SolveOptions,
    by_bdd_in: &dyn Fn(Option<bdd::Layout>) -> Result<Solved, SolveError>,
    explicit: &dyn Fn(&SolveOptions) -> Result<Solved, GameError>,
) -> Result<Solved, SolveError> {
    let (mut states, mut bytes) = (AUTO_MAX_STATES, AUTO_MAX_GRAPH_BYTES);
    let mut seconds = AUTO_FIRST_ROUND_TIME;
    // `None` once the probe found every order too large: the rounds go on unprobed.
    let mut probe = Some(bdd::LayoutProbe::default());
    loop {
        let last = bytes >= AUTO_EXPLICIT_BYTES;
        let t = Instant::now();
        let round = SolveOptions {
            max_states: if last {
                opts.max_states
            } else {
                opts.max_states.min(states)
            },
            max_graph_bytes: opts.max_graph_bytes.min(bytes.min(AUTO_EXPLICIT_BYTES)),
            deadline: if last {
                opts.deadline
            } else {
                Some(Deadline::after(t, seconds).sooner(opts.deadline))
            },
            ..opts.clone()
        };
        match explicit(&round) {
            Ok(s) => return Ok(s),
            Err(GameError::StateLimit { .. } | GameError::MemoryLimit { .. }) => {}
            Err(GameError::Unsupported(_)) => return by_bdd_in(None),
            // The round's own slice passed, not the user's limit (the last round has
            // only the user's).
            Err(GameError::TimeLimit { .. }) if !past(opts.deadline) => {}
            Err(e @ GameError::TimeLimit { .. }) => return Err(e.into()),
        }
        // The user's own budget was the limit: a larger round would stop there too.
        if last
            || (round.max_states == opts.max_states
                && round.max_graph_bytes == opts.max_graph_bytes)
        {
            return by_bdd_in(None);
        }
        if let Some(p) = probe.as_mut() {
            let (lo, hi) = AUTO_BDD_PROBE_RANGE;
            let slice = (t.elapsed() * AUTO_BDD_PROBE_FACTOR).clamp(lo, hi);
            // A translation cut after `cut` would be cut again by a slice no longer.
            if p.cut_after().is_none_or(|cut| slice > cut) {
                let until = Deadline::after(Instant::now(), slice).sooner(opts.deadline);
                match p.run(spec, Some(until)) {
                    Ok(bdd::Verdict::Tractable(layout)) => return by_bdd_in(Some(layout)),
                    Ok(bdd::Verdict::OutOfTime) => {}
                    Ok(bdd::Verdict::Intractable) | Err(_) => probe = None,
                }
            }
        }
        // A passed deadline ends the next explicit round at once, with its error.
        states = states.saturating_mul(AUTO_ROUND_GROWTH);
        bytes = bytes.saturating_mul(AUTO_ROUND_GROWTH);
        seconds = seconds.saturating_mul(AUTO_ROUND_GROWTH as u32);
    }
}
