//! `taskrepair compare`: solve each spec with every backend there is (explicit, BDD,
//! auto, and Slugs when `SLUGS` and `SLUGS_COMPILER` are set), one after the other
//! (never at the same time, so the times compare), and report whether the answers agree
//! and how our times compare with Slugs' and with the best backend's.

use super::backend::Backend;
use super::bench::{collect, job_paths, run_isolated, secs, solve_one, Isolated, Ours, Table};
use super::jsonl;
use super::limits::{Limits, EXIT_LIMIT};
use super::progress::Progress;
use super::slugs::{SlugsOutcome, SlugsRunner};
use super::{semantics, semantics_name, CliError, EXIT_ERROR};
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

/// Runs `compare`; returns 0 when no spec has two backends that disagree and no
/// backend failed, 1 otherwise, [`EXIT_LIMIT`] when `--time-limit` cut the run short.
pub fn run(args: &CompareArgs) -> Result<i32, CliError> {
    if !(args.timeout > 0.0 && args.timeout.is_finite()) {
        return Err(CliError::Other(
            "--timeout must be a positive number of seconds".into(),
        ));
    }
    let start = Instant::now();
    let timeout = Duration::from_secs_f64(args.timeout);
    let jobs = collect(&args.specs, args.robotics_init)?;
    let runner = SlugsRunner::from_env();
    let opts = SolveOptions {
        semantics: semantics(args.robotics_init),
        ..args.limits.solve_options(start)
    };
    let run_deadline = opts.deadline;
    let mut stream = jsonl::open(args.jsonl.as_deref(), false, &job_paths(&jobs))?;
    let mut backends = args.backends.clone();
    backends.dedup();

    let name_w = jobs.iter().map(|j| j.name.len()).max().unwrap_or(0).max(4);
    let mut header = vec!["spec".to_string()];
    let mut widths = vec![name_w];
    for b in &backends {
        header.extend([b.name().to_string(), format!("{}_s", b.name())]);
        widths.extend([17, 9]);
        if args.isolate {
            header.push(format!("{}_MiB", b.name()));
            widths.push(9);
        }
    }
    if runner.is_some() {
        header.extend(["slugs", "slugs_s", "slugs_MiB"].map(String::from));
        widths.extend([12, 9, 9]);
        for b in &backends {
            header.push(format!("{}/slugs", b.name()));
            widths.push(9);
        }
    }
    if backends.contains(&Backend::Auto) {
        header.push("auto/best".into());
        widths.push(9);
    }
    header.push("agree".into());
    widths.push(5);
    let table = Table { widths };
    if !args.json {
        say!("{}", table.line(&header))?;
    }
    let (mut disagree, mut failed) = (0usize, 0usize);
    let n = jobs.len();
    let mut done = 0usize;
    let mut out_of_time = false;
    let bar = Progress::bar(n as u64);
    for job in &jobs {
        if run_deadline.is_some_and(|d| d.passed()) {
            out_of_time = true;
            break;
        }
        bar.message(&job.name);
        let mut cells = Vec::new();
        for &b in &backends {
            let o = SolveOptions {
                deadline: Some(per_run(run_deadline, timeout)),
                ..opts.clone()
            };
            let ((ours, _, used, seconds, _), rss_kib) = if args.isolate {
                let child = Isolated {
                    backend: b,
                    threads: 0,
                    robotics_init: args.robotics_init,
                };
                let (run, _, rss) = run_isolated(&job.path, &child, &o);
                (run, rss)
            } else {
                (solve_one(&job.path, b, &o), None)
            };
            let (realizable, error) = match &ours {
                Ours::Answer(r) => (Some(*r), None),
                Ours::Error(m) => (None, Some(m.clone())),
                Ours::StateLimit | Ours::TimeLimit => (None, None),
            };
            cells.push(Cell {
                backend: b.name(),
                answer: ours.as_str(),
                realizable,
                seconds,
                error,
                used: used.map(Backend::name),
                rss_kib,
            });
        }
        out_of_time |= run_deadline.is_some_and(|d| d.passed());
        if let Some(r) = runner.as_ref().filter(|_| !out_of_time) {
            let left = run_deadline.map_or(timeout, |d| {
                timeout.min(d.at.saturating_duration_since(Instant::now()))
            });
            let run = r.run(&job.path, args.robotics_init, left);
            let error = match &run.outcome {
                SlugsOutcome::Failed(m) => Some(m.clone()),
                _ => None,
            };
            cells.push(Cell {
                backend: "slugs",
                answer: run.outcome.as_str(),
                realizable: run.outcome.realizable(),
                seconds: run.seconds,
                error,
                used: None,
                rss_kib: run.peak_kib,
            });
        }
        for c in &cells {
            if let Some(e) = &c.error {
                bar.note(&format!(
                    "error: {} on {}: {e}",
                    c.backend,
                    job.path.display()
                ));
                failed += 1;
            }
        }
        let answers: Vec<bool> = cells.iter().filter_map(|c| c.realizable).collect();
        let agree = if answers.len() < 2 {
            "-"
        } else if answers.iter().all(|&a| a == answers[0]) {
            "yes"
        } else {
            disagree += 1;
            "NO"
        };
        let time_of = |name: &str| {
            cells
                .iter()
                .find(|c| c.backend == name)
                .and_then(Cell::answered_seconds)
        };
        let slugs_s = time_of("slugs");
        // The best of our fixed backends (explicit, bdd) that answered.
        let best = cells
            .iter()
            .filter(|c| c.backend == "explicit" || c.backend == "bdd")
            .filter_map(Cell::answered_seconds)
            .reduce(f64::min);
        let auto_s = time_of("auto");
        let doc = serde_json::json!({
            "spec": job.name,
            "path": job.path.display().to_string(),
            "semantics": semantics_name(opts.semantics),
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
            "auto_to_best": match (auto_s, best) {
                (Some(a), Some(b)) if b > 0.0 => Some(a / b),
                _ => None,
            },
            "agree": agree,
        });
        // The file first: a row shown on stdout is always already in the file.
        if let Some(w) = stream.as_mut() {
            w.write(&doc)?;
        }
        done += 1;
        bar.inc();
        if args.json {
            bar.suspend(|| say!("{doc}"))?;
        } else {
            let mut row = vec![job.name.clone()];
            for c in cells.iter().filter(|c| c.backend != "slugs") {
                let answer = match c.used {
                    Some(u) if c.backend == "auto" => format!("{}:{u}", c.answer),
                    _ => c.answer.to_string(),
                };
                row.push(answer);
                row.push(secs(c.seconds));
                if args.isolate {
                    row.push(mib(c.rss_kib));
                }
            }
            if runner.is_some() {
                match cells.iter().find(|c| c.backend == "slugs") {
                    Some(c) => {
                        row.push(c.answer.to_string());
                        row.push(secs(c.seconds));
                        row.push(mib(c.rss_kib));
                    }
                    None => row.extend(["-", "-", "-"].map(String::from)),
                }
                for b in &backends {
                    row.push(ratio(time_of(b.name()), slugs_s));
                }
            }
            if backends.contains(&Backend::Auto) {
                row.push(ratio(auto_s, best));
            }
            row.push(agree.to_string());
            bar.suspend(|| say!("{}", table.line(&row)))?;
        }
    }
    bar.finish();
    eprintln!("{done} specs: {disagree} disagree, {failed} backend errors");
    if out_of_time {
        let limit = run_deadline.map_or(0.0, |d| d.limit.as_secs_f64());
        eprintln!(
            "error: time limit reached (--time-limit {limit}): {done} of {n} specs reported, {} not run",
            n - done
        );
        return Ok(EXIT_LIMIT);
    }
    Ok(if disagree > 0 || failed > 0 {
        EXIT_ERROR
    } else {
        0
    })
}
