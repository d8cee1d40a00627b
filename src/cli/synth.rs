//! `taskrepair synth`: read a spec, solve it, print the answer, write the strategy or
//! counter-strategy files asked for.

use super::backend::{self, Backend, Solved};
use super::limits::Limits;
use super::output::{check_output, write_atomic};
use super::{semantics, semantics_name, CliError, EXIT_REALIZABLE, EXIT_UNREALIZABLE};
use crate::explain::render;
use crate::explain::vacuity::{self, Vacuity};
use crate::game::{Solution, SolveOptions};
use crate::spec::readable::Readable;
use crate::spec::Spec;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `taskrepair synth`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair synth datasets/examples/patrol.structuredslugs --strategy strategy.json
  taskrepair synth big.structuredslugs --backend auto --time-limit 60 --json

Exit code 10: realizable; 20: unrealizable (then try `taskrepair explain SPEC`);
3: a limit stopped it; 1: an error.")]
pub struct SynthArgs {
    /// The spec: `.slugsin` (Slugs' prefix format) or `.structuredslugs` (anything else).
    pub spec: PathBuf,
    /// Slugs' `--sysInitRoboticsSemantics`: every initial state allowed by both ENV_INIT
    /// and SYS_INIT must be winning.
    #[arg(long)]
    pub robotics_init: bool,
    /// Write the strategy (Slugs-style JSON) here when realizable.
    #[arg(long, value_name = "FILE")]
    pub strategy: Option<PathBuf>,
    /// Write the counter-strategy (JSON) here when unrealizable.
    #[arg(long, value_name = "FILE")]
    pub counter_strategy: Option<PathBuf>,
    /// Write the strategy or counter-strategy, whichever exists, as Graphviz DOT here.
    #[arg(long, value_name = "FILE")]
    pub dot: Option<PathBuf>,
    /// Print one JSON object (answer, semantics, stats) instead of text.
    #[arg(long)]
    pub json: bool,
    /// Resource limits.
    #[command(flatten)]
    pub limits: Limits,
    /// The solver: `explicit` (reachable states), `bdd` (symbolic; answers, strategies
    /// and counter-strategies over the states they reach, and the sizes of both winning
    /// regions over the reachable states, `regions` in `--json`) or `auto` (picks one).
    #[arg(long, value_enum, default_value_t = Backend::Explicit)]
    pub backend: Backend,
}

/// The files a run wrote and the ones it could not.
#[derive(Default)]
struct Written {
    /// The paths written.
    paths: Vec<String>,
    /// Why each file that was not written was not.
    failed: Vec<String>,
}

impl Written {
    /// Writes `text` to `path` (none: the solver returned no `what`) and notes which
    /// happened; a failure is reported after the answer, which is printed anyway.
    fn put(&mut self, path: &Path, what: &str, text: Option<String>) {
        match text {
            None => self.failed.push(format!("the solver returned no {what}")),
            Some(t) => match write_atomic(path, t.as_bytes()) {
                Ok(()) => self.paths.push(path.display().to_string()),
                Err(e) => self.failed.push(format!("cannot write {what}: {e}")),
            },
        }
    }
}

/// What a run found, as it is printed.
struct Outcome<'a> {
    /// The solver's answer, stats and who gave it.
    solved: &'a Solved,
    /// The vacuity check of a realizable spec, when it was made.
    vacuity: Option<Vacuity>,
    /// Seconds reading the spec.
    parse_seconds: f64,
    /// Seconds in all, reading and solving.
    seconds: f64,
    /// The files written.
    written: &'a [String],
}

impl Outcome<'_> {
    /// `realizable` or `unrealizable`.
    fn answer(&self) -> &'static str {
        if self.solved.solution.realizable {
            "realizable"
        } else {
            "unrealizable"
        }
    }
}

/// Runs `synth`; returns 10 (realizable) or 20 (unrealizable); a resource limit is an
/// error that exits with [`super::EXIT_LIMIT`].
pub fn run(args: &SynthArgs) -> Result<i32, CliError> {
    let start = Instant::now();
    check_outputs(args)?;
    let spec = Spec::read_file(&args.spec)?;
    // Goals are named by their source lines in the strategy files.
    let source = std::fs::read_to_string(&args.spec).ok();
    let readable = Readable::new(&spec, source.as_deref());
    let ints = !spec.ints.is_empty();
    let parse_seconds = start.elapsed().as_secs_f64();
    let opts = SolveOptions {
        semantics: semantics(args.robotics_init),
        strategy: args.strategy.is_some() || args.dot.is_some(),
        counter_strategy: args.counter_strategy.is_some() || args.dot.is_some(),
        ..args.limits.solve_options(start)
    };
    // A BDD run also counts both winning regions.
    let solved = backend::solve_detailed(&spec, args.backend, &opts, true)?;
    let seconds = start.elapsed().as_secs_f64();
    let solution = &solved.solution;

    let mut written = Written::default();
    if solution.realizable {
        write_strategy(args, solution, &readable, ints, &mut written);
    } else {
        write_counter_strategy(args, solution, &readable, ints, &mut written);
    }

    let vacuity = if solution.realizable {
        vacuity_of(&spec, &opts, solution.stats.states)
    } else {
        None
    };
    let outcome = Outcome {
        solved: &solved,
        vacuity,
        parse_seconds,
        seconds,
        written: &written.paths,
    };
    if args.json {
        print_json(args, &opts, &outcome)?;
    } else {
        print_text(&outcome)?;
    }
    print_notes(args, &outcome);
    if !written.failed.is_empty() {
        return Err(CliError::Other(written.failed.join("; ")));
    }
    Ok(if solution.realizable {
        EXIT_REALIZABLE
    } else {
        EXIT_UNREALIZABLE
    })
}

/// Checks, before any work, that every output file asked for can be written.
fn check_outputs(args: &SynthArgs) -> Result<(), CliError> {
    for (out, what) in [
        (&args.strategy, "the strategy"),
        (&args.counter_strategy, "the counter-strategy"),
        (&args.dot, "the DOT"),
    ] {
        if let Some(p) = out {
            check_output(p, what, &[&args.spec])?;
        }
    }
    Ok(())
}

/// Writes the strategy of a realizable spec to `--strategy` and `--dot`.
fn write_strategy(
    args: &SynthArgs,
    solution: &Solution,
    readable: &Readable,
    ints: bool,
    written: &mut Written,
) {
    let s = solution.strategy.as_ref();
    if let Some(path) = &args.strategy {
        written.put(
            path,
            "the strategy",
            s.map(|s| render::strategy_json(s, readable, ints)),
        );
    }
    if let Some(path) = &args.dot {
        written.put(
            path,
            "the strategy's DOT",
            s.map(|s| render::strategy_dot(s, readable)),
        );
    }
    if let Some(path) = &args.counter_strategy {
        eprintln!(
            "note: the spec is realizable; no counter-strategy written to {}",
            path.display()
        );
    }
}

/// Writes the counter-strategy of an unrealizable spec to `--counter-strategy` and
/// `--dot`.
fn write_counter_strategy(
    args: &SynthArgs,
    solution: &Solution,
    readable: &Readable,
    ints: bool,
    written: &mut Written,
) {
    let c = solution.counter_strategy.as_ref();
    if let Some(path) = &args.counter_strategy {
        written.put(
            path,
            "the counter-strategy",
            c.map(|c| render::counter_json(c, readable, ints)),
        );
    }
    if let Some(path) = &args.dot {
        written.put(
            path,
            "the counter-strategy's DOT",
            c.map(|c| render::counter_dot(c, readable)),
        );
    }
    if let Some(path) = &args.strategy {
        eprintln!(
            "note: the spec is unrealizable; no strategy written to {}",
            path.display()
        );
    }
}

/// Prints on stderr the vacuity warning, if any, and how to explain an unrealizable
/// spec.
fn print_notes(args: &SynthArgs, outcome: &Outcome) {
    if let Some(w) = outcome.vacuity.as_ref().and_then(|v| v.warning()) {
        eprintln!("{w}");
    }
    if !outcome.solved.solution.realizable {
        eprintln!(
            "why: taskrepair explain {} (a minimal core of its lines and how the environment wins)",
            args.spec.display()
        );
    }
}

/// Prints the `--json` document.
fn print_json(args: &SynthArgs, opts: &SolveOptions, outcome: &Outcome) -> Result<(), CliError> {
    let Solved {
        solution,
        used,
        regions,
    } = outcome.solved;
    let vacuity = outcome.vacuity.as_ref();
    let doc = serde_json::json!({
        "file": args.spec.display().to_string(),
        "answer": outcome.answer(),
        "realizable": solution.realizable,
        "semantics": semantics_name(opts.semantics),
        "backend": used.name(),
        "stats": &solution.stats,
        "regions": regions,
        "vacuous": vacuity.map(|v| v.vacuous),
        "well_separated": vacuity.map(|v| v.well_separated()),
        "parse_seconds": outcome.parse_seconds,
        "seconds": outcome.seconds,
        "written": outcome.written,
    });
    say!("{doc}")
}

/// Prints the answer, the winning regions (BDD) and the game's sizes and times.
fn print_text(outcome: &Outcome) -> Result<(), CliError> {
    let Solved {
        solution,
        used,
        regions,
    } = outcome.solved;
    let (st, seconds, parse_seconds) = (&solution.stats, outcome.seconds, outcome.parse_seconds);
    say!("{}", outcome.answer())?;
    if let Some(r) = regions {
        say!(
            "bdd: the environment wins from {} of {} reachable states ({} of {} valuations)",
            r.env_winning,
            r.states,
            r.env_winning_all,
            r.all_states
        )?;
    }
    if *used == Backend::Bdd {
        say!(
            "bdd: {} winning of {} states; {:.3} s (parse {:.3}, build {:.3}, solve {:.3})",
            st.winning_states,
            st.states,
            seconds,
            parse_seconds,
            st.build_seconds,
            st.solve_seconds
        )
    } else {
        say!(
            "{} states, {} choice nodes, {} edges, {} winning; {:.3} s (parse {:.3}, build {:.3}, solve {:.3})",
            st.states,
            st.choice_nodes,
            st.edges,
            st.winning_states,
            seconds,
            parse_seconds,
            st.build_seconds,
            st.solve_seconds
        )
    }
}

/// Vacuity checks explore the game again; past this many states only the cheap part
/// (`[ENV_INIT]` satisfiable) would be worth it, so none is made.
const VACUITY_MAX_STATES: usize = 2_000_000;

/// The vacuity check of a realizable spec, when its game is small enough to explore
/// again (`None` otherwise, or when a limit stops it).
fn vacuity_of(spec: &Spec, opts: &SolveOptions, states: usize) -> Option<Vacuity> {
    if states > VACUITY_MAX_STATES {
        return None;
    }
    vacuity::check(
        spec,
        VACUITY_MAX_STATES,
        opts.max_graph_bytes,
        opts.deadline,
    )
    .ok()
}
