//! Repair of unrealizable tasks by new skills (paper section 6.1): the candidate skills
//! of Algorithm 1, the paper's enumeration over their combinations as a baseline, and
//! the SAT-guided search that replaces it.
//!
//! [`repair`] runs the whole pipeline: the task's own game (is it unrealizable? which
//! skills lead into dead ends, A_n.o.t.?), the candidates ([`candidates`]), one game
//! with every candidate in it ([`game`]), the search ([`sat`] or [`enumerate`]) and,
//! for every repair found, an independent verification ([`suggestion`]) before it is
//! reported.

pub mod candidates;
pub mod count;
pub mod describe;
pub mod enumerate;
pub mod game;
mod index;
pub mod sat;
pub mod suggestion;
pub mod synthesis;

pub use suggestion::{Suggestion, Verification};

use crate::game::{GameError, SolveOptions};
use crate::skills::predicates::ground;
use crate::skills::{EncodeError, Predicate, Skill, SkillModel};
use candidates::CandidateSpace;
use count::Shape;
use describe::Describer;
use game::{candidate_names, RepairGame};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Why a repair could not be done.
#[derive(Debug, thiserror::Error)]
pub enum RepairError {
    /// The model, the predicates or the task could not be encoded.
    #[error("{0}")]
    Encode(#[from] EncodeError),
    /// A solve could not finish before the search began (a resource limit).
    #[error("{0}")]
    Game(#[from] GameError),
    /// The SAT solver failed.
    #[error("SAT solver: {0}")]
    Sat(String),
    /// A repair the search found did not pass the independent verification (a bug:
    /// it is reported instead of the suggestion).
    #[error("a repair failed verification: {0}")]
    Unverified(String),
    /// The caller stopped the run (e.g. its output could not be written).
    #[error("{0}")]
    Stopped(String),
    /// As many suggestions as asked for were reported (not an error to the caller:
    /// the run ends with what it found).
    #[error("the number of suggestions asked for was reached")]
    Enough,
}

/// How to search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The SAT-guided search: every minimal repair up to the size limit.
    #[default]
    Sat,
    /// Algorithm 1: every combination solved.
    Enumerate,
    /// Synthesis-based repair (section 6.2, Algorithm 2 with precondition relaxation).
    Synthesis,
}

impl Method {
    /// Its name on the command line and in output.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sat => "sat",
            Method::Enumerate => "enumerate",
            Method::Synthesis => "synthesis",
        }
    }
}

/// What to repair: a skill model and a task over it.
#[derive(Clone, Copy, Debug)]
pub struct Problem<'a> {
    /// The skill model.
    pub model: &'a SkillModel,
    /// The task's predicates (possibly none).
    pub predicates: &'a [Predicate],
    /// The task, `.structuredslugs` text.
    pub task: &'a str,
    /// The task's file name, for errors.
    pub file: &'a str,
}

/// Options of a repair run.
#[derive(Clone, Debug)]
pub struct RepairOptions {
    /// The search.
    pub method: Method,
    /// At most this many new skills per suggestion (Algorithm 1's n_new-skills).
    pub max_new: usize,
    /// Demand a candidate built from A_n.o.t. in every suggestion (Algorithm 1's
    /// restriction; the SAT search does not need it).
    pub not_first: bool,
    /// Semantics and limits of every solve (the deadline bounds the whole run).
    pub solve: SolveOptions,
    /// Verify every suggestion before reporting it. The command line always does;
    /// benchmarks of the search alone turn it off (then `verified` is all zeros).
    pub verify: bool,
    /// Stop once this many suggestions are reported (the search is then not complete).
    pub max_suggestions: Option<usize>,
    /// Extra skills of the synthesis method.
    pub extra_skills: usize,
}

/// The sizes of the search space, known before the search starts.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Space {
    /// |Σ⁺|.
    pub effects: usize,
    /// Distinct precondition sets.
    pub precondition_sets: usize,
    /// Candidate skills.
    pub candidates: usize,
    /// A_n.o.t.: skills running where the environment's move leaves no reply.
    pub dead_end_skills: Vec<String>,
    /// Candidates built from A_n.o.t.'s preconditions (all candidates when A_n.o.t. is
    /// empty, as the paper searched then).
    pub not_candidates: usize,
    /// Factors whose "no symbol" is a value of Σ⁺ (gaps).
    pub gap_factors: Vec<String>,
    /// The combinations Algorithm 1 tries (saturated at u64::MAX).
    pub combinations: u64,
    /// States of the game with every candidate (with `max_new` 0, the task's own game:
    /// no candidate can be switched on, so none is built in).
    pub game_states: usize,
    /// Choice nodes of that game.
    pub game_choices: usize,
    /// Seconds to build that game.
    pub game_seconds: f64,
}

/// Work done so far.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Progress {
    /// Games solved in the search (the base solve and verifications not counted).
    pub game_solves: u64,
    /// SAT solver calls.
    pub sat_calls: u64,
    /// Tries proposed by the exact bitset search over the SAT clauses (for at most two
    /// candidates per try) instead of a SAT call.
    pub proposals: u64,
    /// Cuts learned.
    pub cuts: u64,
    /// Candidates in all cuts together.
    pub cut_candidates: u64,
    /// Minimal repairs found as siblings of another (`sat`), without a search.
    pub siblings: u64,
    /// Combinations tried (enumeration).
    pub tried: u64,
    /// Suggestions reported.
    pub suggestions: u64,
    /// Suggestions that failed verification and were not reported (synthesis: what a
    /// repaired game's strategy uses, written as skills, may not be enough).
    pub unverified: u64,
}

impl Progress {
    /// Takes the SAT search's counts.
    fn count_sat(&mut self, c: &sat::SatCounts) {
        self.game_solves = c.solves;
        self.sat_calls = c.sat_calls;
        self.proposals = c.proposals;
        self.cuts = c.cuts;
        self.cut_candidates = c.cut_candidates;
        self.siblings = c.siblings;
    }
}

/// What a run tells its caller as it goes.
pub enum Event<'a> {
    /// The search space, before the search.
    Space(&'a Space),
    /// Work done (after every try).
    Progress(&'a Progress),
    /// A verified suggestion.
    Suggestion(&'a Suggestion),
}

/// The end of a run that searched.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The method.
    pub method: Method,
    /// The size limit n.
    pub max_new: usize,
    /// Whether Algorithm 1's restriction was on.
    pub not_first: bool,
    /// The search space.
    pub space: Space,
    /// The work done.
    pub progress: Progress,
    /// Suggestions reported (minimal repairs for `sat`, working combinations for
    /// `enumerate`).
    pub suggestions: usize,
    /// Minimal repairs found (`sat`: every suggestion is one; `enumerate` does not
    /// know which of its combinations are minimal).
    pub minimal_repairs: Option<usize>,
    /// The combinations Algorithm 1 tries that work (the paper's Table 2 count), when
    /// known: counted from the minimal repairs for `sat`, solved for `enumerate`.
    pub working_combinations: Option<u64>,
    /// Sets of 1 to n candidates that work, when known (`sat` only).
    pub working_up_to_n: Option<u64>,
    /// Whether the search finished: then the suggestions are all there are.
    pub complete: bool,
    /// When it did not finish: why.
    pub stopped: Option<String>,
    /// Seconds of the whole run.
    pub seconds: f64,
}

/// The answer of a run.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// The task is realizable without new skills: nothing to repair.
    Realizable,
    /// The search ran.
    Searched(Box<Summary>),
}

fn saturate(v: u128) -> u64 {
    u64::try_from(v).unwrap_or(u64::MAX)
}

/// What the run knows once the repair game is built.
struct Setup {
    space: CandidateSpace,
    skills: Vec<Skill>,
    /// Per candidate, the index of its class's cover in the repair game.
    cover: Vec<usize>,
    first: Vec<usize>,
    info: Space,
    game: RepairGame,
    base: game::Attempt,
}

/// The task's own game, the candidates and the repair game; `None` when the task is
/// realizable as it is.
fn set_up(problem: &Problem<'_>, opts: &RepairOptions) -> Result<Option<Setup>, RepairError> {
    let Problem {
        model,
        predicates,
        task,
        file,
    } = *problem;
    let own = RepairGame::build(model, &[], &[], predicates, task, file, &opts.solve)?;
    let own_try = own.solve(&[])?;
    if own_try.realizable {
        return Ok(None);
    }
    let gaps = own.gaps(model);
    let space = CandidateSpace::new(model, &gaps);
    let m = space.len();
    let names = candidate_names(model, task, m + space.effects.len());
    let skills: Vec<Skill> = (0..m).map(|c| space.skill(model, c, &names[c])).collect();
    // Each class's cover follows the candidates, as candidate m + e (an effect no
    // candidate has gets none, and no index is skipped: covers are numbered densely).
    let mut all = skills.clone();
    let mut cover: Vec<usize> = Vec::with_capacity(m);
    let mut class_index: Vec<Option<usize>> = vec![None; space.effects.len()];
    for e in 0..space.effects.len() {
        if let Some(skill) = space.class_skill(model, e, &names[m + e]) {
            class_index[e] = Some(all.len());
            all.push(skill);
        }
    }
    for c in 0..m {
        cover.push(class_index[space.candidates[c].effect].unwrap_or(c));
    }
    for i in m..all.len() {
        cover.push(i);
    }
    let dead = &own_try.dead_end_skills;
    let mut first = space.with_preconditions_of(dead);
    if first.is_empty() {
        first = (0..space.len()).collect();
    }
    let dead_end_skills = dead
        .iter()
        .map(|&k| own.skill_name(k).to_string())
        .collect();
    let t = Instant::now();
    // With no new skill allowed, nothing is switched on: the task's own game serves.
    let game = if opts.max_new == 0 {
        own
    } else {
        RepairGame::build(model, &all, &cover, predicates, task, file, &opts.solve)?
    };
    let game_seconds = t.elapsed().as_secs_f64();
    let base = game.solve(&[])?;
    let info = Space {
        effects: space.effects.len(),
        precondition_sets: space.preconditions.len(),
        candidates: space.len(),
        dead_end_skills,
        not_candidates: first.len(),
        gap_factors: (0..gaps.len())
            .filter(|&f| gaps[f])
            .map(|f| model.factors[f].name.clone())
            .collect(),
        combinations: saturate(enumerate::combinations(
            space.len(),
            opts.max_new,
            first.len(),
        )),
        game_states: game.graph.n_states(),
        game_choices: game.graph.n_choices(),
        game_seconds,
    };
    Ok(Some(Setup {
        space,
        skills,
        cover,
        first,
        info,
        game,
        base,
    }))
}

/// Suggestions verified at a time, per thread of the pool: verification solves each
/// repaired task from scratch, and a batch shares the threads.
const VERIFY_BATCH_PER_THREAD: usize = 4;

/// Turns the sets the search finds into verified suggestions: a batch at a time,
/// verified in parallel, reported in the order found.
struct Reporter<'a, 'e> {
    problem: &'a Problem<'a>,
    opts: &'a RepairOptions,
    setup: &'a Setup,
    describer: Describer<'a>,
    start: Instant,
    /// Found, not yet verified.
    pending: Vec<Vec<usize>>,
    /// Found and reported.
    found: Vec<Vec<usize>>,
    progress: Progress,
    on: &'e mut dyn FnMut(Event<'_>) -> Result<(), RepairError>,
}

impl Reporter<'_, '_> {
    /// Takes a set the search found; verifies and reports a full batch.
    fn found(&mut self, set: &[usize]) -> Result<(), RepairError> {
        self.pending.push(set.to_vec());
        if self.pending.len() >= VERIFY_BATCH_PER_THREAD * rayon::current_num_threads() {
            self.flush()?;
        }
        Ok(())
    }

    /// Verifies the pending sets (in parallel) and reports them in order; `Enough`
    /// once as many as asked for are reported.
    fn flush(&mut self) -> Result<(), RepairError> {
        let (problem, opts, setup) = (self.problem, self.opts, self.setup);
        let sets = std::mem::take(&mut self.pending);
        let skills_of = |set: &[usize]| -> Vec<Skill> {
            set.iter().map(|&c| setup.skills[c].clone()).collect()
        };
        let verified: Vec<Result<Verification, RepairError>> = sets
            .par_iter()
            .map(|set| {
                if !opts.verify {
                    return Ok(Verification::default());
                }
                suggestion::verify(
                    problem.model,
                    &skills_of(set),
                    problem.predicates,
                    problem.task,
                    problem.file,
                    &opts.solve,
                )
            })
            .collect();
        for (set, verified) in sets.into_iter().zip(verified) {
            self.progress.suggestions += 1;
            let s = Suggestion {
                index: self.progress.suggestions as usize,
                method: opts.method.name().to_string(),
                skills: skills_of(&set),
                candidates: set.clone(),
                words: set
                    .iter()
                    .map(|&c| self.describer.candidate(&setup.space, c))
                    .collect(),
                preconditions_added: Vec::new(),
                outcomes_removed: Vec::new(),
                spec_lines: Vec::new(),
                repaired_spec: None,
                verified: verified?,
                seconds: self.start.elapsed().as_secs_f64(),
            };
            (self.on)(Event::Suggestion(&s))?;
            self.found.push(set);
            if self
                .opts
                .max_suggestions
                .is_some_and(|k| self.found.len() >= k)
            {
                return Err(RepairError::Enough);
            }
        }
        Ok(())
    }

    /// Reports the work done so far.
    fn progress(&mut self) -> Result<(), RepairError> {
        (self.on)(Event::Progress(&self.progress))
    }
}

/// How a search ended: what stopped it (none: it finished), and the working
/// combinations it solved (enumeration).
type SearchEnd = (Option<String>, Option<u64>);

/// A search's result with `Enough` (the suggestions asked for are in) and the limits as
/// stops.
fn enough<T>(
    r: Result<T, RepairError>,
    opts: &RepairOptions,
) -> Result<Result<T, String>, RepairError> {
    match r {
        Ok(v) => Ok(Ok(v)),
        Err(RepairError::Enough) => Ok(Err(format!(
            "--max-suggestions {} reached",
            opts.max_suggestions.unwrap_or(0)
        ))),
        // A limit met while verifying a suggestion ends the search as a limit met in
        // a search solve does: with what was reported so far.
        Err(RepairError::Game(e)) if !matches!(e, GameError::Unsupported(_)) => {
            Ok(Err(e.to_string()))
        }
        Err(e) => Err(e),
    }
}

/// The SAT-guided search, reporting through `rep`.
fn run_sat(rep: &mut Reporter<'_, '_>) -> Result<SearchEnd, RepairError> {
    let (setup, opts) = (rep.setup, rep.opts);
    let m = setup.space.len();
    let first = opts.not_first.then_some(setup.first.as_slice());
    let mut search = sat::SatSearch::new(
        &setup.game,
        &setup.space,
        &setup.cover[..m],
        opts.max_new,
        first,
        &setup.base,
    );
    let end = search.run(&mut |event| match event {
        sat::SatEvent::Found(set) => rep.found(set),
        sat::SatEvent::Tried(c) => {
            rep.progress.count_sat(c);
            rep.progress()
        }
    });
    rep.progress.count_sat(&search.counts);
    let end = match enough(end, opts)? {
        Ok(end) => end,
        Err(stop) => return Ok((Some(stop), None)),
    };
    if let Err(stop) = enough(rep.flush(), opts)? {
        return Ok((Some(stop), None));
    }
    let stopped = match end {
        sat::SatEnd::Stopped(e) => Some(e.to_string()),
        sat::SatEnd::Complete => None,
    };
    Ok((stopped, None))
}

/// Algorithm 1's enumeration, reporting through `rep`.
fn run_enumerate(rep: &mut Reporter<'_, '_>) -> Result<SearchEnd, RepairError> {
    let (setup, opts) = (rep.setup, rep.opts);
    let m = setup.space.len();
    let run = enumerate::run(
        &setup.game,
        m,
        opts.max_new,
        &setup.first,
        &mut |event| match event {
            enumerate::EnumEvent::Found(set) => rep.found(set),
            enumerate::EnumEvent::Tried(c) => {
                rep.progress.tried = saturate(c.tried);
                rep.progress.game_solves = saturate(c.tried);
                rep.progress()
            }
        },
    );
    let (end, counts) = match enough(run, opts)? {
        Ok(r) => r,
        Err(stop) => return Ok((Some(stop), None)),
    };
    rep.progress.tried = saturate(counts.tried);
    rep.progress.game_solves = saturate(counts.tried);
    if let Err(stop) = enough(rep.flush(), opts)? {
        return Ok((Some(stop), None));
    }
    let stopped = match end {
        enumerate::EnumEnd::Stopped(e) => Some(e.to_string()),
        enumerate::EnumEnd::Complete => None,
    };
    Ok((stopped, Some(saturate(counts.working))))
}

/// Repairs `problem`: finds sets of at most `opts.max_new` candidate skills that make
/// the task realizable, verifies each and reports it through `on` as soon as it is
/// verified (an error returned by `on` stops the run).
pub fn repair(
    problem: &Problem<'_>,
    opts: &RepairOptions,
    on: &mut dyn FnMut(Event<'_>) -> Result<(), RepairError>,
) -> Result<Outcome, RepairError> {
    if opts.method == Method::Synthesis {
        let sopts = synthesis::SynthesisOptions {
            extra_skills: opts.extra_skills,
            max_suggestions: opts.max_suggestions,
            solve: opts.solve.clone(),
            verify: opts.verify,
        };
        return synthesis::repair_model(problem, &sopts, on);
    }
    let start = Instant::now();
    let Some(setup) = set_up(problem, opts)? else {
        return Ok(Outcome::Realizable);
    };
    on(Event::Space(&setup.info))?;
    let grounded = problem
        .predicates
        .iter()
        .enumerate()
        .map(|(i, p)| ground(problem.model, p, &format!("predicates[{i}]")))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| RepairError::Encode(e.into()))?;
    let mut rep = Reporter {
        problem,
        opts,
        setup: &setup,
        describer: Describer::new(problem.model, &grounded),
        start,
        pending: Vec::new(),
        found: Vec::new(),
        progress: Progress::default(),
        on,
    };
    let (end, solved_working) = match opts.method {
        Method::Sat => run_sat(&mut rep)?,
        Method::Enumerate => run_enumerate(&mut rep)?,
        Method::Synthesis => unreachable!("synthesis returns above"),
    };
    let (m, n) = (setup.space.len(), opts.max_new);
    let found = &rep.found;
    let complete = end.is_none();
    // From every minimal repair up to n, the working sets follow without solving.
    let (working, up_to) = match (opts.method, complete) {
        (Method::Sat, true) => (
            count::working(found, m, Shape::AsEnumerated(n, &setup.first)).map(saturate),
            count::working(found, m, Shape::UpTo(n)).map(saturate),
        ),
        (Method::Enumerate, true) => (solved_working, None),
        (Method::Synthesis, true) => (None, None),
        (_, false) => (None, None),
    };
    Ok(Outcome::Searched(Box::new(Summary {
        method: opts.method,
        max_new: n,
        not_first: opts.not_first,
        space: setup.info.clone(),
        progress: rep.progress.clone(),
        suggestions: found.len(),
        minimal_repairs: (opts.method == Method::Sat).then_some(found.len()),
        working_combinations: working,
        working_up_to_n: up_to,
        complete,
        stopped: end,
        seconds: start.elapsed().as_secs_f64(),
    })))
}
