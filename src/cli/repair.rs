//! `taskrepair repair`: new skills that make an unrealizable task realizable, found by
//! the SAT-guided search (default) or the paper's enumeration, each verified before it
//! is printed and streamed.

use super::encode::TaskInputs;
use super::jsonl::{self, JsonlWriter};
use super::limits::{Limits, EXIT_LIMIT};
use super::output::{check_output, write_or_stdout};
use super::{semantics, CliError, EXIT_REALIZABLE};
use crate::repair::suggestion::apply;
use crate::repair::{
    repair, Event, Method, Outcome, Problem, Progress, RepairError, RepairOptions, Space,
    Suggestion, Summary,
};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Serialize;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

/// Exit code when the search finished and no repair of the size asked for exists.
pub const EXIT_NO_REPAIR: i32 = 2;

/// The search method on the command line.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodArg {
    /// SAT-guided search: every minimal repair up to `--max-new`.
    Sat,
    /// The paper's Algorithm 1: every combination solved.
    Enumerate,
}

/// Arguments of `taskrepair repair`.
#[derive(clap::Args, Debug)]
pub struct RepairArgs {
    /// The skill model (`skills.json`).
    pub skills: PathBuf,
    /// The task (`.structuredslugs`), as for `encode`.
    pub task: PathBuf,
    /// Named predicates grounded by example states that the task may use.
    #[arg(long, value_name = "FILE")]
    pub predicates: Option<PathBuf>,
    /// `sat` (every minimal repair, with cuts learned from counter-strategies) or
    /// `enumerate` (the paper's Algorithm 1, every combination solved).
    #[arg(long, value_enum, default_value_t = MethodArg::Sat)]
    pub method: MethodArg,
    /// At most this many new skills per suggestion.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub max_new: usize,
    /// Only suggestions with a new skill that has the precondition of a skill leading
    /// into a dead end of the counter-strategy (Algorithm 1's restriction; `enumerate`
    /// always applies it).
    #[arg(long)]
    pub not_first: bool,
    /// Slugs' `--sysInitRoboticsSemantics`.
    #[arg(long)]
    pub robotics_init: bool,
    /// Stream every suggestion, as soon as it is verified, as one JSON line here (then
    /// a summary line).
    #[arg(long, value_name = "FILE")]
    pub jsonl: Option<PathBuf>,
    /// Write the model with suggestion K (1-based) added to `-o`.
    #[arg(long, value_name = "K", requires = "output")]
    pub apply: Option<usize>,
    /// Where `--apply` writes the repaired `skills.json` (`-` for stdout).
    #[arg(short = 'o', long = "output", value_name = "FILE", requires = "apply")]
    pub output: Option<PathBuf>,
    /// Print one JSON object (answer, summary, suggestions) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Stop after this many verified suggestions (the search is then not complete;
    /// exit code 0).
    #[arg(long, value_name = "K", value_parser = clap::value_parser!(u64).range(1..))]
    pub max_suggestions: Option<u64>,
    /// Resource limits (`--time-limit` bounds the whole search).
    #[command(flatten)]
    pub limits: Limits,
}

/// One line of the `--jsonl` stream.
#[derive(Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
enum Line<'a> {
    Suggestion(&'a Suggestion),
    Summary(&'a Summary),
}

/// The progress bar on stderr (drawn only on a terminal).
fn progress_bar(method: Method) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(None, target);
    let style = match method {
        Method::Sat => "{spinner} {elapsed_precise} {msg}",
        Method::Enumerate => "{bar:30} {pos}/{len} {elapsed_precise} {msg}",
    };
    if let Ok(s) = ProgressStyle::with_template(style) {
        bar.set_style(s);
    }
    bar
}

fn progress_message(p: &Progress) -> String {
    format!(
        "{} solves, {} SAT calls + {} bitset proposals, {} cuts, {} suggestions",
        p.game_solves, p.sat_calls, p.proposals, p.cuts, p.suggestions
    )
}

fn space_text(s: &Space, n: usize) -> String {
    let dead = if s.dead_end_skills.is_empty() {
        "A_n.o.t. is empty (no skill leads into a dead end): the first candidate may be any"
            .to_string()
    } else {
        format!(
            "A_n.o.t. = {{{}}}: {} candidates with their preconditions",
            s.dead_end_skills.join(", "),
            s.not_candidates
        )
    };
    let gaps = if s.gap_factors.is_empty() {
        String::new()
    } else {
        format!(
            "; factors that may hold no symbol: {}",
            s.gap_factors.join(", ")
        )
    };
    format!(
        "candidates: {} ({} new effects x {} precondition sets){gaps}\n{dead}\n\
         Algorithm 1's combinations of {n}: {}\n\
         repair game: {} states, {} choice nodes ({:.2} s)",
        s.candidates,
        s.effects,
        s.precondition_sets,
        s.combinations,
        s.game_states,
        s.game_choices,
        s.game_seconds
    )
}

fn suggestion_text(s: &Suggestion) -> String {
    let mut out = format!(
        "suggestion {} (verified: {} states, strategy of {} nodes, {:.2} s)",
        s.index, s.verified.states, s.verified.strategy_nodes, s.seconds
    );
    for (skill, words) in s.skills.iter().zip(&s.words) {
        out.push_str(&format!("\n  {}: {words}", skill.name));
    }
    out
}

fn plural(n: usize, one: &str) -> String {
    if n == 1 {
        format!("{n} {one}")
    } else {
        format!("{n} {one}s")
    }
}

fn summary_text(s: &Summary) -> String {
    let n = s.max_new;
    let minimal = s.minimal_repairs.unwrap_or(s.suggestions);
    let what = if s.method == Method::Sat {
        format!(
            "{} with at most {}",
            plural(minimal, "minimal repair"),
            plural(n, "new skill")
        )
    } else {
        format!(
            "{} of Algorithm 1's {} work",
            s.suggestions, s.space.combinations
        )
    };
    let mut out = format!("done: {what}");
    if s.complete {
        if s.method == Method::Sat {
            if minimal == 0 {
                out.push_str(&format!(
                    "; no repair with at most {} exists among the {} candidates",
                    plural(n, "new skill"),
                    s.space.candidates
                ));
            } else {
                out.push_str(&format!(
                    "; no other repair with at most {} exists among the {} candidates",
                    plural(n, "new skill"),
                    s.space.candidates
                ));
            }
            if let Some(w) = s.working_up_to_n {
                out.push_str(&format!("\nsets of 1 to {n} candidates that work: {w}"));
            }
            if let Some(w) = s.working_combinations {
                out.push_str(&format!(
                    "\nAlgorithm 1's combinations that work (counted, not solved): {w} of {}",
                    s.space.combinations
                ));
            }
        }
    } else {
        out.push_str(&format!(
            " before the search stopped ({}); there may be more",
            s.stopped.as_deref().unwrap_or("stopped")
        ));
        if s.method == Method::Enumerate {
            out.push_str(&format!(
                "\ntried {} of {} combinations",
                s.progress.tried, s.space.combinations
            ));
        }
    }
    out.push_str(&format!(
        "\n{} game solves, {} SAT calls + {} bitset proposals, {} cuts; {:.2} s",
        s.progress.game_solves,
        s.progress.sat_calls,
        s.progress.proposals,
        s.progress.cuts,
        s.seconds
    ));
    out
}

/// The `--json` document.
#[derive(Serialize)]
struct Doc<'a> {
    answer: &'static str,
    summary: Option<&'a Summary>,
    suggestions: &'a [Suggestion],
    seconds: f64,
}

/// Runs `repair`; returns 0 (suggestions found), 2 (none exist up to the size), 10 (the
/// task is realizable as it is) or 3 (a limit stopped the search; what was found is
/// printed and streamed).
pub fn run(args: &RepairArgs) -> Result<i32, CliError> {
    let start = Instant::now();
    check_outputs(args)?;
    let inputs = TaskInputs::read(&args.skills, &args.task, args.predicates.as_deref())?;
    let file = args.task.display().to_string();
    let problem = Problem {
        model: &inputs.model,
        predicates: &inputs.predicates.predicates,
        task: &inputs.task,
        file: &file,
    };
    let opts = options(args, start);
    let method = opts.method;
    let mut stream: Option<JsonlWriter> = jsonl::open(args.jsonl.as_deref(), false)?;
    let bar = progress_bar(method);
    let mut found: Vec<Suggestion> = Vec::new();
    let text = !args.json;
    let outcome = repair(&problem, &opts, &mut |event| {
        match event {
            Event::Space(s) => {
                if let Some(len) = (method == Method::Enumerate).then_some(s.combinations) {
                    bar.set_length(len);
                }
                if text {
                    bar.suspend(|| println!("{}", space_text(s, args.max_new)));
                }
            }
            Event::Progress(p) => {
                bar.set_position(p.tried);
                bar.set_message(progress_message(p));
            }
            Event::Suggestion(s) => {
                if let Some(w) = stream.as_mut() {
                    w.write(&Line::Suggestion(s))
                        .map_err(|e| RepairError::Stopped(e.to_string()))?;
                }
                if text {
                    bar.suspend(|| {
                        println!("{}", suggestion_text(s));
                        let _ = std::io::stdout().flush();
                    });
                }
                found.push(s.clone());
            }
        }
        Ok(())
    });
    bar.finish_and_clear();
    let outcome = outcome.map_err(|e| match e {
        RepairError::Encode(e) => inputs.encode_error(e),
        RepairError::Game(g) => CliError::Game(g),
        e => CliError::Other(e.to_string()),
    })?;
    let summary = match &outcome {
        Outcome::Realizable => None,
        Outcome::Searched(s) => Some(s.as_ref()),
    };
    if let (Some(w), Some(s)) = (stream.as_mut(), summary) {
        w.write(&Line::Summary(s))?;
    }
    let (answer, code) = answer(summary, args.max_suggestions);
    if args.json {
        let doc = Doc {
            answer,
            summary,
            suggestions: &found,
            seconds: start.elapsed().as_secs_f64(),
        };
        println!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
    } else {
        println!(
            "{}",
            summary.map_or(
                "realizable: the task needs no repair".to_string(),
                summary_text
            )
        );
    }
    if let (Some(k), Some(out)) = (args.apply, &args.output) {
        write_applied(&inputs.model, &found, k, out)?;
    }
    Ok(code)
}

/// Checks `-o` and `--jsonl` before any work (see [`check_output`]).
fn check_outputs(args: &RepairArgs) -> Result<(), CliError> {
    let mut ins = vec![args.skills.as_path(), args.task.as_path()];
    ins.extend(args.predicates.as_deref());
    for (out, what) in [
        (&args.output, "the repaired model"),
        (&args.jsonl, "the suggestions"),
    ] {
        if let Some(p) = out {
            check_output(p, what, &ins)?;
        }
    }
    Ok(())
}

/// The repair options the arguments ask for (the deadline counted from `start`).
fn options(args: &RepairArgs, start: Instant) -> RepairOptions {
    let method = match args.method {
        MethodArg::Sat => Method::Sat,
        MethodArg::Enumerate => Method::Enumerate,
    };
    RepairOptions {
        method,
        max_new: args.max_new,
        not_first: args.not_first || method == Method::Enumerate,
        solve: crate::game::SolveOptions {
            semantics: semantics(args.robotics_init),
            ..args.limits.solve_options(start)
        },
        verify: true,
        max_suggestions: args.max_suggestions.map(|k| k as usize),
    }
}

/// The answer word and exit code of a run with `summary` (none: realizable as it is);
/// a run that stopped at `--max-suggestions` is not a limit.
fn answer(summary: Option<&Summary>, max_suggestions: Option<u64>) -> (&'static str, i32) {
    let enough = |s: &Summary| max_suggestions.is_some_and(|k| s.suggestions as u64 >= k);
    match summary {
        None => ("realizable", EXIT_REALIZABLE),
        Some(s) if !s.complete && !enough(s) => ("stopped", EXIT_LIMIT),
        Some(s) if s.suggestions == 0 => ("no repair", EXIT_NO_REPAIR),
        Some(_) => ("repaired", 0),
    }
}

/// Writes `model` with suggestion `k` of `found` added to `out` (`-`: stdout).
fn write_applied(
    model: &crate::skills::SkillModel,
    found: &[Suggestion],
    k: usize,
    out: &std::path::Path,
) -> Result<(), CliError> {
    let Some(s) = found.iter().find(|s| s.index == k) else {
        return Err(CliError::Other(format!(
            "--apply {k}: there is no suggestion {k} (the run found {})",
            found.len()
        )));
    };
    let repaired = apply(model, &s.skills).map_err(|e| CliError::Other(e.to_string()))?;
    write_or_stdout(Some(out), &repaired.to_json())
}
