//! `taskrepair repair-bench`: the repair search on every task of the datasets that has an
//! expected repair, by each method asked for, one row per task and method (a table, or
//! JSON lines in the shape of `bench`'s rows), so that a change to the search can be
//! compared with the one before it and with the paper's Table 2.
//!
//! Each task is searched up to the size of its expected repair, on the model the task is
//! posed over (`tasks/<task>.skills.json` where the variant changes the model, else the
//! ground truth). Verification is off unless `--verify`: the rows time the search.

use super::encode::TaskInputs;
use super::jsonl;
use super::limits::EXIT_LIMIT;
use super::repair::MethodArg;
use super::CliError;
use crate::domains::ExpectedRepair;
use crate::game::{Deadline, SolveOptions};
use crate::repair::{repair, Method, Outcome, Problem, RepairOptions};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Arguments of `taskrepair repair-bench`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair repair-bench --method sat,enumerate --time-per-run 300
  taskrepair repair-bench --task unreal6 --json

Exit code 0: every run finished; 3: some run did not (--time-per-run); 1: an error.")]
pub struct RepairBenchArgs {
    /// The datasets folder: every `DOMAIN/expected_repairs.json` in it names tasks.
    #[arg(default_value = "datasets", value_name = "DIR")]
    pub datasets: PathBuf,
    /// The methods, in this order per task.
    #[arg(long, value_enum, value_delimiter = ',', default_value = "sat")]
    pub method: Vec<MethodArg>,
    /// Only these tasks (e.g. `unreal6`); all by default.
    #[arg(long, value_delimiter = ',', value_name = "TASK")]
    pub task: Vec<String>,
    /// Algorithm 1's restriction for `sat` too (`enumerate` always applies it).
    #[arg(long)]
    pub not_first: bool,
    /// Verify every suggestion as `repair` does (the seconds then include it).
    #[arg(long)]
    pub verify: bool,
    /// Seconds each run may take; a run stopped by it is a row with `complete: false`.
    #[arg(long, value_name = "SECS", allow_hyphen_values = true,
          value_parser = super::limits::parse_seconds)]
    pub time_per_run: Option<f64>,
    /// Print one JSON object per row (JSON lines) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write every row, once finished, as one JSON line to this file.
    #[arg(long, value_name = "FILE")]
    pub jsonl: Option<PathBuf>,
}

/// One task to search.
struct BenchTask {
    domain: String,
    task: String,
    /// The expected repair's size: the search's n.
    max_new: usize,
    skills: PathBuf,
    text: PathBuf,
    predicates: Option<PathBuf>,
}

/// One row: a task searched by one method.
#[derive(Serialize, Debug)]
pub struct RepairRow {
    /// The domain.
    pub domain: String,
    /// The task.
    pub task: String,
    /// `sat` or `enumerate`.
    pub method: &'static str,
    /// The size limit n.
    pub max_new: usize,
    /// Candidate skills.
    pub candidates: usize,
    /// Candidates built from A_n.o.t.
    pub not_candidates: usize,
    /// The combinations Algorithm 1 tries.
    pub combinations: u64,
    /// Combinations solved (enumeration).
    pub tried: u64,
    /// Algorithm 1's combinations that work (the paper's Table 2 count), when known.
    pub working_combinations: Option<u64>,
    /// Minimal repairs (`sat`).
    pub minimal_repairs: Option<usize>,
    /// Suggestions reported.
    pub suggestions: usize,
    /// Game solves of the search.
    pub game_solves: u64,
    /// SAT calls.
    pub sat_calls: u64,
    /// Tries proposed by the bitset search instead of a SAT call.
    pub proposals: u64,
    /// Cuts learned.
    pub cuts: u64,
    /// Seconds to build the repair game.
    pub game_seconds: f64,
    /// Seconds of the whole run.
    pub seconds: f64,
    /// Whether the search finished.
    pub complete: bool,
    /// Why it did not, or the error that ended the run.
    pub stopped: Option<String>,
}

/// The tasks of every domain folder with `expected_repairs.json`, sorted by domain.
fn tasks(root: &Path, only: &[String]) -> Result<Vec<BenchTask>, CliError> {
    let mut domains: Vec<PathBuf> = std::fs::read_dir(root)
        .map_err(|e| CliError::io(root, e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("expected_repairs.json").is_file())
        .collect();
    domains.sort();
    let mut out = Vec::new();
    for dir in domains {
        let path = dir.join("expected_repairs.json");
        let text = std::fs::read_to_string(&path).map_err(|e| CliError::io(&path, e))?;
        let expected: Vec<ExpectedRepair> = serde_json::from_str(&text).map_err(|e| {
            CliError::Other(format!(
                "{}:{}:{}: {e}",
                path.display(),
                e.line(),
                e.column()
            ))
        })?;
        let domain = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        for r in expected {
            if !only.is_empty() && !only.contains(&r.task) {
                continue;
            }
            let t = dir.join("tasks");
            let own = t.join(format!("{}.skills.json", r.task));
            let preds = t.join(format!("{}.predicates.json", r.task));
            out.push(BenchTask {
                domain: domain.clone(),
                max_new: r.add.len().max(1),
                skills: if own.is_file() {
                    own
                } else {
                    dir.join("ground_truth.skills.json")
                },
                text: t.join(format!("{}.structuredslugs", r.task)),
                predicates: preds.is_file().then_some(preds),
                task: r.task,
            });
        }
    }
    Ok(out)
}

/// Searches `t` by `method`; a row even when the run fails (the error in `stopped`).
fn run_one(t: &BenchTask, method: Method, args: &RepairBenchArgs) -> Result<RepairRow, CliError> {
    let inputs = TaskInputs::read(&t.skills, &t.text, t.predicates.as_deref())?;
    let start = Instant::now();
    let opts = RepairOptions {
        extra_skills: 2,
        method,
        max_new: t.max_new,
        not_first: args.not_first || method == Method::Enumerate,
        solve: SolveOptions {
            deadline: args
                .time_per_run
                .map(|s| Deadline::after(start, Duration::from_secs_f64(s))),
            ..SolveOptions::default()
        },
        verify: args.verify,
        max_suggestions: None,
    };
    let problem = Problem {
        model: &inputs.model,
        predicates: &inputs.predicates.predicates,
        task: &inputs.task,
        file: &t.task,
    };
    let mut row = RepairRow {
        domain: t.domain.clone(),
        task: t.task.clone(),
        method: method.name(),
        max_new: t.max_new,
        candidates: 0,
        not_candidates: 0,
        combinations: 0,
        tried: 0,
        working_combinations: None,
        minimal_repairs: None,
        suggestions: 0,
        game_solves: 0,
        sat_calls: 0,
        proposals: 0,
        cuts: 0,
        game_seconds: 0.0,
        seconds: 0.0,
        complete: false,
        stopped: None,
    };
    match repair(&problem, &opts, &mut |_| Ok(())) {
        Ok(Outcome::Searched(s)) => {
            row.candidates = s.space.candidates;
            row.not_candidates = s.space.not_candidates;
            row.combinations = s.space.combinations;
            row.tried = s.progress.tried;
            row.working_combinations = s.working_combinations;
            row.minimal_repairs = s.minimal_repairs;
            row.suggestions = s.suggestions;
            row.game_solves = s.progress.game_solves;
            row.sat_calls = s.progress.sat_calls;
            row.proposals = s.progress.proposals;
            row.cuts = s.progress.cuts;
            row.game_seconds = s.space.game_seconds;
            row.complete = s.complete;
            // The run's deadline is this command's --time-per-run.
            row.stopped = s
                .stopped
                .map(|why| why.replace("--time-limit", "--time-per-run"));
        }
        Ok(Outcome::Realizable) => row.stopped = Some("realizable: nothing to repair".into()),
        Err(e) => row.stopped = Some(e.to_string()),
    }
    row.seconds = start.elapsed().as_secs_f64();
    Ok(row)
}

fn opt<T: ToString>(v: &Option<T>) -> String {
    v.as_ref().map_or_else(|| "-".to_string(), T::to_string)
}

const HEADER: &str = "domain\ttask\tmethod\tn\tcandidates\tcombinations\ttried\tworking\tminimal\tsuggestions\tsolves\tsat_calls\tproposals\tseconds\tcomplete";

fn row_text(r: &RepairRow) -> String {
    format!(
        "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{:.2}\t{}",
        r.domain,
        r.task,
        r.method,
        r.max_new,
        r.candidates,
        r.combinations,
        r.tried,
        opt(&r.working_combinations),
        opt(&r.minimal_repairs),
        r.suggestions,
        r.game_solves,
        r.sat_calls,
        r.proposals,
        r.seconds,
        if r.complete {
            "yes".to_string()
        } else {
            format!("no: {}", r.stopped.as_deref().unwrap_or("stopped"))
        }
    )
}

/// Runs the bench; exit code 0, or 3 when a run did not finish.
pub fn run(args: &RepairBenchArgs) -> Result<i32, CliError> {
    let list = tasks(&args.datasets, &args.task)?;
    if list.is_empty() {
        return Err(CliError::Other(format!(
            "{}: no task with an expected repair (no DOMAIN/expected_repairs.json, or none \
             of the tasks asked for)",
            args.datasets.display()
        )));
    }
    let mut file = jsonl::open(args.jsonl.as_deref(), false, &[])?;
    if !args.json {
        say!("{HEADER}")?;
    }
    let mut all_complete = true;
    for t in &list {
        for &m in &args.method {
            let method = match m {
                MethodArg::Sat => Method::Sat,
                MethodArg::Enumerate => Method::Enumerate,
                MethodArg::Synthesis => Method::Synthesis,
            };
            eprintln!("{}/{} by {}…", t.domain, t.task, method.name());
            let row = run_one(t, method, args)?;
            all_complete &= row.complete;
            if let Some(f) = file.as_mut() {
                f.write(&row)?;
            }
            if args.json {
                let line = serde_json::to_string(&row)
                    .map_err(|e| CliError::Other(format!("JSON: {e}")))?;
                say!("{line}")?;
            } else {
                say!("{}", row_text(&row))?;
            }
        }
    }
    Ok(if all_complete { 0 } else { EXIT_LIMIT })
}
