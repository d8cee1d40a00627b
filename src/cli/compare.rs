//! `taskrepair compare`: solve each spec with every backend there is (explicit, BDD,
//! auto, and Slugs when `SLUGS` and `SLUGS_COMPILER` are set), one after the other
//! (never at the same time, so the times compare), and report whether the answers agree
//! and how our times compare with Slugs' and with the best backend's.

use super::backend::Backend;
use super::bench::{
    each_job, run_isolated, secs, solve_one, Isolated, Job, OneRun, Ours, Setup, Table,
};
use super::jsonl;
use super::limits::{Limits, EXIT_LIMIT};
use super::progress::Progress;
use super::slugs::{SlugsOutcome, SlugsRunner};
use super::{semantics_name, CliError, EXIT_ERROR};
use crate::game::{Deadline, SolveOptions};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Arguments of `taskrepair compare`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair compare my.structuredslugs            # your own spec on every backend
  taskrepair compare DIR --backends explicit,bdd --jsonl rows.jsonl

Exit code 0: every backend agrees; 1: a disagreement or a failed backend; 3: --time-limit.")]
pub struct CompareArgs {
    /// Spec files, or folders whose `*.structuredslugs` and `*.slugsin` are compared.
    #[arg(required = true, value_name = "SPEC")]
    pub specs: Vec<PathBuf>,
    /// Use the robotics initial-state semantics (Slugs' `--sysInitRoboticsSemantics`).
    #[arg(long)]
    pub robotics_init: bool,
    /// Print one JSON object per spec (JSON lines) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write every spec's result, as soon as it is finished, as one JSON line to
    /// this file (flushed per line, so an interrupted run keeps every result).
    #[arg(long, value_name = "FILE")]
    pub jsonl: Option<PathBuf>,
    /// Limits: `--max-states`/`--max-memory` per solve (a backend over them shows
    /// `state limit` and the spec is compared on the others); `--time-limit` for the
    /// whole run (the backend running then shows `time limit`, later specs are skipped).
    #[command(flatten)]
    pub limits: Limits,
    /// Seconds each backend may take on one spec: ours stop with `time limit`, Slugs
    /// is killed.
    #[arg(long, value_name = "SECS", default_value_t = 120.0, allow_hyphen_values = true,
          value_parser = super::limits::parse_seconds)]
    pub timeout: f64,
    /// Which of our backends to run (comma-separated).
    #[arg(long, value_enum, value_delimiter = ',', default_values_t = [Backend::Explicit, Backend::Bdd, Backend::Auto])]
    pub backends: Vec<Backend>,
    /// Run each of our backends on each spec in a child process (this program's
    /// `bench FILE`), so that its peak memory (`B_MiB` columns, `rss_mib` in JSON) is
    /// its own; Slugs' peak memory is sampled while it runs, with or without this.
    #[arg(long)]
    pub isolate: bool,
}

/// One backend's result on one spec.
struct Cell {
    backend: &'static str,
    answer: &'static str,
    realizable: Option<bool>,
    seconds: f64,
    error: Option<String>,
    /// For `auto`: the backend that answered.
    used: Option<&'static str>,
    /// Peak resident memory in KiB of the process that ran it, when it ran alone.
    rss_kib: Option<u64>,
}

impl Cell {
    /// Seconds of a finished answer (none for limits and errors).
    fn answered_seconds(&self) -> Option<f64> {
        self.realizable.map(|_| self.seconds)
    }
}

/// The earlier of the run's deadline and one backend's own timeout from now.
fn per_run(run: Option<Deadline>, timeout: Duration) -> Deadline {
    Deadline::after(Instant::now(), timeout).sooner(run)
}

/// KiB as MiB with one decimal, or `-`.
fn mib(kib: Option<u64>) -> String {
    kib.map_or_else(|| "-".into(), |k| format!("{:.1}", k as f64 / 1024.0))
}

/// `a / b` with two decimals, or `-`.
fn ratio(a: Option<f64>, b: Option<f64>) -> String {
    match (a, b) {
        (Some(a), Some(b)) if b > 0.0 => format!("{:.2}", a / b),
        _ => "-".into(),
    }
}

/// What every spec of a run is solved with.
struct Plan<'a> {
    /// The command line.
    args: &'a CompareArgs,
    /// Our backends to run, in order (`--backends` without adjacent repeats).
    backends: Vec<Backend>,
    /// Slugs, when `SLUGS` and `SLUGS_COMPILER` are set.
    runner: Option<SlugsRunner>,
    /// The limits and semantics of every solve; its deadline is the run's.
    opts: SolveOptions,
    /// How long one backend may take on one spec.
    timeout: Duration,
}

/// What the specs reported so far add up to.
#[derive(Default)]
struct Tally {
    /// Specs reported.
    done: usize,
    /// Specs on which two backends gave different answers.
    disagree: usize,
    /// Backend runs that ended in an error.
    failed: usize,
    /// Whether `--time-limit` passed before every spec was run.
    out_of_time: bool,
}

/// The times a row's ratios are computed from (each only when it answered).
struct Times {
    /// Slugs' seconds.
    slugs: Option<f64>,
    /// The best of our fixed backends (explicit, bdd).
    best: Option<f64>,
    /// `auto`'s seconds.
    auto: Option<f64>,
}

/// Runs `compare`; returns 0 when no spec has two backends that disagree and no
/// backend failed, 1 otherwise, [`EXIT_LIMIT`] when `--time-limit` cut the run short.
pub fn run(args: &CompareArgs) -> Result<i32, CliError> {
    let Setup {
        timeout,
        jobs,
        runner,
        opts,
        mut stream,
    } = Setup::new(
        args.timeout,
        &args.specs,
        args.robotics_init,
        &args.limits,
        args.jsonl.as_deref(),
    )?;
    let mut backends = args.backends.clone();
    backends.dedup();
    let plan = Plan {
        args,
        backends,
        runner,
        opts,
        timeout,
    };
    let table = print_header(&plan, &jobs)?;
    let mut tally = Tally::default();
    let stopped = each_job(&jobs, plan.opts.deadline, |job, bar| {
        compare_job(&plan, job, &table, bar, stream.as_mut(), &mut tally)
    })?;
    tally.out_of_time |= stopped;
    Ok(finish(&tally, jobs.len(), plan.opts.deadline))
}

/// The table of the run's columns, its header printed unless `--json`.
fn print_header(plan: &Plan, jobs: &[Job]) -> Result<Table, CliError> {
    let name_w = jobs.iter().map(|j| j.name.len()).max().unwrap_or(0).max(4);
    let mut header = vec!["spec".to_string()];
    let mut widths = vec![name_w];
    for b in &plan.backends {
        header.extend([b.name().to_string(), format!("{}_s", b.name())]);
        widths.extend([17, 9]);
        if plan.args.isolate {
            header.push(format!("{}_MiB", b.name()));
            widths.push(9);
        }
    }
    if plan.runner.is_some() {
        header.extend(["slugs", "slugs_s", "slugs_MiB"].map(String::from));
        widths.extend([12, 9, 9]);
        for b in &plan.backends {
            header.push(format!("{}/slugs", b.name()));
            widths.push(9);
        }
    }
    if plan.backends.contains(&Backend::Auto) {
        header.push("auto/best".into());
        widths.push(9);
    }
    header.push("agree".into());
    widths.push(5);
    let table = Table { widths };
    if !plan.args.json {
        say!("{}", table.line(&header))?;
    }
    Ok(table)
}

/// Solves one spec with every backend, counts it in `tally` and reports its row.
fn compare_job(
    plan: &Plan,
    job: &Job,
    table: &Table,
    bar: &Progress,
    stream: Option<&mut jsonl::JsonlWriter>,
    tally: &mut Tally,
) -> Result<(), CliError> {
    let run_deadline = plan.opts.deadline;
    let mut cells: Vec<Cell> = plan
        .backends
        .iter()
        .map(|&b| ours_cell(plan, job, b))
        .collect();
    tally.out_of_time |= run_deadline.is_some_and(|d| d.passed());
    if let Some(r) = plan.runner.as_ref().filter(|_| !tally.out_of_time) {
        cells.push(slugs_cell(plan, job, r));
    }
    for c in &cells {
        if let Some(e) = &c.error {
            bar.note(&format!(
                "error: {} on {}: {e}",
                c.backend,
                job.path.display()
            ));
            tally.failed += 1;
        }
    }
    let agree = agreement(&cells);
    if agree == "NO" {
        tally.disagree += 1;
    }
    let times = Times {
        slugs: time_of(&cells, "slugs"),
        best: cells
            .iter()
            .filter(|c| c.backend == "explicit" || c.backend == "bdd")
            .filter_map(Cell::answered_seconds)
            .reduce(f64::min),
        auto: time_of(&cells, "auto"),
    };
    let doc = json_row(plan, job, &cells, &times, agree);
    // The file first: a row shown on stdout is always already in the file.
    if let Some(w) = stream {
        w.write(&doc)?;
    }
    tally.done += 1;
    bar.inc();
    if plan.args.json {
        bar.suspend(|| say!("{doc}"))?;
    } else {
        let row = text_row(plan, job, &cells, &times, agree);
        bar.suspend(|| say!("{}", table.line(&row)))?;
    }
    Ok(())
}

/// Our backend `b` on one spec, in this process or (`--isolate`) in a child.
fn ours_cell(plan: &Plan, job: &Job, b: Backend) -> Cell {
    let o = SolveOptions {
        deadline: Some(per_run(plan.opts.deadline, plan.timeout)),
        ..plan.opts.clone()
    };
    let (run, rss_kib) = if plan.args.isolate {
        let child = Isolated {
            backend: b,
            threads: 0,
            robotics_init: plan.args.robotics_init,
        };
        let m = run_isolated(&job.path, &child, &o);
        (m.run, m.rss_kib)
    } else {
        (solve_one(&job.path, b, &o), None)
    };
    let OneRun {
        ours,
        used,
        seconds,
        ..
    } = run;
    let (realizable, error) = match &ours {
        Ours::Answer(r) => (Some(*r), None),
        Ours::Error(m) => (None, Some(m.clone())),
        Ours::StateLimit | Ours::TimeLimit => (None, None),
    };
    Cell {
        backend: b.name(),
        answer: ours.as_str(),
        realizable,
        seconds,
        error,
        used: used.map(Backend::name),
        rss_kib,
    }
}

/// Slugs on one spec, given what is left of the run's time limit, at most `--timeout`.
fn slugs_cell(plan: &Plan, job: &Job, r: &SlugsRunner) -> Cell {
    let left = plan.opts.deadline.map_or(plan.timeout, |d| {
        plan.timeout
            .min(d.at.saturating_duration_since(Instant::now()))
    });
    let run = r.run(&job.path, plan.args.robotics_init, left);
    let error = match &run.outcome {
        SlugsOutcome::Failed(m) => Some(m.clone()),
        _ => None,
    };
    Cell {
        backend: "slugs",
        answer: run.outcome.as_str(),
        realizable: run.outcome.realizable(),
        seconds: run.seconds,
        error,
        used: None,
        rss_kib: run.peak_kib,
    }
}

/// `yes` when every answer is the same, `NO` when two differ, `-` with fewer than two.
fn agreement(cells: &[Cell]) -> &'static str {
    let answers: Vec<bool> = cells.iter().filter_map(|c| c.realizable).collect();
    if answers.len() < 2 {
        "-"
    } else if answers.iter().all(|&a| a == answers[0]) {
        "yes"
    } else {
        "NO"
    }
}

/// The seconds of backend `name`'s answer, when it ran and answered.
fn time_of(cells: &[Cell], name: &str) -> Option<f64> {
    cells
        .iter()
        .find(|c| c.backend == name)
        .and_then(Cell::answered_seconds)
}

/// One spec's JSON row (`--json` and `--jsonl`).
fn json_row(
    plan: &Plan,
    job: &Job,
    cells: &[Cell],
    times: &Times,
    agree: &str,
) -> serde_json::Value {
    let slugs_s = times.slugs;
    serde_json::json!({
        "spec": job.name,
        "path": job.path.display().to_string(),
        "semantics": semantics_name(plan.opts.semantics),
        "expected": job.expected,
        "backends": cells
            .iter()
            .map(|c| {
                (
                    c.backend.to_string(),
                    serde_json::json!({
                        "answer": c.answer,
                        "seconds": c.seconds,
                        "error": c.error,
                        "used": c.used,
                        "rss_mib": c.rss_kib.map(|k| k as f64 / 1024.0),
                        "ratio_to_slugs": match (c.answered_seconds(), slugs_s) {
                            (Some(a), Some(s)) if s > 0.0 && c.backend != "slugs" => Some(a / s),
                            _ => None,
                        },
                    }),
                )
            })
            .collect::<serde_json::Map<String, serde_json::Value>>(),
        "auto_to_best": match (times.auto, times.best) {
            (Some(a), Some(b)) if b > 0.0 => Some(a / b),
            _ => None,
        },
        "agree": agree,
    })
}

/// One spec's table row, in the columns of [`print_header`].
fn text_row(plan: &Plan, job: &Job, cells: &[Cell], times: &Times, agree: &str) -> Vec<String> {
    let mut row = vec![job.name.clone()];
    for c in cells.iter().filter(|c| c.backend != "slugs") {
        let answer = match c.used {
            Some(u) if c.backend == "auto" => format!("{}:{u}", c.answer),
            _ => c.answer.to_string(),
        };
        row.push(answer);
        row.push(secs(c.seconds));
        if plan.args.isolate {
            row.push(mib(c.rss_kib));
        }
    }
    if plan.runner.is_some() {
        match cells.iter().find(|c| c.backend == "slugs") {
            Some(c) => {
                row.push(c.answer.to_string());
                row.push(secs(c.seconds));
                row.push(mib(c.rss_kib));
            }
            None => row.extend(["-", "-", "-"].map(String::from)),
        }
        for b in &plan.backends {
            row.push(ratio(time_of(cells, b.name()), times.slugs));
        }
    }
    if plan.backends.contains(&Backend::Auto) {
        row.push(ratio(times.auto, times.best));
    }
    row.push(agree.to_string());
    row
}

/// Prints the run's summary on stderr and returns the exit code of [`run`].
fn finish(tally: &Tally, n: usize, run_deadline: Option<Deadline>) -> i32 {
    let done = tally.done;
    eprintln!(
        "{done} specs: {} disagree, {} backend errors",
        tally.disagree, tally.failed
    );
    if tally.out_of_time {
        let limit = run_deadline.map_or(0.0, |d| d.limit.as_secs_f64());
        eprintln!(
            "error: time limit reached (--time-limit {limit}): {done} of {n} specs reported, {} not run",
            n - done
        );
        return EXIT_LIMIT;
    }
    if tally.disagree > 0 || tally.failed > 0 {
        EXIT_ERROR
    } else {
        0
    }
}
