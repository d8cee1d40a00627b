//! `taskrepair repair`: new skills that make an unrealizable task realizable, found by
//! the SAT-guided search (default) or the paper's enumeration, each verified before it
//! is printed and streamed.

use super::encode::TaskInputs;
use super::jsonl::{self, JsonlWriter};
use super::limits::{Limits, EXIT_LIMIT};
use super::output::{check_output, write_or_stdout};
use super::progress::Progress as Bar;
use super::{semantics, CliError, EXIT_REALIZABLE};
use crate::game::GameError;
use crate::repair::synthesis::{repair_spec, PlainSpec, SynthesisOptions};
use crate::repair::{
    repair, Event, Method, Outcome, Problem, Progress, RepairError, RepairOptions, Space,
    Suggestion, Summary,
};
use serde::Serialize;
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
    /// Synthesis-based repair (Algorithm 2 with precondition relaxation): new skills,
    /// preconditions added and outcomes removed, found from the game itself.
    Synthesis,
}

/// Arguments of `taskrepair repair`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair repair datasets/blocks/ground_truth.skills.json datasets/blocks/tasks/unreal1.structuredslugs \\
      --predicates datasets/blocks/tasks/unreal1.predicates.json --jsonl suggestions.jsonl
  taskrepair repair SKILLS TASK --method synthesis --apply 1 -o repaired.skills.json

Exit code 0: suggestions found; 2: none with at most --max-new new skills; 10: already
realizable; 3: a limit stopped the search (what was found is kept); 1: an error.")]
pub struct RepairArgs {
    /// The skill model (`skills.json`); with `--method synthesis` and no task, a plain
    /// spec (`.structuredslugs`/`.slugsin`) whose `[ENV_TRANS]`/`[SYS_TRANS]` may change.
    pub skills: PathBuf,
    /// The task (`.structuredslugs`), as for `encode`.
    pub task: Option<PathBuf>,
    /// Named predicates grounded by example states that the task may use.
    #[arg(long, value_name = "FILE")]
    pub predicates: Option<PathBuf>,
    /// `sat` (every minimal repair, with cuts learned from counter-strategies) or
    /// `enumerate` (the paper's Algorithm 1, every combination solved).
    #[arg(long, value_enum, default_value_t = MethodArg::Sat)]
    pub method: MethodArg,
    /// At most this many new skills per suggestion.
    #[arg(long, value_name = "N", default_value_t = 1, allow_hyphen_values = true,
          value_parser = super::limits::parse_count)]
    pub max_new: usize,
    /// Only suggestions with a new skill that has the precondition of a skill leading
    /// into a dead end of the counter-strategy (Algorithm 1's restriction; `enumerate`
    /// always applies it).
    #[arg(long)]
    pub not_first: bool,
    /// Extra skills synthesis-based repair adds to a skill model (no precondition, any
    /// outcome the hard constraints allow).
    #[arg(long, value_name = "K", default_value_t = 2, allow_hyphen_values = true,
          value_parser = super::limits::parse_count)]
    pub extra_skills: usize,
    /// Slugs' `--sysInitRoboticsSemantics`.
    #[arg(long)]
    pub robotics_init: bool,
    /// Stream every suggestion, as soon as it is verified, as one JSON line here (then
    /// a summary line).
    #[arg(long, value_name = "FILE")]
    pub jsonl: Option<PathBuf>,
    /// Write the model with suggestion K (1-based) added to `-o`.
    #[arg(long, value_name = "K", requires = "output", allow_hyphen_values = true,
          value_parser = super::limits::parse_count)]
    pub apply: Option<usize>,
    /// Where `--apply` writes the repaired `skills.json` (`-` for stdout).
    #[arg(short = 'o', long = "output", value_name = "FILE", requires = "apply")]
    pub output: Option<PathBuf>,
    /// Print one JSON object (answer, summary, suggestions) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Stop after this many verified suggestions (the search is then not complete;
    /// exit code 0).
    #[arg(long, value_name = "K", allow_hyphen_values = true,
          value_parser = |s: &str| super::limits::parse_positive(s).map(|v| v as u64))]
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

/// The progress on stderr (drawn only on a terminal): a bar over the combinations for
/// the enumeration, a spinner for the searches of unknown length.
fn progress_bar(method: Method) -> Bar {
    match method {
        Method::Sat | Method::Synthesis => Bar::spinner(),
        Method::Enumerate => Bar::bar(0),
    }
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
    if s.method == Method::Synthesis.name() {
        for words in &s.words {
            out.push_str(&format!("\n  {words}"));
        }
        return out;
    }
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

fn synthesis_summary_text(s: &Summary) -> String {
    let mut out = format!(
        "done: {} by synthesis-based repair",
        plural(s.suggestions, "suggestion")
    );
    if s.complete {
        out.push_str("; no other: the last search ended with a round that changed nothing");
    } else {
        out.push_str(&format!(
            " before it stopped ({}); there may be more",
            s.stopped.as_deref().unwrap_or("stopped")
        ));
    }
    if s.progress.unverified > 0 {
        out.push_str(&format!(
            "\n{} found in the game failed verification as skills and were left out",
            plural(s.progress.unverified as usize, "suggestion")
        ));
    }
    out.push_str(&format!(
        "\n{} game solves (rounds); {:.2} s",
        s.progress.game_solves, s.seconds
    ));
    out
}

fn summary_text(s: &Summary) -> String {
    if s.method == Method::Synthesis {
        return synthesis_summary_text(s);
    }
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

/// Prints `text` and a newline on stdout, flushed; a closed or full stdout is an error
/// (the run stops with it), not a panic.
fn say(text: &str) -> Result<(), RepairError> {
    super::output::say_line(format_args!("{text}")).map_err(|e| match e {
        CliError::Io { source, .. } => RepairError::Stopped(format!("standard output: {source}")),
        other => RepairError::Stopped(other.to_string()),
    })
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
    let opts = options(args, start);
    let Some(task) = &args.task else {
        return run_plain(args, &opts, start);
    };
    let inputs = TaskInputs::read(&args.skills, task, args.predicates.as_deref())?;
    let file = task.display().to_string();
    let problem = Problem {
        model: &inputs.model,
        predicates: &inputs.predicates.predicates,
        task: &inputs.task,
        file: &file,
    };
    let model = &inputs.model;
    report(
        args,
        &opts,
        start,
        &mut |on| repair(&problem, &opts, on).map_err(|e| cli_error(e, &inputs)),
        &|s| {
            s.apply_to(model)
                .map(|m| m.to_json())
                .map_err(|e| CliError::Other(e.to_string()))
        },
    )
}

/// A repair error as the command line reports it.
fn cli_error(e: RepairError, inputs: &TaskInputs) -> CliError {
    match e {
        RepairError::Encode(e) => inputs.encode_error(e),
        RepairError::Game(g) => CliError::Game(g),
        e => CliError::Other(e.to_string()),
    }
}

/// `repair SPEC --method synthesis`: a plain spec repaired.
fn run_plain(args: &RepairArgs, opts: &RepairOptions, start: Instant) -> Result<i32, CliError> {
    if opts.method != Method::Synthesis {
        return Err(CliError::Other(format!(
            "repair with one file needs --method synthesis (a plain spec); `--method {}` \
             needs a skill model and a task: taskrepair repair SKILLS.json TASK.structuredslugs",
            opts.method.name()
        )));
    }
    let spec = crate::spec::Spec::read_file(&args.skills)?;
    let plain = PlainSpec::new(spec);
    let sopts = SynthesisOptions {
        extra_skills: opts.extra_skills,
        max_suggestions: opts.max_suggestions,
        solve: opts.solve.clone(),
        verify: opts.verify,
    };
    report(
        args,
        opts,
        start,
        &mut |on| {
            repair_spec(&plain, &sopts, on).map_err(|e| match e {
                RepairError::Game(g) => CliError::Game(g),
                e => CliError::Other(e.to_string()),
            })
        },
        &|s| {
            s.repaired_spec
                .clone()
                .ok_or_else(|| CliError::Other("the suggestion has no repaired spec".into()))
        },
    )
}

/// A repair run as a function of the event callback.
type RunRepair<'a> = dyn FnMut(&mut dyn FnMut(Event<'_>) -> Result<(), RepairError>) -> Result<Outcome, CliError>
    + 'a;

/// Runs `call`, printing and streaming what it reports, then the summary and the
/// `--apply` output (`applied(s)`: the text of the repaired file).
fn report(
    args: &RepairArgs,
    opts: &RepairOptions,
    start: Instant,
    call: &mut RunRepair<'_>,
    applied: &dyn Fn(&Suggestion) -> Result<String, CliError>,
) -> Result<i32, CliError> {
    let method = opts.method;
    let mut stream: Option<JsonlWriter> = jsonl::open(args.jsonl.as_deref(), false, &[])?;
    let bar = progress_bar(method);
    let mut found: Vec<Suggestion> = Vec::new();
    let text = !args.json;
    let outcome = call(&mut |event| {
        match event {
            Event::Space(s) => {
                if let Some(len) = (method == Method::Enumerate).then_some(s.combinations) {
                    bar.length(len);
                }
                if text && method != Method::Synthesis {
                    bar.suspend(|| say(&space_text(s, args.max_new)))?;
                }
            }
            Event::Progress(p) => {
                bar.position(p.tried);
                bar.message(progress_message(p));
            }
            Event::Suggestion(s) => {
                if let Some(w) = stream.as_mut() {
                    w.write(&Line::Suggestion(s))
                        .map_err(|e| RepairError::Stopped(e.to_string()))?;
                }
                if text {
                    bar.suspend(|| say(&suggestion_text(s)))?;
                }
                found.push(s.clone());
            }
        }
        Ok(())
    });
    bar.finish();
    if let Err(CliError::Game(GameError::StateLimit { .. } | GameError::MemoryLimit { .. })) =
        &outcome
    {
        if method == Method::Synthesis {
            eprintln!(
                "note: synthesis-based repair explores one explicit game, the task's with \
                 every precondition dropped and the extra skills added; raise the limit, \
                 lower --extra-skills, or repair by search (--method sat)"
            );
        }
    }
    let outcome = outcome?;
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
        say(&serde_json::to_string_pretty(&doc).unwrap_or_default())
            .map_err(|e| CliError::Other(e.to_string()))?;
    } else {
        say(&summary.map_or(
            "realizable: the task needs no repair".to_string(),
            summary_text,
        ))
        .map_err(|e| CliError::Other(e.to_string()))?;
    }
    if let (Some(k), Some(out)) = (args.apply, &args.output) {
        let Some(s) = found.iter().find(|s| s.index == k) else {
            return Err(CliError::Other(format!(
                "--apply {k}: there is no suggestion {k} (the run found {})",
                found.len()
            )));
        };
        write_or_stdout(Some(out), &applied(s)?)?;
    }
    Ok(code)
}

/// Checks `-o` and `--jsonl` before any work (see [`check_output`]).
fn check_outputs(args: &RepairArgs) -> Result<(), CliError> {
    let mut ins = vec![args.skills.as_path()];
    ins.extend(args.task.as_deref());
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
        MethodArg::Synthesis => Method::Synthesis,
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
        extra_skills: args.extra_skills,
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
