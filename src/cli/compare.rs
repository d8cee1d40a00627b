//! `taskrepair compare`: solve each spec with every backend there is (explicit, BDD,
//! and Slugs when `SLUGS` and `SLUGS_COMPILER` are set), one after the other (never at
//! the same time, so the times compare), and report whether the answers agree.

use super::backend::Backend;
use super::bench::{collect, secs, solve_one, Ours, Table};
use super::slugs::{SlugsOutcome, SlugsRunner};
use super::{semantics, semantics_name, CliError, EXIT_ERROR};
use crate::game::{SolveOptions, DEFAULT_MAX_GRAPH_BYTES, DEFAULT_MAX_STATES};
use std::path::PathBuf;
use std::time::Duration;

/// Arguments of `taskrepair compare`.
#[derive(clap::Args, Debug)]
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
    /// State limit of the explicit solver; a spec over it shows `state limit` there
    /// and is compared on the other backends only.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_STATES)]
    pub max_states: usize,
    /// Memory budget of the explicit solver's graph in MiB.
    #[arg(long, value_name = "MIB", default_value_t = DEFAULT_MAX_GRAPH_BYTES >> 20)]
    pub max_memory: usize,
    /// Seconds after which a Slugs run is killed.
    #[arg(long, value_name = "SECS", default_value_t = 120.0)]
    pub timeout: f64,
}

/// One backend's result on one spec.
struct Cell {
    backend: &'static str,
    answer: &'static str,
    realizable: Option<bool>,
    seconds: f64,
    error: Option<String>,
}

/// Runs `compare`; returns 0 when no spec has two backends that disagree and no
/// backend failed, 1 otherwise.
pub fn run(args: &CompareArgs) -> Result<i32, CliError> {
    if !(args.timeout > 0.0 && args.timeout.is_finite()) {
        return Err(CliError::Other(
            "--timeout must be a positive number of seconds".into(),
        ));
    }
    let timeout = Duration::from_secs_f64(args.timeout);
    let jobs = collect(&args.specs, args.robotics_init)?;
    let runner = SlugsRunner::from_env();
    let opts = SolveOptions {
        semantics: semantics(args.robotics_init),
        max_states: args.max_states,
        max_graph_bytes: args.max_memory.saturating_mul(1 << 20),
        strategy: false,
        counter_strategy: false,
        deadline: None,
    };
    let mut header: Vec<String> = ["spec", "explicit", "explicit_s", "bdd", "bdd_s"]
        .map(String::from)
        .to_vec();
    let name_w = jobs.iter().map(|j| j.name.len()).max().unwrap_or(0).max(4);
    let mut widths = vec![name_w, 12, 10, 12, 10];
    if runner.is_some() {
        header.extend(["slugs", "slugs_s"].map(String::from));
        widths.extend([12, 10]);
    }
    header.push("agree".into());
    widths.push(5);
    let table = Table { widths };
    if !args.json {
        println!("{}", table.line(&header));
    }
    let (mut disagree, mut failed) = (0usize, 0usize);
    let n = jobs.len();
    for (k, job) in jobs.iter().enumerate() {
        eprintln!("[{}/{n}] {}", k + 1, job.name);
        let mut cells = Vec::new();
        for b in [Backend::Explicit, Backend::Bdd] {
            let (ours, _, _, seconds, _) = solve_one(&job.path, b, &opts);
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
            });
        }
        if let Some(r) = &runner {
            let run = r.run(&job.path, args.robotics_init, timeout);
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
            });
        }
        for c in &cells {
            if let Some(e) = &c.error {
                eprintln!("error: {} on {}: {e}", c.backend, job.path.display());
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
        if args.json {
            let per: serde_json::Map<String, serde_json::Value> = cells
                .iter()
                .map(|c| {
                    (
                        c.backend.to_string(),
                        serde_json::json!({
                            "answer": c.answer,
                            "seconds": c.seconds,
                            "error": c.error,
                        }),
                    )
                })
                .collect();
            let doc = serde_json::json!({
                "spec": job.name,
                "path": job.path.display().to_string(),
                "semantics": semantics_name(opts.semantics),
                "expected": job.expected,
                "backends": per,
                "agree": agree,
            });
            println!("{doc}");
        } else {
            let mut row = vec![job.name.clone()];
            for c in &cells {
                row.push(c.answer.to_string());
                row.push(secs(c.seconds));
            }
            row.push(agree.to_string());
            println!("{}", table.line(&row));
        }
    }
    eprintln!("{n} specs: {disagree} disagree, {failed} backend errors");
    Ok(if disagree > 0 || failed > 0 {
        EXIT_ERROR
    } else {
        0
    })
}
