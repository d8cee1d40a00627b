//! The command line: argument parsing (clap), human and JSON output, exit codes.
//!
//! Each subcommand lives in its own file ([`synth`], [`export`], [`bench`](mod@bench),
//! [`compare`], [`fuzz`], [`encode`], [`datasets`], [`simulate`], [`learn`], [`repair`](mod@repair));
//! shared pieces are the backend choice
//! ([`backend`]), the atomic file writer ([`output`]), the JSON-lines stream ([`jsonl`]),
//! the resource limits ([`limits`]), the progress bar ([`progress`]), the checked
//! stdout writer (`say!`, [`output::say_line`]) and the Slugs runner ([`slugs`]).

/// `println!` that returns `Err(CliError)` on a closed or full stdout instead of
/// panicking ([`output::say_line`]).
macro_rules! say {
    ($($arg:tt)*) => {
        $crate::cli::output::say_line(format_args!($($arg)*))
    };
}

pub mod backend;
pub mod bench;
pub mod classic;
pub mod compare;
pub mod datasets;
pub mod demo;
pub mod encode;
pub mod explain;
pub mod export;
pub mod fuzz;
pub mod jsonl;
pub mod learn;
pub mod limits;
pub mod output;
pub mod progress;
pub mod repair;
pub mod repair_bench;
pub mod report;
pub mod simulate;
pub mod slugs;
pub mod synth;

use crate::game::{GameError, InitSemantics};
use crate::spec::SpecError;
use clap::{Parser, Subcommand};
use std::ffi::OsString;
use std::path::PathBuf;

/// Exit code of `synth` when the spec is realizable.
pub const EXIT_REALIZABLE: i32 = 10;
/// Exit code of `synth` when the spec is unrealizable.
pub const EXIT_UNREALIZABLE: i32 = 20;
/// Exit code on any error (bad arguments, unreadable or malformed spec, I/O).
pub const EXIT_ERROR: i32 = 1;
pub use limits::EXIT_LIMIT;

/// `taskrepair`: GR(1) synthesis for robot tasks built from skills.
#[derive(Parser, Debug)]
#[command(name = "taskrepair", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// The whole pipeline on the bundled data: learn, encode, synthesize, simulate,
    /// explain, repair, verify, apply, simulate again; everything under --out (report/).
    Demo(demo::DemoArgs),
    /// Write DIR/README.md (the paper's Tables 1 and 2 beside ours, figures) from the
    /// summary.json a demo wrote.
    Report(report::ReportArgs),
    /// Decide realizability of a spec; optionally write a strategy or counter-strategy.
    /// Exit code 10: realizable, 20: unrealizable, 1: error.
    Synth(synth::SynthArgs),
    /// Write a spec in another format (Slugs' .slugsin or .structuredslugs).
    Export(export::ExportArgs),
    /// Encode a skill model (skills.json) and a task as a GR(1) spec (.structuredslugs).
    Encode(encode::EncodeArgs),
    /// Regenerate datasets/DOMAIN/ (transitions, ground-truth model, tasks, expected
    /// repairs) of the simulated domains from a seed.
    Datasets(datasets::DatasetsArgs),
    /// Write instances of classic GR(1) benchmark families (Cinderella–Stepmother,
    /// AMBA AHB arbiter, GenBuf) as .structuredslugs files.
    Classic(classic::ClassicArgs),
    /// Run a synthesized strategy in closed loop on a simulated domain (exit code 0:
    /// every run reached every goal, no violation, no ambiguous sensing; 2 otherwise).
    Simulate(simulate::SimulateArgs),
    /// Learn a skill model (skills.json) from a dataset folder's transitions.csv.
    Learn(learn::LearnArgs),
    /// Suggest new skills that make an unrealizable task realizable (exit code 0:
    /// suggestions found, 2: none exist up to --max-new, 10: already realizable).
    Repair(repair::RepairArgs),
    /// Explain why a task is unrealizable: a verified minimal core of its lines and the
    /// environment's winning play (exit code 0: explained, 10: realizable, with the
    /// vacuity check).
    Explain(explain::ExplainArgs),
    /// Run the repair search on every task of the datasets with an expected repair, by
    /// each method asked for: one row per task and method (exit code 3: a run did not
    /// finish).
    RepairBench(repair_bench::RepairBenchArgs),
    /// Solve every spec in some folders and compare with expected.tsv and with Slugs.
    Bench(bench::BenchArgs),
    /// Solve specs with every backend (explicit, BDD, and Slugs when configured) and
    /// report whether they agree; exit code 1 on any disagreement.
    Compare(compare::CompareArgs),
    /// Cross-check the explicit and BDD solvers on random specs; on a disagreement,
    /// shrink the spec, write it out and exit with code 1.
    Fuzz(fuzz::FuzzArgs),
}

/// Everything that can stop a command; shown as `error: <Display>`.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Reading or parsing a spec failed (its Display has `file:line:col: message`).
    #[error("{0}")]
    Spec(#[from] SpecError),
    /// The solver could not finish (e.g. the state limit).
    #[error("{0}")]
    Game(#[from] GameError),
    /// The BDD solver could not finish.
    #[error("{0}")]
    Bdd(#[from] crate::bdd::BddError),
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Anything else, already worded for the user.
    #[error("{0}")]
    Other(String),
}

impl CliError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> CliError {
        CliError::Io {
            path: path.into(),
            source,
        }
    }
}

/// The solver semantics selected by `--robotics-init`.
pub fn semantics(robotics_init: bool) -> InitSemantics {
    if robotics_init {
        InitSemantics::Robotics
    } else {
        InitSemantics::Slugs
    }
}

/// The name of a semantics in output: `slugs` or `robotics`.
pub fn semantics_name(s: InitSemantics) -> &'static str {
    match s {
        InitSemantics::Slugs => "slugs",
        InitSemantics::Robotics => "robotics",
    }
}

/// Runs the command line on the process arguments and returns the exit code.
pub fn main() -> i32 {
    run(std::env::args_os())
}

/// Runs the command line on `args` (the first one is the program name) and returns the
/// exit code: the subcommand's own code, or [`EXIT_ERROR`] after printing
/// `error: <message>` to stderr.
pub fn run<I, T>(args: I) -> i32
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // --help and --version are not errors.
            let code = if e.use_stderr() { EXIT_ERROR } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    let result = match cli.command {
        Command::Demo(a) => demo::run(&a),
        Command::Report(a) => report::run(&a),
        Command::Synth(a) => synth::run(&a),
        Command::Export(a) => export::run(&a),
        Command::Encode(a) => encode::run(&a),
        Command::Datasets(a) => datasets::run(&a),
        Command::Classic(a) => classic::run(&a),
        Command::Simulate(a) => simulate::run(&a),
        Command::Learn(a) => learn::run(&a),
        Command::Repair(a) => repair::run(&a),
        Command::Explain(a) => explain::run(&a),
        Command::RepairBench(a) => repair_bench::run(&a),
        Command::Bench(a) => bench::run(&a),
        Command::Compare(a) => compare::run(&a),
        Command::Fuzz(a) => fuzz::run(&a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            limits::exit_code(&e)
        }
    }
}
