//! `taskrepair demo`: the paper's pipeline on the bundled data, end to end. For each
//! domain: learn a skill model from `datasets/<domain>/transitions.csv`, then for each
//! of the domain's tasks ([`task`]) encode and synthesize it on the learned model; run a
//! realizable one in closed loop; explain an unrealizable one, repair it by each method,
//! verify, apply a verified suggestion and run the repaired task in closed loop (the
//! suggested skills as scripted moves, `domains::simulate`). Everything is written
//! under `--out` (default `report/`), with `summary.json` ([`summary`]) and the report
//! (`README.md`, [`crate::cli::report`]).

pub mod summary;
pub mod task;

use super::learn::{learn_dataset, read_dataset, Dataset};
use super::output::write_atomic;
use super::progress::Progress;
use super::repair::MethodArg;
use super::CliError;
use crate::domains::{self, Domain, ModelChange};
use crate::learn::ica::PAPER_COMPONENTS;
use crate::learn::LearnOptions;
use crate::repair::Method;
use crate::skills::encode::encode_skills;
use crate::skills::SkillModel;
use std::path::{Path, PathBuf};
use std::time::Instant;
use summary::{DemoSummary, DomainResult, LearnFigures};

/// Exit code of `demo` when some task did not come out as expected (listed on stderr).
pub const EXIT_DEMO_FAILED: i32 = 2;

/// Arguments of `taskrepair demo`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  taskrepair demo                         # everything, into report/\n  \
taskrepair demo --domains vials --out /tmp/r --methods sat\n\n\
Exit code 0: every task came out as the domain expects and every unrealizable one got a \
verified repair; 2: something did not (listed); 1: an error."
)]
pub struct DemoArgs {
    /// Write everything here (created if missing).
    #[arg(long, value_name = "DIR", default_value = "report")]
    pub out: PathBuf,
    /// The bundled data (`DIR/<domain>/transitions.csv`).
    #[arg(long, value_name = "DIR", default_value = "datasets")]
    pub datasets: PathBuf,
    /// Only these domains (`blocks`, `plates`, `vials`), in this order.
    #[arg(long, value_delimiter = ',', value_name = "DOMAIN")]
    pub domains: Vec<String>,
    /// The repair methods, in this order.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "sat,enumerate,synthesis"
    )]
    pub methods: Vec<MethodArg>,
    /// Seconds each repair run may take (a run stopped by it is reported as stopped).
    #[arg(long, value_name = "SECS", default_value_t = 20.0, allow_hyphen_values = true,
          value_parser = super::limits::parse_seconds)]
    pub time_per_run: f64,
    /// Closed-loop runs per task (1 or more).
    #[arg(long, default_value_t = 100, allow_hyphen_values = true,
          value_parser = super::limits::parse_positive)]
    pub runs: usize,
    /// Steps per run (1 or more).
    #[arg(long, default_value_t = 60, allow_hyphen_values = true,
          value_parser = super::limits::parse_positive)]
    pub steps: usize,
    /// Seed of the simulations.
    #[arg(long, default_value_t = 1, allow_hyphen_values = true,
          value_parser = super::limits::parse_u64)]
    pub seed: u64,
    /// Verify the first K suggestions of each repair run.
    #[arg(long, value_name = "K", default_value_t = 3, allow_hyphen_values = true,
          value_parser = super::limits::parse_positive)]
    pub verify: usize,
}

/// The demo's settings, shared by every task.
pub struct DemoOptions {
    /// Closed-loop runs.
    pub runs: usize,
    /// Steps per run.
    pub steps: usize,
    /// Seed.
    pub seed: u64,
    /// Repair methods.
    pub methods: Vec<Method>,
    /// Seconds per repair run.
    pub time_per_run: f64,
    /// Suggestions verified per run.
    pub verify: usize,
    /// Suggestions kept (and written to the JSON lines) per run.
    pub keep_suggestions: usize,
    /// Verified suggestions tried in closed loop, at most.
    pub apply_tries: usize,
}

/// What a task step needs: the domain, where to write, the settings, the progress.
pub struct Ctx<'a> {
    /// The domain.
    pub domain: &'a dyn Domain,
    /// The out folder.
    pub out: &'a Path,
    /// The settings.
    pub opts: &'a DemoOptions,
    /// The spinner on stderr (drawn on a terminal only).
    pub bar: &'a Progress,
}

impl Ctx<'_> {
    /// Writes `file` in the domain's folder; its path relative to the out folder.
    pub fn put(&self, file: &str, bytes: &[u8]) -> Result<String, CliError> {
        let rel = format!("{}/{file}", self.domain.name());
        write_atomic(&self.out.join(&rel), bytes)?;
        Ok(rel)
    }

    /// Names the stage being worked on (the spinner's message).
    pub fn stage(&self, what: &str) {
        self.bar.message(format!("{}: {what}", self.domain.name()));
    }

    /// A finished step, as one line on stderr.
    pub fn line(&self, text: &str) {
        self.bar.note(text);
    }
}

/// The method of a command-line value.
fn method(m: MethodArg) -> Method {
    match m {
        MethodArg::Sat => Method::Sat,
        MethodArg::Enumerate => Method::Enumerate,
        MethodArg::Synthesis => Method::Synthesis,
    }
}

/// Runs `demo`: 0 when everything came out as expected, [`EXIT_DEMO_FAILED`] otherwise.
pub fn run(args: &DemoArgs) -> Result<i32, CliError> {
    let start = Instant::now();
    let names: Vec<String> = if args.domains.is_empty() {
        domains::names().iter().map(|s| s.to_string()).collect()
    } else {
        args.domains.clone()
    };
    let mut picked: Vec<Box<dyn Domain>> = Vec::new();
    for n in &names {
        picked.push(domains::by_name(n).ok_or_else(|| {
            CliError::Other(format!(
                "--domains {n}: no such domain (known: {})",
                domains::names().join(", ")
            ))
        })?);
    }
    let opts = DemoOptions {
        runs: args.runs,
        steps: args.steps,
        seed: args.seed,
        methods: args.methods.iter().copied().map(method).collect(),
        time_per_run: args.time_per_run,
        verify: args.verify,
        keep_suggestions: 100,
        apply_tries: 3,
    };
    let bar = Progress::spinner();
    let mut summary = DemoSummary {
        command: command_line(args),
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        ..DemoSummary::default()
    };
    for d in &picked {
        std::fs::create_dir_all(args.out.join(d.name()))
            .map_err(|e| CliError::io(args.out.join(d.name()), e))?;
        let ctx = Ctx {
            domain: d.as_ref(),
            out: &args.out,
            opts: &opts,
            bar: &bar,
        };
        summary.domains.push(run_domain(&ctx, &args.datasets)?);
    }
    bar.finish();
    summary.seconds = start.elapsed().as_secs_f64();
    summary.load = load_average();
    let json =
        serde_json::to_string_pretty(&summary).map_err(|e| CliError::Other(e.to_string()))?;
    write_atomic(&args.out.join("summary.json"), json.as_bytes())?;
    let readme = super::report::write_report(&args.out, &summary)?;
    say!("{}", summary_table(&summary))?;
    say!(
        "written to {}/ (report: {}); {:.1} s on {} cores",
        args.out.display(),
        readme.display(),
        summary.seconds,
        summary.cores
    )?;
    let failures = failures(&summary);
    for f in &failures {
        eprintln!("not as expected: {f}");
    }
    Ok(if failures.is_empty() {
        0
    } else {
        EXIT_DEMO_FAILED
    })
}

/// The options as a command line (for the report).
fn command_line(args: &DemoArgs) -> String {
    let methods: Vec<&str> = args.methods.iter().map(|&m| method(m).name()).collect();
    let mut c = format!(
        "taskrepair demo --out {} --methods {} --time-per-run {} --runs {} --steps {} --seed {} --verify {}",
        args.out.display(),
        methods.join(","),
        args.time_per_run,
        args.runs,
        args.steps,
        args.seed,
        args.verify
    );
    if !args.domains.is_empty() {
        c.push_str(&format!(" --domains {}", args.domains.join(",")));
    }
    c
}

/// The one-minute load average (Linux `/proc/loadavg`).
fn load_average() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// Learns the domain's model and runs each of its tasks.
fn run_domain(ctx: &Ctx<'_>, datasets: &Path) -> Result<DomainResult, CliError> {
    let d = ctx.domain;
    ctx.stage("learning");
    let ds = read_dataset(&datasets.join(d.name()))?;
    let (model, learn) = learn_model(&ds)?;
    ctx.line(&format!(
        "{}: learned {} symbols over {} factors, {} partitions of {} skills from {} transitions ({:.2} s)",
        d.name(),
        learn.symbols,
        learn.factors,
        learn.partitions,
        learn.given_skills,
        learn.transitions,
        learn.seconds
    ));
    let model_file = ctx.put("learned.skills.json", model.to_json().as_bytes())?;
    // A camera model's picture also shows its image components.
    let symbols_png = match crate::skills::figure::symbols_png(&model).ok() {
        Some(bytes) => Some(ctx.put("symbols.png", &bytes)?),
        None => None,
    };
    let expected = d.expected_repairs();
    let mut tasks = Vec::new();
    for t in d.tasks() {
        let (m, words) = variant(d, &t.name, &ds, &model)?;
        let max_new = expected
            .iter()
            .find(|r| r.task == t.name)
            .map_or(1, |r| r.add.len().max(1));
        let posed = task::Posed {
            task: &t,
            model: &m,
            model_words: &words,
            max_new,
        };
        tasks.push(task::run_task(ctx, &posed)?);
    }
    Ok(DomainResult {
        domain: d.name().to_string(),
        learn,
        model: model_file,
        symbols_png,
        tasks,
    })
}

/// Learns from a read dataset as `learn` does; the model and Table 1's figures.
fn learn_model(ds: &Dataset) -> Result<(SkillModel, LearnFigures), CliError> {
    let t = Instant::now();
    let learned = learn_dataset(ds, PAPER_COMPONENTS, &LearnOptions::default(), &|_| {})?;
    let seconds = t.elapsed().as_secs_f64();
    let spec = encode_skills(&learned.model).map_err(|e| CliError::Other(e.to_string()))?;
    let formulas = spec.env_trans.len()
        + spec.sys_trans.len()
        + spec.env_trans_hard.len()
        + spec.sys_trans_hard.len();
    let r = &learned.report;
    let figures = LearnFigures {
        given_skills: r.given_skills,
        partitions: r.partitions,
        symbols: learned.model.symbols.len(),
        factors: learned.model.factors.len(),
        formulas,
        transitions: r.transitions,
        seconds,
    };
    Ok((learned.model, figures))
}

/// The model task `task` is posed over, made from the learned `model` as the domain
/// says (a skill removed, or the model learned anew without a skill's data), and that
/// model in words.
fn variant(
    d: &dyn Domain,
    task: &str,
    ds: &Dataset,
    model: &SkillModel,
) -> Result<(SkillModel, String), CliError> {
    match d.model_change(task) {
        ModelChange::Unchanged => Ok((model.clone(), "learned".into())),
        ModelChange::WithoutSkill(name) => {
            let mut m = model.clone();
            m.skills.retain(|s| s.name != name);
            Ok((m, format!("learned, without skill {name}")))
        }
        ModelChange::WithoutData(name) => {
            let data = ds.data.without_skill(&name).ok_or_else(|| {
                CliError::Other(format!("{}: the data has no skill `{name}`", d.name()))
            })?;
            let less = Dataset {
                data,
                image: ds.image,
            };
            Ok((
                learn_model(&less)?.0,
                format!("learned without {name}'s transitions"),
            ))
        }
    }
}

/// The table printed at the end: one row per task.
fn summary_table(s: &DemoSummary) -> String {
    let mut out = String::from(
        "domain\ttask\tanswer\tclosed loop\tcore\trepairs (suggestions per method)\tapplied\trepaired closed loop\n",
    );
    let loop_cell = |sim: Option<&summary::SimFigures>| {
        sim.map_or("-".to_string(), |s| {
            format!("{}/{} runs all goals", s.runs_all_goals, s.runs)
        })
    };
    for d in &s.domains {
        for t in &d.tasks {
            let repairs: Vec<String> = t
                .repairs
                .iter()
                .map(|r| {
                    format!(
                        "{} {}{}",
                        r.method,
                        r.suggestions,
                        if r.complete { "" } else { "+" }
                    )
                })
                .collect();
            out.push_str(&format!(
                "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n",
                d.domain,
                t.task,
                if t.realizable {
                    "realizable"
                } else {
                    "unrealizable"
                },
                loop_cell(t.simulation.as_ref()),
                t.explanation
                    .as_ref()
                    .map_or("-".to_string(), |e| format!("{} lines", e.core_lines)),
                if repairs.is_empty() {
                    "-".to_string()
                } else {
                    repairs.join(", ")
                },
                t.applied
                    .as_ref()
                    .map_or("-".to_string(), |a| format!("{} #{}", a.method, a.index)),
                loop_cell(t.applied.as_ref().and_then(|a| a.simulation.as_ref())),
            ));
        }
    }
    out.trim_end().to_string()
}

/// What did not come out as expected: a task whose answer differs from the domain's,
/// an unrealizable task without an explanation or without an applied, realizable
/// repair.
pub fn failures(s: &DemoSummary) -> Vec<String> {
    let mut out = Vec::new();
    for d in &s.domains {
        for t in &d.tasks {
            let name = format!("{}/{}", d.domain, t.task);
            if t.realizable != t.expected_realizable {
                out.push(format!(
                    "{name} is {}realizable on the learned model; the ground truth's is {}",
                    if t.realizable { "" } else { "un" },
                    if t.expected_realizable {
                        "realizable"
                    } else {
                        "not"
                    }
                ));
            }
            if t.realizable {
                continue;
            }
            if t.explanation.is_none() {
                out.push(format!("{name}: no explanation"));
            }
            match &t.applied {
                None => out.push(format!("{name}: no verified repair")),
                Some(a) if a.simulation.is_none() => {
                    out.push(format!("{name}: the repaired task is still unrealizable"))
                }
                Some(_) => {}
            }
        }
    }
    out
}
