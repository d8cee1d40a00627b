//! `taskrepair explain`: why a spec (or a skill model plus a task) is unrealizable: a
//! verified minimal core of its lines as `file:line: text`, and the environment's
//! winning play in symbol names; for a realizable spec, whether it is realizable only
//! because the environment cannot play.

use super::backend::{self, Backend};
use super::encode::TaskInputs;
use super::limits::{is_limit, Limits, EXIT_LIMIT};
use super::output::{check_output, write_atomic, write_or_stdout};
use super::{semantics, CliError, EXIT_REALIZABLE};
use crate::explain::lines::{Candidate, Kind};
use crate::explain::story::{self, Ending, Story};
use crate::explain::vacuity::{self, Vacuity};
use crate::explain::{
    unrealizable_core, Core, ExplainError, ExplainOptions, Solver, EXPLICIT_BYTES, EXPLICIT_SLICE,
    EXPLICIT_STATES,
};
use crate::game::{Deadline, SolveOptions};
use crate::skills::encode::{encode_with_predicates, predicate_formulas};
use crate::spec::readable::{source_line, Readable};
use crate::spec::Spec;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `taskrepair explain`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair explain datasets/blocks/ground_truth.skills.json datasets/blocks/tasks/unreal1.structuredslugs \\
      --predicates datasets/blocks/tasks/unreal1.predicates.json
  taskrepair explain some.structuredslugs --json --dot play.dot

Exit code 0: explained; 10: realizable (with the vacuity check); 3: a limit; 1: an error.")]
pub struct ExplainArgs {
    /// The spec (`.structuredslugs` or `.slugsin`), or the skill model (`skills.json`)
    /// when a task follows.
    pub spec: PathBuf,
    /// The task (`.structuredslugs`) over the model's symbols, as for `encode`.
    pub task: Option<PathBuf>,
    /// Named predicates the task uses (`predicates.json`), as for `encode`.
    #[arg(long, value_name = "FILE")]
    pub predicates: Option<PathBuf>,
    /// Let the generated system lines (the skill encoding's preconditions and mutual
    /// exclusions) belong to the core too. Environment lines never do: removing an
    /// assumption only makes a spec harder to realize.
    #[arg(long)]
    pub include_assumptions: bool,
    /// Slugs' `--sysInitRoboticsSemantics`, as for `synth`.
    #[arg(long)]
    pub robotics_init: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write the play as Graphviz DOT here.
    #[arg(long, value_name = "FILE")]
    pub dot: Option<PathBuf>,
    /// Resource limits.
    #[command(flatten)]
    pub limits: Limits,
    /// The solver of the questions a reused explicit game does not answer, and of the
    /// verification: `explicit`, `bdd` or `auto` (explicit on small games, BDDs on large
    /// ones). The play is told from the explicit game's counter-strategy on games of up
    /// to a million states, else (with `bdd` or `auto`) from the BDD backend's, of up
    /// to a million nodes.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    pub backend: Backend,
}

/// The backend chosen on the command line as explain's solver.
struct BackendSolver(Backend);

impl Solver for BackendSolver {
    fn realizable(&self, spec: &Spec, opts: &SolveOptions) -> Result<bool, ExplainError> {
        match backend::solve(spec, self.0, opts) {
            Ok((s, _)) => Ok(s.realizable),
            Err(e) => {
                let limit =
                    e.is_limit() || matches!(&e, backend::SolveError::Game(g) if is_limit(g));
                Err(ExplainError::Solver {
                    message: CliError::from(e).to_string(),
                    limit,
                })
            }
        }
    }
}

/// Exit code of `explain` when an unrealizable spec was explained.
pub const EXIT_EXPLAINED: i32 = 0;

/// The spec, the name of the file its own lines come from, and that file's text.
struct Source {
    spec: Spec,
    file: String,
    text: String,
    /// The task's predicates over the model's symbols (none for a plain spec).
    words: Vec<(String, crate::logic::NodeId)>,
    /// How many of the first environment variables are the model's symbols (told by
    /// the predicates when there are any).
    symbols: usize,
}

fn read(args: &ExplainArgs) -> Result<Source, CliError> {
    match &args.task {
        None => {
            let spec = Spec::read_file(&args.spec)?;
            let text =
                std::fs::read_to_string(&args.spec).map_err(|e| CliError::io(&args.spec, e))?;
            Ok(Source {
                spec,
                file: args.spec.display().to_string(),
                text,
                words: Vec::new(),
                symbols: 0,
            })
        }
        Some(task) => {
            let inputs = TaskInputs::read(&args.spec, task, args.predicates.as_deref())?;
            let file = task.display().to_string();
            let preds = &inputs.predicates.predicates;
            let mut spec = encode_with_predicates(&inputs.model, preds, &inputs.task, &file)
                .map_err(|e| inputs.encode_error(e))?;
            let words = predicate_formulas(&inputs.model, preds, &mut spec)
                .map_err(|e| inputs.encode_error(e))?;
            Ok(Source {
                spec,
                file,
                text: inputs.task,
                symbols: inputs.model.symbols.len(),
                words,
            })
        }
    }
}

/// Runs `explain`; returns 0 (unrealizable, explained), 10 (realizable; the vacuity
/// check is reported) or 3 (a limit stopped it).
pub fn run(args: &ExplainArgs) -> Result<i32, CliError> {
    let start = Instant::now();
    if let Some(p) = &args.dot {
        let mut ins = vec![args.spec.as_path()];
        ins.extend(args.task.as_deref());
        check_output(p, "the play's DOT", &ins)?;
    }
    let src = read(args)?;
    let opts = ExplainOptions {
        solve: SolveOptions {
            semantics: semantics(args.robotics_init),
            ..args.limits.solve_options(start)
        },
        include_generated: args.include_assumptions,
    };
    let found = match explain_source(&src, &opts, &BackendSolver(args.backend), start)? {
        Found::Realizable => return realizable(args, &src, &opts),
        Found::Limit(message) => {
            eprintln!("error: {message}");
            return Ok(EXIT_LIMIT);
        }
        Found::Explained(e) => e,
    };
    if let (Some(p), Some(d)) = (&args.dot, &found.dot) {
        write_atomic(p, d.as_bytes())?;
    }
    let text = if args.json { found.json } else { found.text };
    write_or_stdout(None, &text)?;
    Ok(EXIT_EXPLAINED)
}

/// An explanation of an unrealizable spec, in the three forms `explain` writes.
#[derive(Clone, Debug)]
pub struct Explanation {
    /// The core and the play in words (what `explain` prints).
    pub text: String,
    /// The same as one JSON object and a newline (what `explain --json` prints).
    pub json: String,
    /// The play as Graphviz DOT, when a play was told.
    pub dot: Option<String>,
    /// Lines in the minimal core.
    pub core_lines: usize,
}

/// What explaining a spec came to.
enum Found {
    Realizable,
    /// A limit stopped a solve (the message names it).
    Limit(String),
    Explained(Explanation),
}

/// Explains `task` over `model` (the encoding of [`encode_with_predicates`]) with the
/// explicit solver: `None` when it is realizable. The demo's entry point.
pub fn explain_task(
    model: &crate::skills::SkillModel,
    predicates: &[crate::skills::Predicate],
    task: &str,
    file: &str,
    solve: &SolveOptions,
) -> Result<Option<Explanation>, CliError> {
    let start = Instant::now();
    let other = |e: crate::skills::EncodeError| CliError::Other(e.to_string());
    let mut spec = encode_with_predicates(model, predicates, task, file).map_err(other)?;
    let words = predicate_formulas(model, predicates, &mut spec).map_err(other)?;
    let src = Source {
        spec,
        file: file.to_string(),
        text: task.to_string(),
        words,
        symbols: model.symbols.len(),
    };
    let opts = ExplainOptions {
        solve: solve.clone(),
        include_generated: false,
    };
    match explain_source(&src, &opts, &BackendSolver(Backend::Auto), start)? {
        Found::Realizable => Ok(None),
        Found::Limit(m) => Err(CliError::Other(m)),
        Found::Explained(e) => Ok(Some(e)),
    }
}

/// The minimal core of `src` and the environment's play on it, rendered.
fn explain_source(
    src: &Source,
    opts: &ExplainOptions,
    solver: &BackendSolver,
    start: Instant,
) -> Result<Found, CliError> {
    let core = match unrealizable_core(&src.spec, opts, solver) {
        Err(ExplainError::Realizable) => return Ok(Found::Realizable),
        Err(ExplainError::Game(e)) => return Err(CliError::Game(e)),
        Err(ExplainError::Solver {
            message,
            limit: true,
        }) => return Ok(Found::Limit(message)),
        Err(e) => return Err(CliError::Other(e.to_string())),
        Ok(core) => core,
    };
    let core_spec = core.spec(&src.spec);
    let readable = Readable::new(&core_spec, Some(&src.text));
    let named = crate::explain::lines::candidates(&core_spec, opts.include_generated);
    // The play is told from the explicit game within the same slice as the probe.
    let slice = Deadline::after(Instant::now(), EXPLICIT_SLICE);
    let story_opts = SolveOptions {
        max_states: opts.solve.max_states.min(EXPLICIT_STATES),
        max_graph_bytes: opts.solve.max_graph_bytes.min(EXPLICIT_BYTES),
        deadline: Some(slice.sooner(opts.solve.deadline)),
        ..opts.solve.clone()
    };
    let story = match story::tell(&core_spec, &named, &readable, &src.words, &story_opts) {
        Ok(s) => s,
        Err(e) if is_limit(&e) && solver.0 != Backend::Explicit => {
            // The explicit game does not fit: the BDD backend's counter-strategy, which
            // holds only the states its plays reach.
            let bdd_opts = SolveOptions {
                max_states: opts.solve.max_states.min(EXPLICIT_STATES),
                counter_strategy: true,
                ..opts.solve.clone()
            };
            match backend::solve(&core_spec, Backend::Bdd, &bdd_opts) {
                Ok((sol, _)) => sol
                    .counter_strategy
                    .map(|cs| story::tell_counter(&core_spec, &named, &readable, &src.words, &cs)),
                Err(b) => {
                    eprintln!("note: no play told: the explicit game needs more ({e}), and the BDD counter-strategy too ({b})");
                    None
                }
            }
        }
        Err(e) if is_limit(&e) => {
            eprintln!("note: no play told: the explicit counter-strategy needs more ({e})");
            None
        }
        Err(e) => return Err(e.into()),
    };
    let mut text = core_text(src, &core);
    if let Some(s) = &story {
        text.push_str(&story_text(src, &core_spec, &readable, s));
    }
    Ok(Found::Explained(Explanation {
        text,
        json: json(src, &core, &core_spec, &readable, story.as_ref(), start),
        dot: story.as_ref().map(|s| dot(src, &core_spec, &readable, s)),
        core_lines: core.lines.len(),
    }))
}

/// A realizable spec: the vacuity check, in words or JSON; exit 10.
fn realizable(args: &ExplainArgs, src: &Source, opts: &ExplainOptions) -> Result<i32, CliError> {
    let s = &opts.solve;
    let v = vacuity::check(&src.spec, s.max_states, s.max_graph_bytes, s.deadline)?;
    let text = if args.json {
        format!(
            "{}\n",
            serde_json::json!({"file": src.file, "answer": "realizable", "vacuity": v,
                "vacuous": v.vacuous, "well_separated": v.well_separated()})
        )
    } else {
        format!("realizable: nothing to explain\n{}\n", vacuity_text(&v))
    };
    write_or_stdout(None, &text)?;
    Ok(EXIT_REALIZABLE)
}

/// The vacuity check in one line.
pub fn vacuity_text(v: &Vacuity) -> String {
    v.warning().unwrap_or_else(|| {
        format!(
            "well-separated: the environment can keep its own assumptions from all {} reachable states",
            v.states
        )
    })
}

/// `file:line: text` of a candidate (the formula itself for a generated line).
fn line_text(src: &Source, spec: &Spec, c: &Candidate) -> String {
    match c.pos {
        Some(p) => {
            let text = source_line(&src.text, p).unwrap_or("");
            format!("{}:{}: {text}", src.file, p.line)
        }
        None => format!(
            "(generated, {}) {}",
            c.section.header(),
            crate::spec::write::infix_formula(&spec.arena, &spec.vocab, c.line(spec).formula)
        ),
    }
}

fn kind_word(k: Kind) -> &'static str {
    match k {
        Kind::Init => "initial condition",
        Kind::Safety => "safety",
        Kind::Goal => "goal",
    }
}

fn core_text(src: &Source, core: &Core) -> String {
    let mut t = String::new();
    if core.lines.is_empty() {
        let _ = writeln!(
            t,
            "unrealizable even without any of its {} own lines: the skills and the environment's assumptions alone cannot be satisfied",
            core.candidates.len()
        );
    } else {
        let _ = writeln!(
            t,
            "unrealizable: a minimal core of {} of {} lines ({} solves{}, verified by {} more; {:.3} s)",
            core.lines.len(),
            core.candidates.len(),
            core.solves,
            if core.reused_game { " on one explored game" } else { "" },
            core.verification_solves,
            core.seconds
        );
        for &i in &core.lines {
            let c = &core.candidates[i];
            let _ = writeln!(
                t,
                "  {} [{}]",
                line_text(src, &src.spec, c),
                kind_word(c.kind())
            );
        }
        let _ = writeln!(
            t,
            "Dropping any one of these lines makes the spec realizable."
        );
    }
    t
}

/// The environment's values: in the task's words (its predicates and its own inputs)
/// when it has predicates, else every variable.
fn env_text(src: &Source, env: &[crate::spec::readable::Value], words: &[String]) -> String {
    if src.words.is_empty() {
        return Readable::label(env);
    }
    let rest = Readable::label(env.get(src.symbols..).unwrap_or(&[]));
    let mut parts = words.to_vec();
    if rest != "(all false)" {
        parts.push(rest);
    }
    parts.join(" ")
}

fn story_text(src: &Source, core_spec: &Spec, readable: &Readable, s: &Story) -> String {
    let mut t = String::from("\nHow the environment wins (with only these lines):\n");
    for (i, step) in s.steps.iter().enumerate() {
        let sys = Readable::label(&step.sys);
        let who = if i == 0 { "start" } else { "then" };
        let _ = writeln!(
            t,
            "  {}. {who}: {}; system: {}",
            i + 1,
            env_text(src, &step.env, &step.words),
            if sys == "(all false)" {
                "nothing".into()
            } else {
                sys
            }
        );
    }
    let _ = writeln!(t, "  {}", ending_text(src, core_spec, readable, &s.ending));
    t
}

fn ending_text(src: &Source, core_spec: &Spec, readable: &Readable, e: &Ending) -> String {
    match e {
        Ending::DeadEnd {
            env,
            words,
            initial,
            blocking,
        } => {
            let at = env_text(src, env, words);
            let what = if *initial {
                format!("the environment starts at {at}")
            } else {
                format!("the environment moves to {at}")
            };
            let why = if blocking.is_empty() {
                "the lines that are not the task's own (the skill encoding) allow no system value"
                    .to_string()
            } else {
                let lines: Vec<String> = blocking
                    .iter()
                    .map(|c| line_text(src, core_spec, c))
                    .collect();
                format!(
                    "every system value breaks one of:\n      {}",
                    lines.join("\n      ")
                )
            };
            format!(
                "dead end: {what}, and the system has no legal {}: {why}",
                if *initial { "initial value" } else { "reply" }
            )
        }
        Ending::Cycle { back_to, goal } => format!(
            "and back to step {} for ever: {} is never reached",
            back_to + 1,
            readable.goal(*goal)
        ),
        Ending::Cut => format!(
            "… (the play goes on; only the first {} steps are told)",
            story::MAX_STEPS
        ),
    }
}

fn candidate_json(src: &Source, spec: &Spec, c: &Candidate) -> serde_json::Value {
    serde_json::json!({
        "file": c.pos.map(|_| src.file.clone()),
        "line": c.pos.map(|p| p.line),
        "section": c.section.header(),
        "kind": kind_word(c.kind()),
        "text": line_text(src, spec, c),
    })
}

fn json(
    src: &Source,
    core: &Core,
    core_spec: &Spec,
    readable: &Readable,
    story: Option<&Story>,
    start: Instant,
) -> String {
    let lines: Vec<_> = core
        .lines
        .iter()
        .map(|&i| candidate_json(src, &src.spec, &core.candidates[i]))
        .collect();
    let story = story.map(|s| {
        let steps: Vec<_> = s
            .steps
            .iter()
            .map(|st| serde_json::json!({"env": Readable::json(&st.env), "sys": Readable::json(&st.sys), "words": st.words}))
            .collect();
        let ending = match &s.ending {
            Ending::DeadEnd { env, words, initial, blocking } => serde_json::json!({
                "kind": "dead_end", "initial": initial, "env": Readable::json(env), "words": words,
                "blocking": blocking.iter().map(|c| candidate_json(src, core_spec, c)).collect::<Vec<_>>(),
            }),
            Ending::Cycle { back_to, goal } => serde_json::json!({
                "kind": "cycle", "back_to": back_to + 1, "goal": goal + 1,
                "goal_text": readable.goal(*goal),
            }),
            Ending::Cut => serde_json::json!({"kind": "cut"}),
        };
        serde_json::json!({"steps": steps, "ending": ending})
    });
    format!(
        "{}\n",
        serde_json::json!({
            "file": src.file,
            "answer": "unrealizable",
            "core": lines,
            "candidates": core.candidates.len(),
            "solves": core.solves,
            "verification_solves": core.verification_solves,
            "reused_game": core.reused_game,
            "core_seconds": core.seconds,
            "story": story,
            "seconds": start.elapsed().as_secs_f64(),
        })
    )
}

fn dot(src: &Source, core_spec: &Spec, readable: &Readable, s: &Story) -> String {
    let esc = |x: &str| x.replace('\\', "\\\\").replace('"', "\\\"");
    let mut t = String::from("digraph play {\n  node [shape=box, fontsize=10];\n");
    for (i, st) in s.steps.iter().enumerate() {
        let _ = writeln!(
            t,
            "  s{i} [label=\"{}. {}\\nsystem: {}\"{}];",
            i + 1,
            esc(&env_text(src, &st.env, &st.words)),
            esc(&Readable::label(&st.sys)),
            if i == 0 { ", penwidth=2" } else { "" }
        );
        if i > 0 {
            let _ = writeln!(t, "  s{} -> s{i};", i - 1);
        }
    }
    let last = s.steps.len().saturating_sub(1);
    match &s.ending {
        Ending::Cycle { back_to, goal } => {
            let _ = writeln!(
                t,
                "  s{last} -> s{back_to} [label=\"{}\", color=red];",
                esc(&format!("never: {}", readable.goal(*goal)))
            );
        }
        e @ Ending::DeadEnd { .. } => {
            let _ = writeln!(
                t,
                "  dead [shape=octagon, color=red, label=\"{}\"];",
                esc(&ending_text(src, core_spec, readable, e))
            );
            if !s.steps.is_empty() {
                let _ = writeln!(t, "  s{last} -> dead;");
            }
        }
        Ending::Cut => {}
    }
    t.push_str("}\n");
    t
}
