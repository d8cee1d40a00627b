//! Why a task cannot be done: a minimal unrealizable core of the spec's own lines,
//! verified by fresh solves, and the environment's winning play told in symbol names;
//! for realizable specs, whether they are realizable only because the environment
//! cannot play (`vacuity`).

pub mod lines;
pub mod minimise;
pub mod oracle;
pub mod story;
pub mod vacuity;

use crate::game::{self, GameError, SolveOptions};
use crate::spec::Spec;
use lines::{candidates, with_only, Candidate};
use oracle::{FreshSolve, Oracle, ReusedGame};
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

/// A minimal unrealizable core of `spec`, verified: unrealizable with only its lines,
/// realizable with any one of them dropped.
pub fn unrealizable_core(spec: &Spec, opts: &ExplainOptions) -> Result<Core, ExplainError> {
    let start = Instant::now();
    let quick = SolveOptions {
        strategy: false,
        counter_strategy: false,
        ..opts.solve.clone()
    };
    let whole = game::solve(spec, &quick)?;
    if whole.realizable {
        return Err(ExplainError::Realizable);
    }
    let cands = candidates(spec, opts.include_generated);
    let budget = opts
        .solve
        .max_states
        .min((whole.stats.states * REUSE_GROWTH).max(REUSE_FLOOR));
    let (lines, solves, reused_game) = match ReusedGame::new(spec, &cands, &quick, budget)? {
        Some(mut game) => {
            let core = minimise::minimal_core(cands.len(), &mut game)?;
            (core, game.solves(), true)
        }
        None => {
            let mut fresh = FreshSolve::new(spec, &cands, &quick);
            let core = minimise::minimal_core(cands.len(), &mut fresh)?;
            (core, fresh.solves(), false)
        }
    };
    let verification_solves = verify(spec, &cands, &lines, &quick)?;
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
    opts: &SolveOptions,
) -> Result<usize, ExplainError> {
    let mut fresh = FreshSolve::new(spec, cands, opts);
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
