//! `taskrepair synth`: read a spec, solve it, print the answer, write the strategy or
//! counter-strategy files asked for.

use super::backend::{self, Backend};
use super::limits::Limits;
use super::output::{check_output, write_atomic};
use super::{semantics, semantics_name, CliError, EXIT_REALIZABLE, EXIT_UNREALIZABLE};
use crate::explain::render;
use crate::explain::vacuity::{self, Vacuity};
use crate::game::SolveOptions;
use crate::spec::readable::Readable;
use crate::spec::Spec;
use std::path::PathBuf;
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

/// Runs `synth`; returns 10 (realizable) or 20 (unrealizable); a resource limit is an
/// error that exits with [`super::EXIT_LIMIT`].
pub fn run(args: &SynthArgs) -> Result<i32, CliError> {
    let start = Instant::now();
    for (out, what) in [
        (&args.strategy, "the strategy"),
        (&args.counter_strategy, "the counter-strategy"),
        (&args.dot, "the DOT"),
    ] {
        if let Some(p) = out {
            check_output(p, what, &[&args.spec])?;
        }
    }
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
    let (solution, used, regions) = (solved.solution, solved.used, solved.regions);
    let seconds = start.elapsed().as_secs_f64();

    let mut written: Vec<String> = Vec::new();
    // A failed write is reported after the answer, which is printed anyway.
    let mut failed: Vec<String> = Vec::new();
    let mut put = |path: &std::path::Path, what: &str, text: Option<String>| match text {
        None => failed.push(format!("the solver returned no {what}")),
        Some(t) => match write_atomic(path, t.as_bytes()) {
            Ok(()) => written.push(path.display().to_string()),
            Err(e) => failed.push(format!("cannot write {what}: {e}")),
        },
    };
    if solution.realizable {
        let s = solution.strategy.as_ref();
        if let Some(path) = &args.strategy {
            put(
                path,
                "the strategy",
                s.map(|s| render::strategy_json(s, &readable, ints)),
            );
        }
        if let Some(path) = &args.dot {
            put(
                path,
                "the strategy's DOT",
                s.map(|s| render::strategy_dot(s, &readable)),
            );
        }
        if let Some(path) = &args.counter_strategy {
            eprintln!(
                "note: the spec is realizable; no counter-strategy written to {}",
                path.display()
            );
        }
    } else {
        let c = solution.counter_strategy.as_ref();
        if let Some(path) = &args.counter_strategy {
            put(
                path,
                "the counter-strategy",
                c.map(|c| render::counter_json(c, &readable, ints)),
            );
        }
        if let Some(path) = &args.dot {
            put(
                path,
                "the counter-strategy's DOT",
                c.map(|c| render::counter_dot(c, &readable)),
            );
        }
        if let Some(path) = &args.strategy {
            eprintln!(
                "note: the spec is unrealizable; no strategy written to {}",
                path.display()
            );
        }
    }

    let vacuity = if solution.realizable {
        vacuity_of(&spec, &opts, solution.stats.states)
    } else {
        None
    };
    let answer = if solution.realizable {
        "realizable"
    } else {
        "unrealizable"
    };
    let st = &solution.stats;
    if args.json {
        let doc = serde_json::json!({
            "file": args.spec.display().to_string(),
            "answer": answer,
            "realizable": solution.realizable,
            "semantics": semantics_name(opts.semantics),
            "backend": used.name(),
            "stats": st,
            "regions": regions,
            "vacuous": vacuity.as_ref().map(|v| v.vacuous),
            "well_separated": vacuity.as_ref().map(|v| v.well_separated()),
            "parse_seconds": parse_seconds,
            "seconds": seconds,
            "written": written,
        });
        say!("{doc}")?;
    } else {
        say!("{answer}")?;
        if let Some(r) = &regions {
            say!(
                "bdd: the environment wins from {} of {} reachable states ({} of {} valuations)",
                r.env_winning,
                r.states,
                r.env_winning_all,
                r.all_states
            )?;
        }
        if used == Backend::Bdd {
            say!(
                "bdd: {} winning of {} states; {:.3} s (parse {:.3}, build {:.3}, solve {:.3})",
                st.winning_states,
                st.states,
                seconds,
                parse_seconds,
                st.build_seconds,
                st.solve_seconds
            )?;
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
            )?;
        }
    }
    if let Some(w) = vacuity.as_ref().and_then(|v| v.warning()) {
        eprintln!("{w}");
    }
    if !solution.realizable {
        eprintln!(
            "why: taskrepair explain {} (a minimal core of its lines and how the environment wins)",
            args.spec.display()
        );
    }
    if !failed.is_empty() {
        return Err(CliError::Other(failed.join("; ")));
    }
    Ok(if solution.realizable {
        EXIT_REALIZABLE
    } else {
        EXIT_UNREALIZABLE
    })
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
