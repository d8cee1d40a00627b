//! Synthesis-based repair (paper section 6.2, Algorithm 2 with precondition
//! relaxation), on a skill model with a task or on a plain spec with hard sections.
//!
//! The spec gets k extra skills (a skill model's: fresh skill variables with no
//! precondition and any outcome the hard constraints allow; a plain spec's: its own
//! skills, whose outcomes may also become any `[CHANGE_CONS]` neighbour of their own).
//! The whole game, with every precondition dropped and every such outcome, is
//! explored once ([`field`]); the current game is carved out of it by the changes made
//! so far. Each round solves the current game and, while it is unrealizable, makes
//! one step of each repair ([`step`]): restrictPostconditions for the existing skills
//! and one extra skill, then relaxPreconditions. A realizable game's strategy says
//! what changed ([`extract`]); that becomes a suggestion ([`apply`]), is verified by
//! solving the original task with it applied from scratch, and is forbidden before the
//! next search, until none is left or enough are found.

pub mod apply;
pub mod extract;
pub mod field;
mod plain;
pub mod step;

pub use plain::PlainSpec;

use super::game::RepairGame;
use super::suggestion::{apply_changes, verify_model, verify_spec, Suggestion, Verification};
use super::{Event, Method, Outcome, Problem, Progress, RepairError, Space, Summary};
use crate::game::fixpoint::{winning_until, Winning};
use crate::game::restrict::SubGame;
use crate::game::{losing_start, solve, GameError, SolveOptions};
use crate::logic::{NodeId, VarId};
use crate::skills::encode::encode_with_predicates;
use crate::skills::{Outcome as SkillOutcome, Partition, Skill, SkillModel};
use crate::spec::{Line, Origin};
use extract::Found;
use field::{Changes, Field, FieldSpec};
use std::sync::mpsc;
use std::time::Instant;

/// Options of a synthesis-based repair.
#[derive(Clone, Debug)]
pub struct SynthesisOptions {
    /// Extra skills added to a skill model (ignored for plain specs, whose own skills
    /// are the ones that change).
    pub extra_skills: usize,
    /// Stop once this many suggestions are reported.
    pub max_suggestions: Option<usize>,
    /// Semantics and limits of every solve (the deadline bounds the whole run).
    pub solve: SolveOptions,
    /// Verify every suggestion before reporting it.
    pub verify: bool,
}

/// What a suggestion is checked against and applied to.
enum Subject<'a> {
    Model(&'a Problem<'a>, Vec<String>),
    Spec(&'a PlainSpec),
}

/// A skill with no precondition whose one outcome keeps every symbol outside `mask`
/// (a set of factors): encoded, it may run anywhere and the environment may answer it
/// with any values of the mask's factors the hard constraints allow.
fn extra_skill(model: &SkillModel, name: &str, mask: &[usize]) -> Skill {
    let stay = model
        .symbols
        .iter()
        .filter(|s| !mask.iter().any(|&f| model.factors[f].name == s.factor))
        .map(|s| s.name.clone())
        .collect();
    Skill {
        name: name.to_string(),
        partitions: vec![Partition {
            precondition: vec![Vec::new()],
            outcomes: vec![SkillOutcome {
                frequency: 1.0,
                becomes_true: Vec::new(),
                becomes_false: Vec::new(),
                stay,
            }],
        }],
    }
}

/// The effect masks of the model's skills (the factors one partition's outcomes
/// change), the maximal ones, sorted: the paper's assumption for new skills (section
/// 6.1, Σ⁺) that they change what existing skills change. An extra skill changes the
/// factors of one mask; outcomes that change several objects at once are what the
/// tasks' hard constraints forbid anyway, and enumerating every combination of every
/// factor per state would make the game explode.
fn effect_masks(model: &SkillModel) -> Vec<Vec<usize>> {
    let mut masks: Vec<Vec<usize>> = Vec::new();
    for skill in &model.skills {
        for p in &skill.partitions {
            let mut m: Vec<usize> = p
                .outcomes
                .iter()
                .flat_map(|o| o.becomes_true.iter().chain(&o.becomes_false))
                .filter_map(|n| model.symbol_index(n))
                .filter_map(|i| model.factor_index(&model.symbols[i].factor))
                .collect();
            m.sort_unstable();
            m.dedup();
            if !m.is_empty() && !masks.contains(&m) {
                masks.push(m);
            }
        }
    }
    let all = masks.clone();
    masks.retain(|m| {
        !all.iter()
            .any(|o| o != m && m.iter().all(|f| o.contains(f)))
    });
    masks.sort();
    masks
}

/// The field of a skill model with `names` as its extra skills, extra skill i changing
/// the factors of `masks[i % masks.len()]`: to a symbol of each, or to none where the
/// task's own game has a state without one (`gaps`, as the search's Σ⁺ has it; a
/// factor that always holds a symbol keeps one).
fn model_field_spec(
    problem: &Problem<'_>,
    names: &[String],
    masks: &[Vec<usize>],
    gaps: &[bool],
) -> Result<FieldSpec, RepairError> {
    let mut all = problem.model.clone();
    all.skills.extend(
        names
            .iter()
            .enumerate()
            .map(|(i, n)| extra_skill(problem.model, n, &masks[i % masks.len()])),
    );
    let mut spec = encode_with_predicates(&all, problem.predicates, problem.task, problem.file)?;
    let soft_sys = spec.sys_trans.drain(..).map(|l| l.formula).collect();
    let n_env = spec.vocab.n_env();
    let existing = problem.model.skill_vars().len();
    let n = existing + names.len();
    let model = problem.model;
    for i in 0..names.len() {
        let running = spec.arena.var(VarId((n_env + existing + i) as u32), false);
        for &f in masks[i % masks.len()].iter().filter(|&&f| !gaps[f]) {
            let some: Vec<NodeId> = model
                .symbols_of(f)
                .into_iter()
                .map(|s| spec.arena.var(VarId(s as u32), true))
                .collect();
            let some = spec.arena.or(some);
            let line = spec.arena.implies(running, some);
            spec.env_trans_hard.push(Line {
                formula: line,
                origin: Origin::Generated,
            });
        }
    }
    Ok(FieldSpec {
        spec,
        soft_sys,
        soft_env: Vec::new(),
        change_cons: None,
        not_allowed: None,
        skills: (n_env..n_env + n).collect(),
        extra: (0..n).map(|k| k >= existing).collect(),
        relaxable: (0..n).map(|k| k < existing).collect(),
        restrictable: vec![true; n],
        fresh: true,
        symbols: (0..problem.model.symbols.len()).collect(),
    })
}

/// How one search ended.
enum Search {
    /// The repaired game is realizable: the changes and its solution.
    Realizable(Box<(Changes, SubGame, Winning)>),
    /// A round changed nothing while the game was still unrealizable.
    Stuck,
}

/// Rounds of repair from `start` until the current game is realizable or a round
/// changes nothing.
fn search(
    field: &Field,
    start: Changes,
    opts: &SolveOptions,
    progress: &mut Progress,
) -> Result<Search, RepairError> {
    let mut ch = start;
    let extras: Vec<u32> = (0..field.fs.skills.len() as u32)
        .filter(|&k| field.fs.extra[k as usize])
        .collect();
    let mut next = 0;
    loop {
        let masks = field.masks(&ch);
        let sub = field.current(&masks);
        let win = winning_until(&sub.graph, opts.deadline).map_err(|d| GameError::TimeLimit {
            phase: "synthesis-based repair",
            states: sub.graph.n_states(),
            edges: sub.graph.n_choices() + sub.graph.n_entries(),
            limit: d.limit,
        })?;
        progress.game_solves += 1;
        if losing_start(&sub.graph, &win.z, opts.semantics).is_none() {
            return Ok(Search::Realizable(Box::new((ch, sub, win))));
        }
        let solved = step::Solved::new(field, &masks, &sub, &win);
        let mut changed = false;
        if extras.is_empty() {
            changed |= step::restrict_postconditions(field, &mut ch, &masks, &solved, None);
        }
        for i in 0..extras.len() {
            let m = extras[(next + i) % extras.len()];
            if step::restrict_postconditions(field, &mut ch, &masks, &solved, Some(m)) {
                changed = true;
                next = (next + i + 1) % extras.len();
                break;
            }
        }
        changed |= step::relax_preconditions(field, &mut ch, &solved);
        if !changed {
            return Ok(Search::Stuck);
        }
    }
}

/// The suggestion `found` says, verified (when asked) against `subject`.
fn suggestion(
    field: &Field,
    subject: &Subject<'_>,
    found: &Found,
    opts: &SynthesisOptions,
) -> Result<Suggestion, RepairError> {
    let mut s = Suggestion {
        index: 0,
        method: Method::Synthesis.name().to_string(),
        skills: Vec::new(),
        candidates: Vec::new(),
        words: Vec::new(),
        preconditions_added: Vec::new(),
        outcomes_removed: Vec::new(),
        spec_lines: Vec::new(),
        repaired_spec: None,
        verified: Verification::default(),
        seconds: 0.0,
    };
    match subject {
        Subject::Model(problem, names) => {
            let change = apply::model_change(field, problem.model, names, found);
            s.words = describe(&change);
            s.skills = change.skills;
            s.preconditions_added = change.added;
            s.outcomes_removed = change.removed;
            if opts.verify {
                let repaired = apply_changes(
                    problem.model,
                    &s.skills,
                    &s.preconditions_added,
                    &s.outcomes_removed,
                )?;
                s.verified = verify_model(
                    &repaired,
                    problem.predicates,
                    problem.task,
                    problem.file,
                    &opts.solve,
                    "the synthesis suggestion",
                )?;
            }
        }
        Subject::Spec(plain) => {
            s.spec_lines = apply::spec_lines(field, &plain.spec, found);
            s.words = s.spec_lines.clone();
            let repaired = apply::repaired_spec(field, &plain.spec, found);
            if opts.verify {
                s.verified = verify_spec(&repaired, &opts.solve, "the synthesis suggestion")?;
            }
            s.repaired_spec = Some(repaired.write_structured());
        }
    }
    Ok(s)
}

/// Symbol sets as `{a, b}`.
fn set_text(v: &[String]) -> String {
    format!("{{{}}}", v.join(", "))
}

/// Outcomes as `+{true…} -{false…}`, joined by `sep`.
fn outcomes_text(outcomes: &[SkillOutcome], sep: &str) -> String {
    let each: Vec<String> = outcomes
        .iter()
        .map(|o| {
            format!(
                "+{} -{}",
                set_text(&o.becomes_true),
                set_text(&o.becomes_false)
            )
        })
        .collect();
    each.join(sep)
}

/// Precondition combinations as `{…} or {…}`.
fn combinations_text(combos: &[Vec<String>]) -> String {
    let each: Vec<String> = combos.iter().map(|c| set_text(c)).collect();
    each.join(" or ")
}

/// One line per change, for people.
fn describe(change: &apply::ModelChange) -> Vec<String> {
    let mut out = Vec::new();
    for skill in &change.skills {
        for p in &skill.partitions {
            out.push(format!(
                "new skill {}: from {} to {}",
                skill.name,
                combinations_text(&p.precondition),
                outcomes_text(&p.outcomes, " or ")
            ));
        }
    }
    for a in &change.added {
        out.push(format!(
            "{} may also run from {}",
            a.skill,
            combinations_text(&a.combinations)
        ));
    }
    for r in &change.removed {
        out.push(format!(
            "{} no longer has outcome {}",
            r.skill,
            outcomes_text(&r.outcomes, ", ")
        ));
    }
    out
}

/// Reports verified suggestions as a verifier thread hands them back: the searches go
/// on while the suggestions found so far are verified, and the reports keep the order
/// in which they were found.
struct Reporter<'a, 'e> {
    opts: &'a SynthesisOptions,
    start: Instant,
    /// Suggestions sent to the verifier and not yet back.
    in_flight: usize,
    reported: usize,
    progress: Progress,
    done: mpsc::Receiver<Result<Suggestion, RepairError>>,
    on: &'e mut dyn FnMut(Event<'_>) -> Result<(), RepairError>,
}

impl Reporter<'_, '_> {
    /// Takes one verified (or failed) suggestion. `Some` says why the run stops.
    fn take(&mut self, r: Result<Suggestion, RepairError>) -> Result<Option<String>, RepairError> {
        self.in_flight -= 1;
        match r {
            Ok(mut s) => {
                self.reported += 1;
                self.progress.suggestions += 1;
                s.index = self.reported;
                s.seconds = self.start.elapsed().as_secs_f64();
                (self.on)(Event::Suggestion(&s))?;
                if self
                    .opts
                    .max_suggestions
                    .is_some_and(|k| self.reported >= k)
                {
                    return Ok(Some(format!("--max-suggestions {} reached", self.reported)));
                }
                Ok(None)
            }
            Err(RepairError::Unverified(_)) => {
                self.progress.unverified += 1;
                Ok(None)
            }
            Err(RepairError::Game(e)) if !matches!(e, GameError::Unsupported(_)) => {
                Ok(Some(e.to_string()))
            }
            Err(e) => Err(e),
        }
    }

    /// Reports what the verifier has finished, without waiting; then, while the
    /// suggestions out could reach `--max-suggestions`, waits for them.
    fn poll(&mut self) -> Result<Option<String>, RepairError> {
        while let Ok(r) = self.done.try_recv() {
            if let Some(stop) = self.take(r)? {
                return Ok(Some(stop));
            }
        }
        while self.in_flight > 0
            && self
                .opts
                .max_suggestions
                .is_some_and(|k| self.reported + self.in_flight >= k)
        {
            if let Some(stop) = self.wait_one()? {
                return Ok(Some(stop));
            }
        }
        Ok(None)
    }

    /// Waits for the next suggestion back from the verifier.
    fn wait_one(&mut self) -> Result<Option<String>, RepairError> {
        match self.done.recv() {
            Ok(r) => self.take(r),
            Err(_) => {
                self.in_flight = 0;
                Ok(None)
            }
        }
    }

    /// Waits for every suggestion out; `stop` is why the searches ended.
    fn drain(&mut self, stop: Option<String>) -> Result<Option<String>, RepairError> {
        while self.in_flight > 0 {
            if let Some(s) = self.wait_one()? {
                return Ok(Some(s));
            }
        }
        Ok(stop)
    }
}

/// The searches over a built field, until one finds nothing new: each one's changes are
/// forbidden in the next; what they find goes to the verifier through `verify`. `Some`
/// says why the run stopped early.
fn search_all(
    field: &Field,
    rep: &mut Reporter<'_, '_>,
    verify: &mpsc::Sender<Found>,
) -> Result<Option<String>, RepairError> {
    let mut forbidden = Changes::default();
    let mut earlier: Vec<std::collections::BTreeSet<extract::Atom>> = Vec::new();
    loop {
        let (found, made) =
            match search(field, forbidden.clone(), &rep.opts.solve, &mut rep.progress) {
                Ok(Search::Stuck) => return Ok(None),
                Ok(Search::Realizable(done)) => {
                    let (ch, sub, win) = *done;
                    (extract::extract(field, &ch, &sub, &win), ch)
                }
                Err(RepairError::Game(e)) if !matches!(e, GameError::Unsupported(_)) => {
                    return Ok(Some(e.to_string()))
                }
                Err(e) => return Err(e),
            };
        (rep.on)(Event::Progress(&rep.progress))?;
        let before = forbid_size(&forbidden);
        extract::forbid(field, &made, &mut forbidden, &found);
        if found.is_empty() || forbid_size(&forbidden) == before {
            return Ok(None);
        }
        // A suggestion that makes every change of an earlier one adds nothing to it.
        let atoms = found.atoms(field.fs.fresh);
        if earlier.iter().any(|e| e.is_subset(&atoms)) {
            continue;
        }
        earlier.push(atoms);
        if verify.send(found).is_ok() {
            rep.in_flight += 1;
        }
        if let Some(stop) = rep.poll()? {
            return Ok(Some(stop));
        }
    }
}

/// The suggestions loop over a built field: search, extract, verify (on a thread of its
/// own, so that the next search need not wait), report, forbid.
fn suggest(
    field: &Field,
    subject: &Subject<'_>,
    opts: &SynthesisOptions,
    space: Space,
    on: &mut dyn FnMut(Event<'_>) -> Result<(), RepairError>,
) -> Result<Outcome, RepairError> {
    on(Event::Space(&space))?;
    let start = Instant::now();
    let (stopped, reported, progress) = std::thread::scope(|scope| {
        let (verify, inbox) = mpsc::channel::<Found>();
        let (back, done) = mpsc::channel();
        scope.spawn(move || {
            for f in inbox {
                if back.send(suggestion(field, subject, &f, opts)).is_err() {
                    break;
                }
            }
        });
        let mut rep = Reporter {
            opts,
            start,
            in_flight: 0,
            reported: 0,
            progress: Progress::default(),
            done,
            on,
        };
        let end = search_all(field, &mut rep, &verify);
        drop(verify);
        let stopped = rep.drain(end?)?;
        Ok::<_, RepairError>((stopped, rep.reported, rep.progress))
    })?;
    Ok(Outcome::Searched(Box::new(Summary {
        method: Method::Synthesis,
        max_new: opts.extra_skills,
        not_first: false,
        space,
        progress,
        suggestions: reported,
        minimal_repairs: None,
        working_combinations: None,
        working_up_to_n: None,
        complete: stopped.is_none(),
        stopped,
        seconds: start.elapsed().as_secs_f64(),
    })))
}

fn forbid_size(ch: &Changes) -> usize {
    ch.no_extra_at.len() + ch.no_relax.len() + ch.no_restrict.len()
}

/// The sizes known once the field is built.
fn space_of(field: &Field, seconds: f64) -> Space {
    Space {
        game_states: field.graph.n_states(),
        game_choices: field.graph.n_choices(),
        game_seconds: seconds,
        ..Space::default()
    }
}

/// Synthesis-based repair of a task over a skill model: suggestions of new skills,
/// preconditions added and outcomes removed, each verified on the model with it
/// applied, reported through `on` as they are found.
pub fn repair_model(
    problem: &Problem<'_>,
    opts: &SynthesisOptions,
    on: &mut dyn FnMut(Event<'_>) -> Result<(), RepairError>,
) -> Result<Outcome, RepairError> {
    let own = RepairGame::build(
        problem.model,
        &[],
        &[],
        problem.predicates,
        problem.task,
        problem.file,
        &opts.solve,
    )?;
    if own.solve(&[])?.realizable {
        return Ok(Outcome::Realizable);
    }
    let gaps = own.gaps(problem.model);
    drop(own);
    let mut masks = effect_masks(problem.model);
    if masks.is_empty() {
        masks.push((0..problem.model.factors.len()).collect());
    }
    let n = opts.extra_skills * masks.len();
    let names = super::game::candidate_names(problem.model, problem.task, n);
    let t = Instant::now();
    let field = Field::build(
        model_field_spec(problem, &names, &masks, &gaps)?,
        &opts.solve,
    )?;
    let space = space_of(&field, t.elapsed().as_secs_f64());
    let mut all_names: Vec<String> = problem
        .model
        .skill_vars()
        .into_iter()
        .map(|v| v.name)
        .collect();
    all_names.extend(names);
    suggest(&field, &Subject::Model(problem, all_names), opts, space, on)
}

/// Synthesis-based repair of a plain spec whose `[ENV_TRANS]` and `[SYS_TRANS]` are the
/// skills' transitions and preconditions (the `_HARD` sections stay as they are):
/// suggestions as spec lines and a repaired spec, each verified by solving it.
pub fn repair_spec(
    plain: &PlainSpec,
    opts: &SynthesisOptions,
    on: &mut dyn FnMut(Event<'_>) -> Result<(), RepairError>,
) -> Result<Outcome, RepairError> {
    if solve(&plain.spec, &opts.solve)?.realizable {
        return Ok(Outcome::Realizable);
    }
    let t = Instant::now();
    let field = Field::build(plain.field_spec(), &opts.solve)?;
    let space = space_of(&field, t.elapsed().as_secs_f64());
    suggest(&field, &Subject::Spec(plain), opts, space, on)
}
