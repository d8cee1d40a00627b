//! Why a task cannot be done: a minimal unrealizable core of the spec's own lines,
//! verified by fresh solves, and the environment's winning play told in symbol names;
//! for realizable specs, whether they are realizable only because the environment
//! cannot play (`vacuity`).

pub mod lines;
pub mod minimise;
pub mod oracle;
pub mod render;
pub mod story;
pub mod vacuity;

use crate::game::{self, Deadline, GameError, SolveOptions};
use crate::spec::Spec;
use lines::{candidates, with_only, Candidate};
use oracle::{FreshSolve, Oracle, ReusedGame};
use std::time::Duration;
use std::time::Instant;

/// How to explain.
#[derive(Clone, Debug)]
pub struct ExplainOptions {
    /// Semantics and limits of every solve.
    pub solve: SolveOptions,
    /// Also let the system lines a program generated (e.g. the skill encoding's
    /// preconditions) belong to the core.
    pub include_generated: bool,
}

/// Why an explanation could not be given.
#[derive(Debug, thiserror::Error)]
pub enum ExplainError {
    /// A solve stopped at a limit.
    #[error(transparent)]
    Game(#[from] GameError),
    /// The spec is realizable: there is nothing to explain.
    #[error("the spec is realizable")]
    Realizable,
    /// A core failed its verification (a solver bug: please report the spec).
    #[error("the core found failed its verification: {0}")]
    Unverified(String),
    /// The caller's solver could not answer (its message; `limit`: a resource limit).
    #[error("{message}")]
    Solver {
        /// What went wrong, worded for the user.
        message: String,
        /// Whether a resource limit stopped it.
        limit: bool,
    },
}

/// Decides realizability of a (sub-)spec: the backend the caller chose (the explicit
/// solver, BDDs, or a choice between them).
pub trait Solver: Sync {
    /// Whether `spec` is realizable under `opts`.
    fn realizable(&self, spec: &Spec, opts: &SolveOptions) -> Result<bool, ExplainError>;
}

/// The explicit solver (`game::solve`).
pub struct Explicit;

impl Solver for Explicit {
    fn realizable(&self, spec: &Spec, opts: &SolveOptions) -> Result<bool, ExplainError> {
        Ok(game::solve(spec, opts)?.realizable)
    }
}

/// A minimal unrealizable core.
#[derive(Clone, Debug)]
pub struct Core {
    /// Every line that could belong to a core.
    pub candidates: Vec<Candidate>,
    /// The core's lines, indices into `candidates`, in spec order.
    pub lines: Vec<usize>,
    /// Games solved while minimising (verification not counted).
    pub solves: usize,
    /// Whether one explored game was restricted per question (else fresh solves).
    pub reused_game: bool,
    /// Games solved to verify the core.
    pub verification_solves: usize,
    /// Seconds of the whole search and verification.
    pub seconds: f64,
}

impl Core {
    /// The spec with only the core's candidate lines (every other line kept).
    pub fn spec(&self, spec: &Spec) -> Spec {
        with_only(spec, &self.candidates, &self.keep())
    }

    fn keep(&self) -> Vec<bool> {
        let mut keep = vec![false; self.candidates.len()];
        for &i in &self.lines {
            keep[i] = true;
        }
        keep
    }
}

/// The explored game may be this many times the spec's own before per-question fresh
/// solves are used instead (it holds every sub-spec's game).
const REUSE_GROWTH: usize = 16;

/// The reused game may always have this many states, whatever the spec's own size.
const REUSE_FLOOR: usize = 200_000;

/// The explicit game of the whole spec is tried up to this many states; a larger spec
/// is answered by the caller's solver alone (no reused game, no explicit play).
pub const EXPLICIT_STATES: usize = 1_000_000;

/// ... and this many bytes of graph (the explicit solver's games that answer in a
/// second or two stay well below it).
pub const EXPLICIT_BYTES: usize = 512 << 20;

/// ... and this long: past it the caller's solver (BDDs on large games) answers.
pub const EXPLICIT_SLICE: Duration = Duration::from_secs(2);

/// Exploring the reused game may take this many times the spec's own solve (at least
/// half a second).
const REUSE_PROBE: f64 = 20.0;

/// The reused game when it pays: explored within [`REUSE_GROWTH`] times the spec's own
/// states and [`REUSE_PROBE`] times its solve time, and answering the first question
/// (every candidate kept, known unrealizable) in at most twice the spec's own solve
/// (else each question is answered by a fresh solve, which is then cheaper).
fn reused<'a>(
    spec: &Spec,
    cands: &'a [Candidate],
    quick: &SolveOptions,
    states: usize,
    seconds: f64,
) -> Result<Option<ReusedGame<'a>>, ExplainError> {
    let budget = quick
        .max_states
        .min((states * REUSE_GROWTH).max(REUSE_FLOOR));
    let probe_limit = Duration::from_secs_f64((seconds * REUSE_PROBE).max(0.5));
    let user = quick.deadline;
    let probe_opts = SolveOptions {
        deadline: Some(Deadline::after(Instant::now(), probe_limit).sooner(user)),
        ..quick.clone()
    };
    let game = match ReusedGame::new(spec, cands, &probe_opts, budget, quick) {
        Ok(g) => g,
        Err(GameError::TimeLimit { .. }) if !crate::game::past(user) => None,
        Err(e) => return Err(e.into()),
    };
    let Some(mut game) = game else {
        return Ok(None);
    };
    let t = Instant::now();
    let unrealizable = game.unrealizable(&vec![true; cands.len()])?;
    let pays = unrealizable && t.elapsed().as_secs_f64() <= 2.0 * seconds + 0.001;
    Ok(pays.then_some(game))
}

/// A minimal unrealizable core of `spec`, verified: unrealizable with only its lines,
/// realizable with any one of them dropped. Questions go to one reused explicit game
/// when the spec's game fits [`EXPLICIT_STATES`] and reuse pays, else to `solver`;
/// the verification always to `solver`.
pub fn unrealizable_core(
    spec: &Spec,
    opts: &ExplainOptions,
    solver: &dyn Solver,
) -> Result<Core, ExplainError> {
    let start = Instant::now();
    let quick = SolveOptions {
        strategy: false,
        counter_strategy: false,
        ..opts.solve.clone()
    };
    let probe = SolveOptions {
        max_states: quick.max_states.min(EXPLICIT_STATES),
        max_graph_bytes: quick.max_graph_bytes.min(EXPLICIT_BYTES),
        deadline: Some(Deadline::after(start, EXPLICIT_SLICE).sooner(quick.deadline)),
        ..quick.clone()
    };
    let cands = candidates(spec, opts.include_generated);
    let whole = match game::solve(spec, &probe) {
        Ok(w) => Some(w),
        Err(
            GameError::StateLimit { .. }
            | GameError::MemoryLimit { .. }
            | GameError::Unsupported(_),
        ) => None,
        Err(GameError::TimeLimit { .. }) if !crate::game::past(quick.deadline) => None,
        Err(e) => return Err(e.into()),
    };
    let realizable = match &whole {
        Some(w) => w.realizable,
        None => solver.realizable(spec, &quick)?,
    };
    if realizable {
        return Err(ExplainError::Realizable);
    }
    let game = match &whole {
        Some(w) => {
            let seconds = w.stats.build_seconds + w.stats.solve_seconds;
            reused(spec, &cands, &quick, w.stats.states, seconds)?
        }
        None => None,
    };
    let (lines, solves, reused_game) = match game {
        Some(mut game) => {
            let core = minimise::minimal_core(cands.len(), &mut game)?;
            (core, game.solves(), true)
        }
        None => {
            let mut fresh = FreshSolve::new(spec, &cands, solver, &quick);
            let core = minimise::minimal_core(cands.len(), &mut fresh)?;
            (core, fresh.solves(), false)
        }
    };
    let verification_solves = verify(spec, &cands, &lines, solver, &quick)?;
    Ok(Core {
        candidates: cands,
        lines,
        solves,
        reused_game,
        verification_solves,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Checks by fresh solves that `core` is unrealizable and that dropping any one of its
/// lines makes it realizable; returns the solves made.
pub fn verify(
    spec: &Spec,
    cands: &[Candidate],
    core: &[usize],
    solver: &dyn Solver,
    opts: &SolveOptions,
) -> Result<usize, ExplainError> {
    let mut fresh = FreshSolve::new(spec, cands, solver, opts);
    let mut keep = vec![false; cands.len()];
    for &i in core {
        keep[i] = true;
    }
    if !fresh.unrealizable(&keep)? {
        return Err(ExplainError::Unverified(
            "the core alone is realizable".into(),
        ));
    }
    for &i in core {
        keep[i] = false;
        if fresh.unrealizable(&keep)? {
            return Err(ExplainError::Unverified(format!(
                "the core stays unrealizable without its line {}",
                i + 1
            )));
        }
        keep[i] = true;
    }
    Ok(fresh.solves())
}
