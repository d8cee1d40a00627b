//! One task of the demo on a learned model: encode and synthesize it; when realizable,
//! run the strategy in closed loop; when not, explain it, repair it by each method,
//! verify, apply a verified suggestion and run the repaired task in closed loop.

use super::summary::{Applied, ExplainFigures, MethodResult, SimFigures, TaskResult};
use super::Ctx;
use crate::cli::explain::explain_task;
use crate::cli::CliError;
use crate::domains::{draw, image, simulate, TaskFile};
use crate::explain::render::strategy_json;
use crate::game::{Deadline, SolveOptions};
use crate::repair::suggestion::verify_model;
use crate::repair::{repair, Event, Method, Outcome, Problem, RepairOptions, Suggestion};
use crate::skills::encode::encode_with_predicates;
use crate::skills::{Predicate, Predicates, SkillModel};
use crate::spec::readable::Readable;
use crate::spec::write::to_structuredslugs;
use std::time::{Duration, Instant};

fn other(e: impl std::fmt::Display) -> CliError {
    CliError::Other(e.to_string())
}

/// The task's predicates, with their example images when `model` senses images.
pub fn predicates(t: &TaskFile, model: &SkillModel) -> Result<Vec<Predicate>, CliError> {
    let mut p = match &t.predicates {
        Some(text) => Predicates::from_json(text).map_err(other)?,
        None => Predicates::default(),
    };
    if model.projection.is_some() {
        image::load_task_images(&mut p, &t.images).map_err(other)?;
    }
    Ok(p.predicates)
}

/// A task posed over a model: what encoding, solving and repairing it read.
pub struct Posed<'a> {
    /// The task file.
    pub task: &'a TaskFile,
    /// The model it is posed over.
    pub model: &'a SkillModel,
    /// That model in words.
    pub model_words: &'a str,
    /// The size of the repair the domain expects (the search's n).
    pub max_new: usize,
}

/// Runs one task through the demo's steps.
pub fn run_task(ctx: &Ctx<'_>, posed: &Posed<'_>) -> Result<TaskResult, CliError> {
    let t = posed.task;
    let preds = predicates(t, posed.model)?;
    ctx.stage(&format!("{}: synthesizing", t.name));
    let (spec_file, looped) = closed_loop(ctx, posed.model, &preds, t)?.write(ctx, &t.name)?;
    let mut result = TaskResult {
        task: t.name.clone(),
        model: posed.model_words.to_string(),
        realizable: looped.is_some(),
        expected_realizable: t.realizable,
        spec: spec_file,
        ..TaskResult::default()
    };
    if let Some((strategy, sim)) = looped {
        result.strategy = Some(strategy);
        ctx.line(&format!(
            "{}/{}: realizable; closed loop: {}",
            ctx.domain.name(),
            t.name,
            sim_words(&sim)
        ));
        result.simulation = Some(sim);
        return Ok(result);
    }
    ctx.stage(&format!("{}: explaining", t.name));
    result.explanation = explain(ctx, posed.model, &preds, t)?;
    if let Some(e) = &result.explanation {
        ctx.line(&format!(
            "{}/{}: unrealizable; a minimal core of {} lines ({:.2} s)",
            ctx.domain.name(),
            t.name,
            e.core_lines,
            e.seconds
        ));
    }
    let problem = Problem {
        model: posed.model,
        predicates: &preds,
        task: &t.text,
        file: &t.name,
    };
    let mut verified: Vec<(String, Suggestion)> = Vec::new();
    for &method in &ctx.opts.methods {
        ctx.stage(&format!("{}: repair by {}", t.name, method.name()));
        let (row, ok) = repair_by(ctx, &problem, method, posed.max_new)?;
        ctx.line(&format!(
            "{}/{}: {}: {} suggestions{} in {:.2} s, {} game solves; {} of the first {} verified",
            ctx.domain.name(),
            t.name,
            row.method,
            row.suggestions,
            if row.complete { "" } else { " (stopped)" },
            row.seconds,
            row.game_solves,
            row.verified,
            row.verify_tried
        ));
        verified.extend(ok.into_iter().map(|s| (row.method.clone(), s)));
        result.repairs.push(row);
    }
    ctx.stage(&format!("{}: the repaired task in closed loop", t.name));
    result.applied = apply(ctx, posed, &preds, &verified)?;
    Ok(result)
}

/// A one-line account of a simulation.
pub fn sim_words(s: &SimFigures) -> String {
    let mut w = format!(
        "{}/{} runs reached every goal within {} steps",
        s.runs_all_goals, s.runs, s.steps
    );
    if s.scripted_moves + s.unreachable_moves > 0 {
        w.push_str(&format!(
            ", {} scripted moves of suggested skills ({} outcomes unreachable)",
            s.scripted_moves, s.unreachable_moves
        ));
    }
    w.push_str(&format!(
        "; {} safety violations, {} refused skills, {} no-symbol and {} ambiguous sensing steps",
        s.safety_violations, s.refused_skills, s.no_symbol_steps, s.ambiguous_steps
    ));
    w
}

/// A task encoded, solved and, when realizable, run in closed loop; nothing written yet.
struct Looped {
    /// The spec, `.structuredslugs` text.
    spec: String,
    /// The strategy (JSON) and the simulation's figures (without the picture's path),
    /// when realizable.
    result: Option<(String, SimFigures)>,
    /// The first run drawn.
    png: Option<Vec<u8>>,
}

impl Looped {
    /// Writes the spec as `<name>.structuredslugs`, the strategy as
    /// `<name>.strategy.json` and the picture as `<name>.run.png`; the spec's path and,
    /// when realizable, the strategy's and the figures.
    fn write(
        self,
        ctx: &Ctx<'_>,
        name: &str,
    ) -> Result<(String, Option<(String, SimFigures)>), CliError> {
        let spec = ctx.put(&format!("{name}.structuredslugs"), self.spec.as_bytes())?;
        let Some((strategy, mut sim)) = self.result else {
            return Ok((spec, None));
        };
        let strategy = ctx.put(&format!("{name}.strategy.json"), strategy.as_bytes())?;
        if let Some(png) = &self.png {
            sim.png = Some(ctx.put(&format!("{name}.run.png"), png)?);
        }
        Ok((spec, Some((strategy, sim))))
    }
}

/// Encodes `t` over `model`, solves it and, when realizable, runs the strategy in
/// closed loop (the first run drawn).
fn closed_loop(
    ctx: &Ctx<'_>,
    model: &SkillModel,
    preds: &[Predicate],
    t: &TaskFile,
) -> Result<Looped, CliError> {
    let start = Instant::now();
    let spec = encode_with_predicates(model, preds, &t.text, &t.name).map_err(other)?;
    let text = to_structuredslugs(&spec.to_plain());
    let opts = SolveOptions {
        strategy: true,
        ..SolveOptions::default()
    };
    let sol = crate::game::solve(&spec, &opts)?;
    let Some(strategy) = sol.strategy.filter(|_| sol.realizable) else {
        return Ok(Looped {
            spec: text,
            result: None,
            png: None,
        });
    };
    let readable = Readable::new(&spec, None);
    let strategy_text = strategy_json(&strategy, &readable, false);
    let sim = simulate::SimOptions {
        runs: ctx.opts.runs,
        steps: ctx.opts.steps,
        seed: ctx.opts.seed,
        trace: true,
        ..simulate::SimOptions::default()
    };
    let report = simulate::simulate(ctx.domain, model, &spec, &strategy, &sim).map_err(other)?;
    let png = match report.runs.first() {
        Some(first) => Some(draw::run_png(ctx.domain, first).map_err(other)?),
        None => None,
    };
    let tot = &report.total;
    let figures = SimFigures {
        runs: report.runs.len(),
        steps: ctx.opts.steps,
        goals: report.goals,
        runs_all_goals: report.runs_all_goals,
        safety_violations: tot.safety_violations,
        no_symbol_steps: tot.no_symbol_steps,
        ambiguous_steps: tot.ambiguous_steps,
        refused_skills: tot.refused_skills,
        scripted_moves: tot.scripted_moves,
        unreachable_moves: tot.unreachable_moves,
        strategy_nodes: strategy.nodes.len(),
        png: None,
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok(Looped {
        spec: text,
        result: Some((strategy_text, figures)),
        png,
    })
}

/// The explanation of an unrealizable task, written as `<task>.explain.txt` (and
/// `.json`, `.dot`).
fn explain(
    ctx: &Ctx<'_>,
    model: &SkillModel,
    preds: &[Predicate],
    t: &TaskFile,
) -> Result<Option<ExplainFigures>, CliError> {
    let start = Instant::now();
    let Some(e) = explain_task(model, preds, &t.text, &t.name, &SolveOptions::default())? else {
        return Ok(None);
    };
    let text = ctx.put(&format!("{}.explain.txt", t.name), e.text.as_bytes())?;
    let json = ctx.put(&format!("{}.explain.json", t.name), e.json.as_bytes())?;
    if let Some(d) = &e.dot {
        ctx.put(&format!("{}.explain.dot", t.name), d.as_bytes())?;
    }
    Ok(Some(ExplainFigures {
        core_lines: e.core_lines,
        text,
        json,
        seconds: start.elapsed().as_secs_f64(),
    }))
}

/// One repair run by `method`: its row, and the suggestions verified (the first
/// `ctx.opts.verify` of them are tried). The search methods run without verification,
/// so that their seconds are the search's (as `repair-bench`); synthesis verifies as it
/// goes (a suggestion is only reported once verified).
fn repair_by(
    ctx: &Ctx<'_>,
    problem: &Problem<'_>,
    method: Method,
    max_new: usize,
) -> Result<(MethodResult, Vec<Suggestion>), CliError> {
    let start = Instant::now();
    let deadline = Deadline::after(start, Duration::from_secs_f64(ctx.opts.time_per_run));
    let opts = RepairOptions {
        method,
        max_new,
        not_first: method == Method::Enumerate,
        solve: SolveOptions {
            deadline: Some(deadline),
            ..SolveOptions::default()
        },
        verify: method == Method::Synthesis,
        max_suggestions: None,
        extra_skills: 2,
    };
    let mut found: Vec<Suggestion> = Vec::new();
    let outcome = repair(problem, &opts, &mut |e| {
        if let Event::Suggestion(s) = e {
            if found.len() < ctx.opts.keep_suggestions {
                found.push(s.clone());
            }
        }
        Ok(())
    })
    .map_err(other)?;
    let Outcome::Searched(summary) = outcome else {
        return Err(other(format!(
            "{}: the task turned out realizable to repair",
            problem.file
        )));
    };
    let mut lines: Vec<String> = Vec::new();
    for s in &found {
        let mut v = serde_json::to_value(s).map_err(other)?;
        v["kind"] = "suggestion".into();
        lines.push(v.to_string());
    }
    let mut v = serde_json::to_value(summary.as_ref()).map_err(other)?;
    v["kind"] = "summary".into();
    lines.push(v.to_string());
    let jsonl = ctx.put(
        &format!("{}.{}.jsonl", problem.file, method.name()),
        (lines.join("\n") + "\n").as_bytes(),
    )?;
    let tried: Vec<&Suggestion> = found.iter().take(ctx.opts.verify).collect();
    let mut ok = Vec::new();
    for s in &tried {
        let Ok(repaired) = s.apply_to(problem.model) else {
            continue;
        };
        let what = format!("suggestion {}", s.index);
        let solve = SolveOptions::default();
        if verify_model(
            &repaired,
            problem.predicates,
            problem.task,
            problem.file,
            &solve,
            &what,
        )
        .is_ok()
        {
            ok.push((*s).clone());
        }
    }
    let row = MethodResult {
        method: method.name().to_string(),
        max_new,
        suggestions: summary.suggestions,
        minimal_repairs: summary.minimal_repairs,
        working_combinations: summary.working_combinations,
        candidates: summary.space.candidates,
        game_solves: summary.progress.game_solves,
        seconds: summary.seconds,
        complete: summary.complete,
        stopped: summary.stopped.clone(),
        verified: ok.len(),
        verify_tried: tried.len(),
        jsonl,
    };
    Ok((row, ok))
}

/// Applies verified suggestions in turn (at most `ctx.opts.apply_tries`) and runs each
/// repaired task in closed loop; keeps the first whose every run reached every goal, or
/// else the one with the most such runs, and writes its files.
fn apply(
    ctx: &Ctx<'_>,
    posed: &Posed<'_>,
    preds: &[Predicate],
    verified: &[(String, Suggestion)],
) -> Result<Option<Applied>, CliError> {
    let t = posed.task;
    let name = format!("{}.repaired", t.name);
    let mut best: Option<(usize, &str, &Suggestion, SkillModel, Looped)> = None;
    let score = |l: &Looped| l.result.as_ref().map_or(0, |(_, s)| s.runs_all_goals + 1);
    for (k, (method, s)) in verified.iter().take(ctx.opts.apply_tries).enumerate() {
        let repaired = s.apply_to(posed.model).map_err(other)?;
        let looped = closed_loop(ctx, &repaired, preds, t)?;
        let all = looped
            .result
            .as_ref()
            .is_some_and(|(_, s)| s.runs_all_goals == s.runs);
        if best.as_ref().is_none_or(|b| score(&looped) > score(&b.4)) {
            best = Some((k, method, s, repaired, looped));
        }
        if all {
            break;
        }
    }
    let Some((k, method, s, repaired, looped)) = best else {
        return Ok(None);
    };
    let model = ctx.put(
        &format!("{name}.skills.json"),
        repaired.to_json().as_bytes(),
    )?;
    let (spec, result) = looped.write(ctx, &name)?;
    let png = match crate::skills::figure::repair_png(posed.model, &s.skills) {
        Ok(bytes) => Some(ctx.put(&format!("{}.repair.png", t.name), &bytes)?),
        Err(e) => {
            ctx.line(&format!(
                "{}/{}: no repair picture: {e}",
                ctx.domain.name(),
                t.name
            ));
            None
        }
    };
    let a = Applied {
        png,
        method: method.to_string(),
        index: s.index,
        words: s.words.clone(),
        model,
        spec,
        simulation: result.map(|(_, sim)| sim),
        simulated_before: k,
    };
    ctx.line(&format!(
        "{}/{}: applied {} suggestion {} ({}); closed loop: {}",
        ctx.domain.name(),
        t.name,
        a.method,
        a.index,
        a.words.join("; "),
        a.simulation
            .as_ref()
            .map_or("still unrealizable".to_string(), sim_words)
    ));
    Ok(Some(a))
}
