//! `taskrepair simulate`: encode a domain's model and a task, synthesize a strategy and
//! run it in closed loop on the domain's simulator (`domains::simulate`).

use super::limits::{Limits, EXIT_LIMIT};
use super::output::{check_output, write_atomic};
use super::progress::Progress;
use super::{semantics, CliError, EXIT_UNREALIZABLE};
use crate::domains::{self, draw, simulate, Domain, GrayImage};
use crate::game::{SolveOptions, Strategy};
use crate::skills::{encode::encode_with_predicates, Predicate, Predicates, SkillModel};
use crate::spec::readable::Readable;
use crate::spec::Spec;
use std::path::{Path, PathBuf};

/// Arguments of `taskrepair simulate`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair simulate blocks --task base --runs 1000 --steps 60 --png run.png
  taskrepair simulate blocks --task unreal1 --model repaired.skills.json

Skills of --model that the simulator was not given (a repair's suggestions) run as
scripted moves: refused outside their precondition, else the objects are moved to a
configuration whose sensed symbols are one of the skill's outcomes.
Exit code 0: every run reached every goal cleanly; 2: not; 20: unrealizable; 3: a limit.")]
pub struct SimulateArgs {
    /// The domain (`blocks`, `vials`, ...).
    pub domain: String,
    /// A task of the domain by name (`base`, `unreal1`, ...) or a task file.
    #[arg(long)]
    pub task: String,
    /// The skill model (default: the one the task is posed over, the ground truth).
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Predicates for a task file (a named task brings its own).
    #[arg(long, value_name = "FILE")]
    pub predicates: Option<PathBuf>,
    /// Runs (1 or more).
    #[arg(long, default_value_t = 100, allow_hyphen_values = true,
          value_parser = super::limits::parse_positive)]
    pub runs: usize,
    /// Steps per run (1 or more).
    #[arg(long, default_value_t = 60, allow_hyphen_values = true,
          value_parser = super::limits::parse_positive)]
    pub steps: usize,
    /// Seed.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true,
          value_parser = super::limits::parse_u64)]
    pub seed: u64,
    /// Synthesize under the robotics initial-state semantics.
    #[arg(long)]
    pub robotics_init: bool,
    /// Print one JSON object (per run and total) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Draw the first run here: top view of the sensed positions, and a timeline with
    /// one row per skill (cell coloured by the object moved) and per user input (black:
    /// true).
    #[arg(long, value_name = "FILE")]
    pub png: Option<PathBuf>,
    /// Limits on synthesis (states, memory) and on the whole command (time: no new run
    /// starts after it; the runs done are reported and the exit code is 3).
    #[command(flatten)]
    pub limits: Limits,
}

/// The task a run simulates, as `--task` names it.
struct Task {
    /// Its text, in `.structuredslugs` syntax.
    text: String,
    /// Its name in messages and in the spec: the task's name, or the file given.
    file: String,
    /// The predicates it brings (none for a task file).
    predicates: Predicates,
    /// The skill model it is posed over (the ground truth for a task file).
    model: SkillModel,
    /// The example images of a named task's predicates (none for a task file).
    images: Option<Vec<(String, GrayImage)>>,
}

/// Everything a run simulates: the domain, the task, the model and their spec.
struct Inputs {
    /// The simulated domain.
    domain: Box<dyn Domain>,
    /// The task's text.
    text: String,
    /// The task's name in messages (see [`Task::file`]).
    file: String,
    /// The skill model the strategy is synthesized over and the simulator runs.
    model: SkillModel,
    /// The model and task encoded.
    spec: Spec,
}

/// An error already worded for the user.
fn other(e: String) -> CliError {
    CliError::Other(e)
}

/// Runs `simulate`: 0 when every run reached every goal with no violation and no
/// ambiguous sensing, 2 otherwise, 20 when the task is unrealizable.
pub fn run(args: &SimulateArgs) -> Result<i32, CliError> {
    let start = std::time::Instant::now();
    check_png(args)?;
    let Inputs {
        domain: d,
        text,
        file,
        model,
        spec,
    } = load_inputs(args)?;
    let opts = SolveOptions {
        semantics: semantics(args.robotics_init),
        strategy: true,
        ..args.limits.solve_options(start)
    };
    let sol = crate::game::solve(&spec, &opts)?;
    let Some(strategy) = sol.strategy else {
        eprintln!("{}: unrealizable, nothing to run", file);
        return Ok(EXIT_UNREALIZABLE);
    };
    let sim = simulate::SimOptions {
        runs: args.runs,
        steps: args.steps,
        seed: args.seed,
        trace: args.png.is_some(),
        deadline: args.limits.deadline(start),
        ..simulate::SimOptions::default()
    };
    let bar = Progress::bar(args.runs as u64);
    bar.message(format!("runs of {file}"));
    let report =
        simulate::simulate_with_progress(d.as_ref(), &model, &spec, &strategy, &sim, &|done| {
            bar.position(done as u64)
        })
        .map_err(|e| other(e.to_string()))?;
    bar.finish();
    if let (Some(p), Some(first)) = (&args.png, report.runs.first()) {
        let bytes = draw::run_png(d.as_ref(), first).map_err(other)?;
        write_atomic(p, &bytes)?;
    }
    let t = &report.total;
    let ok = report.runs_all_goals == report.runs.len()
        && t.safety_violations == 0
        && t.ambiguous_steps == 0
        && t.no_symbol_steps == 0;
    if args.json {
        print_json(&report, &strategy)?;
    } else {
        let readable = Readable::new(&spec, Some(&text));
        print_text(args, &report, &strategy, &readable)?;
    }
    if report.stopped_by_deadline {
        report_time_limit(args, &report);
        return Ok(EXIT_LIMIT);
    }
    Ok(if ok { 0 } else { 2 })
}

/// Checks, before any work, that `--png` can be written.
fn check_png(args: &SimulateArgs) -> Result<(), CliError> {
    if let Some(p) = &args.png {
        let ins: Vec<&Path> = args
            .model
            .iter()
            .chain(&args.predicates)
            .map(|p| p.as_path())
            .collect();
        check_output(p, "the picture", &ins)?;
    }
    Ok(())
}

/// The domain, task, model and spec the arguments name.
fn load_inputs(args: &SimulateArgs) -> Result<Inputs, CliError> {
    let d = domains::by_name(&args.domain).ok_or_else(|| {
        other(format!(
            "unknown domain `{}` (known: {})",
            args.domain,
            domains::names().join(", ")
        ))
    })?;
    let task = resolve_task(args, d.as_ref())?;
    let model = match &args.model {
        Some(p) => SkillModel::read_file(p).map_err(|e| other(e.to_string()))?,
        None => task.model,
    };
    let preds = load_predicates(args, &model, task.predicates, task.images.as_deref())?;
    let spec = encode(args, &model, &preds, &task.text, &task.file)?;
    Ok(Inputs {
        domain: d,
        text: task.text,
        file: task.file,
        model,
        spec,
    })
}

/// The task `--task` names: one of the domain's by name, else a task file.
fn resolve_task(args: &SimulateArgs, d: &dyn Domain) -> Result<Task, CliError> {
    if let Some(t) = d.tasks().into_iter().find(|t| t.name == args.task) {
        let predicates = match &t.predicates {
            Some(p) => Predicates::from_json(p).map_err(|e| other(e.to_string()))?,
            None => Predicates::default(),
        };
        return Ok(Task {
            model: d.task_model(&t.name),
            text: t.text,
            file: t.name,
            predicates,
            images: Some(t.images),
        });
    }
    let path = PathBuf::from(&args.task);
    if !path.is_file() {
        let names: Vec<String> = d.tasks().into_iter().map(|t| t.name).collect();
        return Err(other(format!(
            "--task {}: {} has no task of that name and there is no such file \
             (its tasks: {}; or give a .structuredslugs file)",
            args.task,
            args.domain,
            names.join(", ")
        )));
    }
    let text = std::fs::read_to_string(&path).map_err(|e| CliError::io(&path, e))?;
    Ok(Task {
        text,
        file: args.task.clone(),
        predicates: Predicates::default(),
        model: d.ground_truth(),
        images: None,
    })
}

/// The predicates of the run: `--predicates`, else the task's own (`task_preds`, with
/// the images `task_images` of a named task).
fn load_predicates(
    args: &SimulateArgs,
    model: &SkillModel,
    task_preds: Predicates,
    task_images: Option<&[(String, GrayImage)]>,
) -> Result<Vec<Predicate>, CliError> {
    // A model that senses images grounds predicates by their example images: a named
    // task's are rendered in memory, a file's are read beside it.
    let images = model.projection.is_some();
    let mut preds = match &args.predicates {
        Some(p) => {
            let mut p = Predicates::read_file(p).map_err(|e| other(e.to_string()))?;
            if images {
                domains::image::load_predicate_images(&mut p).map_err(|e| other(e.to_string()))?;
            }
            p
        }
        None => {
            let mut p = task_preds;
            if let (true, Some(t)) = (images, task_images) {
                domains::image::load_task_images(&mut p, t).map_err(|e| other(e.to_string()))?;
            }
            p
        }
    };
    Ok(std::mem::take(&mut preds.predicates))
}

/// The spec of `model` and the task `text` (named `file`); a model that does not fit
/// the task says so.
fn encode(
    args: &SimulateArgs,
    model: &SkillModel,
    preds: &[Predicate],
    text: &str,
    file: &str,
) -> Result<Spec, CliError> {
    encode_with_predicates(model, preds, text, file).map_err(|e| match &args.model {
        // A model of another domain, or one whose symbols the task does not know.
        Some(p) => other(format!(
            "the model {} does not fit task `{}` of {}: {}",
            p.display(),
            args.task,
            args.domain,
            e.to_string().trim()
        )),
        None => other(e.to_string()),
    })
}

/// Prints the `--json` document: the report and the strategy's size.
fn print_json(report: &simulate::Report, strategy: &Strategy) -> Result<(), CliError> {
    let mut v = serde_json::to_value(report).map_err(|e| other(e.to_string()))?;
    v["strategy_nodes"] = strategy.nodes.len().into();
    say!("{v}")
}

/// Prints each run (up to 20 of them), the summary sentence and the totals.
fn print_text(
    args: &SimulateArgs,
    report: &simulate::Report,
    strategy: &Strategy,
    readable: &Readable,
) -> Result<(), CliError> {
    if report.runs.len() <= 20 {
        for (i, r) in report.runs.iter().enumerate() {
            say!(
                "run {i}: {} steps, goals reached {:?} (held {:?}), {} violations, {} no-symbol and {} ambiguous sensing steps, {} refused skills{}",
                r.steps, r.goals_reached, r.goals_visited, r.safety_violations, r.no_symbol_steps, r.ambiguous_steps, r.refused_skills,
                if r.stopped_unknown > 0 { "; stopped: the model names no state here (no symbol or two)" } else { "" }
            )?;
        }
    }
    let least: Vec<usize> = (0..report.goals)
        .map(|g| {
            report
                .runs
                .iter()
                .map(|r| r.goals_reached[g])
                .min()
                .unwrap_or(0)
        })
        .collect();
    say!("{}", summary_words(report, args.steps, readable))?;
    let t = &report.total;
    say!(
        "{} runs x {} steps ({} strategy nodes): every goal reached in {} runs (fewest steps reaching each goal in a run {:?}); {} safety violations, {} no-symbol and {} ambiguous sensing steps ({} runs stopped there), {} refused skills (user inputs: {})",
        report.runs.len(),
        args.steps,
        strategy.nodes.len(),
        report.runs_all_goals,
        least,
        t.safety_violations,
        t.no_symbol_steps,
        t.ambiguous_steps,
        t.stopped_unknown,
        t.refused_skills,
        report.user_inputs.join(", ")
    )
}

/// Says on stderr how many runs `--time-limit` let finish.
fn report_time_limit(args: &SimulateArgs, report: &simulate::Report) {
    let last = report.runs.last().map_or(0, |r| r.steps);
    let cut = if report.last_run_cut {
        format!(
            ", the last one stopped after {last} of {} steps",
            args.steps
        )
    } else {
        String::new()
    };
    eprintln!(
        "time limit reached: {} of {} runs done{cut} (reported above)",
        report.runs.len(),
        args.runs
    );
}

/// The simulation in a sentence: how many runs reached every goal, how many missed
/// which goal (named by formula and line) within the steps, and what else went wrong.
pub fn summary_words(report: &simulate::Report, steps: usize, readable: &Readable) -> String {
    let runs = report.runs.len();
    let mut w = format!("{}/{runs} runs reached every goal", report.runs_all_goals);
    let mut missed_any = false;
    for g in 0..report.goals {
        let missed = report
            .runs
            .iter()
            .filter(|r| r.goals_reached.get(g) == Some(&0))
            .count();
        if missed > 0 {
            missed_any = true;
            w.push_str(&format!("; {missed} missed {}", readable.goal(g as u32)));
        }
    }
    if missed_any {
        w.push_str(&format!(" within {steps} steps"));
    }
    let t = &report.total;
    let mut trouble = Vec::new();
    if t.safety_violations > 0 {
        trouble.push(format!("{} safety violations", t.safety_violations));
    }
    if t.stopped_unknown > 0 {
        trouble.push(format!(
            "{} runs stopped where the model names no state",
            t.stopped_unknown
        ));
    }
    if t.refused_skills > 0 {
        trouble.push(format!("{} refused skills", t.refused_skills));
    }
    if t.scripted_moves + t.unreachable_moves > 0 {
        trouble.push(format!(
            "{} scripted moves of skills the simulator was not given ({} outcomes unreachable)",
            t.scripted_moves, t.unreachable_moves
        ));
    }
    if !trouble.is_empty() {
        w.push_str(&format!("; {}", trouble.join(", ")));
    }
    if missed_any && t.safety_violations == 0 && t.stopped_unknown == 0 {
        w.push_str("; try `--steps`");
    }
    w
}
