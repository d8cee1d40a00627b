//! `taskrepair bench`: solve every spec of some folders, compare each answer with the
//! folder's `expected.tsv` and (when `SLUGS` and `SLUGS_COMPILER` are set) with Slugs run
//! on the same file, and print a table or JSON lines.

use super::backend::{self, Backend, SolveError};
use super::jsonl;
use super::limits::{Limits, EXIT_LIMIT};
use super::progress::Progress;
use super::slugs::{SlugsOutcome, SlugsRun, SlugsRunner};
use super::{semantics, semantics_name, CliError, EXIT_ERROR};
use crate::game::{self, GameError, Profile, Solution, SolveOptions, SolveStats};
use crate::spec::Spec;
use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Arguments of `taskrepair bench`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair bench ../shared/conformance/families --jsonl rows.jsonl
  SLUGS=... SLUGS_COMPILER=... taskrepair bench DIR --timeout 120 --isolate

Exit code 0: every row agrees; 1: a row disagrees or fails; 3: --time-limit passed.")]
pub struct BenchArgs {
    /// Folders whose `*.structuredslugs` and `*.slugsin` files are solved (sorted by
    /// name); single spec files are accepted too. Expected answers are read from
    /// `DIR/expected.tsv`, or else from `DIR.expected.tsv` beside the folder.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Use the robotics initial-state semantics (and the `slugs_robotics` column).
    #[arg(long)]
    pub robotics_init: bool,
    /// Print one JSON object per spec (JSON lines) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write every row, as soon as it is finished, as one JSON line to this file
    /// (flushed per line, so an interrupted run keeps every row it reported).
    #[arg(long, value_name = "FILE")]
    pub jsonl: Option<PathBuf>,
    /// Limits: `--max-states`/`--max-memory` per spec (a spec over them is reported as
    /// `state limit`); `--time-limit` for the whole run (the spec running then is
    /// reported as `time limit`, the rest are skipped).
    #[command(flatten)]
    pub limits: Limits,
    /// Seconds after which a Slugs run (and Slugs' compiler) is killed.
    #[arg(long, value_name = "SECS", default_value_t = 120.0, allow_hyphen_values = true,
          value_parser = super::limits::parse_seconds)]
    pub timeout: f64,
    /// Our solver: `explicit`, `bdd` or `auto` (the `backend` column says which one
    /// answered).
    #[arg(long, value_enum, default_value_t = Backend::Explicit)]
    pub backend: Backend,
    /// Worker threads of our solver (a rayon pool of this size; 0: one per core), e.g.
    /// `--threads 1` and `--threads 2` to measure what the second core brings.
    #[arg(long, value_name = "N", default_value_t = 0, allow_hyphen_values = true,
          value_parser = super::limits::parse_count)]
    pub threads: usize,
    /// Run each spec of ours in a child process (this program, one spec), so that the
    /// peak memory column (`rss_MiB`) is that spec's alone rather than the run's so far.
    #[arg(long)]
    pub isolate: bool,
}

/// One spec to run.
#[derive(Debug)]
pub(crate) struct Job {
    /// Its file.
    pub(crate) path: PathBuf,
    /// The name shown (with the folder when several were given).
    pub(crate) name: String,
    /// The expected answer from the folder's `expected.tsv`, if any.
    pub(crate) expected: Option<String>,
}

/// What our solver said about one spec.
#[derive(Debug)]
pub(crate) enum Ours {
    Answer(bool),
    StateLimit,
    TimeLimit,
    Error(String),
}

impl Ours {
    /// `realizable`, `unrealizable`, `state limit` or `error`.
    pub(crate) fn as_str(&self) -> &'static str {
        match self {
            Ours::Answer(true) => "realizable",
            Ours::Answer(false) => "unrealizable",
            Ours::StateLimit => "state limit",
            Ours::TimeLimit => "time limit",
            Ours::Error(_) => "error",
        }
    }
}

/// Whether our answer `ours` agrees with an expected answer such as `realizable` or
/// `unrealizable-by-construction`; `None` when the expected value is no answer.
pub fn expected_answer(expected: &str) -> Option<bool> {
    match expected
        .strip_suffix("-by-construction")
        .unwrap_or(expected)
    {
        "realizable" => Some(true),
        "unrealizable" => Some(false),
        _ => None,
    }
}

/// Reads the answers column (`slugs` or `slugs_robotics`) of an `expected.tsv`.
pub fn read_expected(path: &Path, robotics: bool) -> Result<HashMap<String, String>, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| CliError::io(path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split('\t').collect();
    let want = if robotics { "slugs_robotics" } else { "slugs" };
    let col = |name: &str| {
        header.iter().position(|h| h.trim() == name).ok_or_else(|| {
            CliError::Other(format!(
                "{}: no column '{name}' in the header",
                path.display()
            ))
        })
    };
    let (file_col, answer_col) = (col("file")?, col(want)?);
    let mut map = HashMap::new();
    for line in lines.filter(|l| !l.trim().is_empty()) {
        let cells: Vec<&str> = line.split('\t').collect();
        if let (Some(f), Some(a)) = (cells.get(file_col), cells.get(answer_col)) {
            map.insert(f.trim().to_string(), a.trim().to_string());
        }
    }
    Ok(map)
}

/// The expected answers for the specs of `dir`: `dir/expected.tsv`, else
/// `dir.expected.tsv` beside it, else none.
fn expected_for(dir: &Path, robotics: bool) -> Result<HashMap<String, String>, CliError> {
    let inside = dir.join("expected.tsv");
    if inside.is_file() {
        return read_expected(&inside, robotics);
    }
    if let Some(name) = dir.file_name() {
        let mut sibling = name.to_os_string();
        sibling.push(".expected.tsv");
        let beside = dir.with_file_name(sibling);
        if beside.is_file() {
            return read_expected(&beside, robotics);
        }
    }
    Ok(HashMap::new())
}

fn is_spec(p: &Path) -> bool {
    matches!(
        p.extension().and_then(|e| e.to_str()),
        Some("structuredslugs" | "slugsin")
    )
}

/// The files of `jobs`: the inputs an output of the run must not replace.
pub(crate) fn job_paths(jobs: &[Job]) -> Vec<&Path> {
    jobs.iter().map(|j| j.path.as_path()).collect()
}

/// Lists the specs of every folder or file (sorted by file name within each folder),
/// with the expected answers of `robotics_init`'s column.
pub(crate) fn collect(dirs: &[PathBuf], robotics_init: bool) -> Result<Vec<Job>, CliError> {
    let several = dirs.len() > 1;
    let mut jobs = Vec::new();
    for dir in dirs {
        let (folder, mut files) = if dir.is_file() {
            let parent = dir.parent().unwrap_or(Path::new(".")).to_path_buf();
            (parent, vec![dir.clone()])
        } else {
            let entries = std::fs::read_dir(dir).map_err(|e| CliError::io(dir, e))?;
            let mut files = Vec::new();
            for entry in entries {
                let p = entry.map_err(|e| CliError::io(dir, e))?.path();
                if p.is_file() && is_spec(&p) {
                    files.push(p);
                }
            }
            if files.is_empty() {
                eprintln!(
                    "warning: no .structuredslugs or .slugsin files in {}",
                    dir.display()
                );
            }
            (dir.clone(), files)
        };
        files.sort();
        let expected = expected_for(&folder, robotics_init)?;
        for path in files {
            let file = path
                .file_name()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            let name = match (several, folder.file_name()) {
                (true, Some(f)) => format!("{}/{file}", f.to_string_lossy()),
                _ => file.clone(),
            };
            jobs.push(Job {
                expected: expected.get(&file).cloned(),
                path,
                name,
            });
        }
    }
    Ok(jobs)
}

/// What [`solve_one`] returns.
pub(crate) struct OneRun {
    /// Our answer, or why there is none.
    pub(crate) ours: Ours,
    /// The solver's statistics, with an answer.
    pub(crate) stats: Option<SolveStats>,
    /// The backend that answered.
    pub(crate) used: Option<Backend>,
    /// Seconds in all, reading the spec included.
    pub(crate) seconds: f64,
    /// Seconds reading the spec.
    pub(crate) parse_seconds: f64,
}

impl OneRun {
    /// A run without an answer (no statistics, no backend).
    fn without_answer(ours: Ours, seconds: f64, parse_seconds: f64) -> OneRun {
        OneRun {
            ours,
            stats: None,
            used: None,
            seconds,
            parse_seconds,
        }
    }
}

/// Reads and solves one spec; a panic in the reader or solver becomes an error row.
pub(crate) fn solve_one(path: &Path, backend: Backend, opts: &SolveOptions) -> OneRun {
    guarded(path, |spec| {
        backend::solve(spec, backend, opts).map(|(sol, used)| (sol, used, None))
    })
    .0
}

/// [`solve_one`] with the explicit solver's [`Profile`] when it answered.
pub(crate) fn solve_one_profiled(
    path: &Path,
    backend: Backend,
    opts: &SolveOptions,
) -> (OneRun, Option<Profile>) {
    guarded(path, |spec| match backend {
        Backend::Explicit => game::solve_profiled(spec, opts)
            .map(|(sol, p)| (sol, Backend::Explicit, Some(p)))
            .map_err(SolveError::from),
        _ => backend::solve(spec, backend, opts).map(|(sol, used)| (sol, used, None)),
    })
}

/// What a solver closure gives [`guarded`].
type Solved = Result<(Solution, Backend, Option<Profile>), SolveError>;

/// Reads `path` and runs `solve` on it, turning limits, errors and panics into rows.
fn guarded(path: &Path, solve: impl FnOnce(&Spec) -> Solved) -> (OneRun, Option<Profile>) {
    let start = Instant::now();
    let result = catch_unwind(AssertUnwindSafe(|| {
        let spec = Spec::read_file(path)?;
        let parsed = start.elapsed().as_secs_f64();
        Ok::<_, CliError>((solve(&spec), parsed))
    }));
    let seconds = start.elapsed().as_secs_f64();
    match result {
        Ok(Ok((Ok((sol, used, profile)), parse))) => (
            OneRun {
                ours: Ours::Answer(sol.realizable),
                stats: Some(sol.stats),
                used: Some(used),
                seconds,
                parse_seconds: parse,
            },
            profile,
        ),
        Ok(Ok((Err(SolveError::Game(GameError::TimeLimit { .. })), parse))) => (
            OneRun::without_answer(Ours::TimeLimit, seconds, parse),
            None,
        ),
        Ok(Ok((Err(e), parse))) if e.is_limit() => (
            OneRun::without_answer(Ours::StateLimit, seconds, parse),
            None,
        ),
        Ok(Ok((Err(e), parse))) => (
            OneRun::without_answer(Ours::Error(e.to_string()), seconds, parse),
            None,
        ),
        Ok(Err(e)) => (
            OneRun::without_answer(Ours::Error(e.to_string()), seconds, seconds),
            None,
        ),
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "panic".to_string());
            let ours = Ours::Error(format!("panicked: {msg}"));
            (OneRun::without_answer(ours, seconds, seconds), None)
        }
    }
}

/// Peak resident memory of this process so far in KiB (`VmHWM` of
/// `/proc/self/status`), where the system reports it.
pub(crate) fn peak_rss_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// One spec measured.
pub(crate) struct Measured {
    /// The run.
    pub(crate) run: OneRun,
    /// The explicit solver's profile, when it answered.
    pub(crate) profile: Option<Profile>,
    /// The peak RSS in KiB, where the system reports it.
    pub(crate) rss_kib: Option<u64>,
}

/// How a child of [`run_isolated`] solves: backend, threads, semantics.
pub(crate) struct Isolated {
    /// The backend the child runs.
    pub(crate) backend: Backend,
    /// Its worker threads (0: one per core).
    pub(crate) threads: usize,
    /// Robotics initial-state semantics.
    pub(crate) robotics_init: bool,
}

/// Runs one spec of ours in a child process (`bench FILE --json` with the same
/// options, without Slugs) and reads its row back, so its peak RSS is its own.
pub(crate) fn run_isolated(path: &Path, child: &Isolated, opts: &SolveOptions) -> Measured {
    let start = Instant::now();
    let failed = |msg: String| {
        let t = start.elapsed().as_secs_f64();
        Measured {
            run: OneRun::without_answer(Ours::Error(msg), t, t),
            profile: None,
            rss_kib: None,
        }
    };
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => return failed(format!("cannot find this program to run a child: {e}")),
    };
    let mut cmd = std::process::Command::new(exe);
    cmd.arg("bench")
        .arg(path)
        .arg("--json")
        .args(["--max-states", &opts.max_states.to_string()])
        .args(["--max-memory", &(opts.max_graph_bytes >> 20).to_string()])
        .args(["--backend", child.backend.name()])
        .args(["--threads", &child.threads.to_string()])
        .env_remove("SLUGS")
        .env_remove("SLUGS_COMPILER")
        .stdin(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    if child.robotics_init {
        cmd.arg("--robotics-init");
    }
    if let Some(d) = opts.deadline {
        let left = d.at.saturating_duration_since(Instant::now()).as_secs_f64();
        cmd.args(["--time-limit", &format!("{:.3}", left.max(0.001))]);
    }
    let out = match cmd.output() {
        Ok(o) => o,
        Err(e) => return failed(format!("cannot run a child: {e}")),
    };
    let text = String::from_utf8_lossy(&out.stdout);
    let Some(doc) = text
        .lines()
        .rev()
        .find_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
    else {
        return failed(format!("the child stopped without a row ({})", out.status));
    };
    let ours = match doc["answer"].as_str() {
        Some("realizable") => Ours::Answer(true),
        Some("unrealizable") => Ours::Answer(false),
        Some("state limit") => Ours::StateLimit,
        Some("time limit") => Ours::TimeLimit,
        _ => Ours::Error(doc["error"].as_str().unwrap_or("unknown").to_string()),
    };
    let stats: Option<SolveStats> = serde_json::from_value(doc["stats"].clone()).ok();
    let profile: Option<Profile> = serde_json::from_value(doc["profile"].clone()).ok();
    let used = doc["backend"]
        .as_str()
        .and_then(|b| <Backend as clap::ValueEnum>::from_str(b, true).ok());
    Measured {
        run: OneRun {
            ours,
            stats,
            used,
            seconds: doc["seconds"].as_f64().unwrap_or(0.0),
            parse_seconds: doc["parse_seconds"].as_f64().unwrap_or(0.0),
        },
        profile,
        rss_kib: doc["rss_kib"].as_u64(),
    }
}

/// Mebibytes with one decimal.
fn mib(bytes: f64) -> String {
    format!("{:.1}", bytes / f64::from(1 << 20))
}

/// A rate in millions per second with two decimals.
fn mega_per_s(count: f64, seconds: f64) -> Option<String> {
    (seconds > 0.0).then(|| format!("{:.2}M", count / seconds / 1e6))
}

/// Fixed-width table output.
pub(crate) struct Table {
    /// Column widths (the first column is left-aligned, the others right-aligned).
    pub(crate) widths: Vec<usize>,
}

impl Table {
    /// One row, cells padded to the widths.
    pub(crate) fn line(&self, cells: &[String]) -> String {
        let mut s = String::new();
        for (i, (c, w)) in cells.iter().zip(&self.widths).enumerate() {
            if i == 0 {
                s.push_str(&format!("{c:<w$}"));
            } else {
                s.push_str(&format!("  {c:>w$}"));
            }
        }
        s.trim_end().to_string()
    }
}

/// Seconds with three decimals.
pub(crate) fn secs(s: f64) -> String {
    format!("{s:.3}")
}

/// Worker threads per core at the most: more only queue for the same cores.
const MAX_THREADS_PER_CORE: usize = 8;

/// `--threads N`, capped at [`MAX_THREADS_PER_CORE`] per core with a warning.
fn capped_threads(asked: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cap = cores * MAX_THREADS_PER_CORE;
    if asked > cap {
        eprintln!(
            "warning: --threads {asked} capped at {cap} ({MAX_THREADS_PER_CORE} per core, {cores} cores)"
        );
        cap
    } else {
        asked
    }
}

/// What `bench` and `compare` set up alike before their first job.
pub(crate) struct Setup {
    /// Slugs' time per spec.
    pub timeout: Duration,
    /// The specs found, in order.
    pub jobs: Vec<Job>,
    /// How to run Slugs, when `SLUGS` names it.
    pub runner: Option<SlugsRunner>,
    /// Our solver's options, the run's `--time-limit` counted from now.
    pub opts: SolveOptions,
    /// The `--jsonl` file, when asked for.
    pub stream: Option<jsonl::JsonlWriter>,
}

impl Setup {
    /// Checks `timeout`, collects the specs under `paths`, and opens `jsonl` (which
    /// must not be one of them).
    pub(crate) fn new(
        timeout: f64,
        paths: &[PathBuf],
        robotics_init: bool,
        limits: &Limits,
        jsonl: Option<&Path>,
    ) -> Result<Setup, CliError> {
        let timeout = positive_timeout(timeout)?;
        let start = Instant::now();
        let jobs = collect(paths, robotics_init)?;
        let runner = SlugsRunner::from_env();
        let opts = SolveOptions {
            semantics: semantics(robotics_init),
            ..limits.solve_options(start)
        };
        let stream = jsonl::open(jsonl, false, &job_paths(&jobs))?;
        Ok(Setup {
            timeout,
            jobs,
            runner,
            opts,
            stream,
        })
    }
}

/// Runs `each` on the jobs in turn under a progress bar naming the current one, until
/// the run's `deadline` passes; returns whether it stopped a job short of the last.
pub(crate) fn each_job(
    jobs: &[Job],
    deadline: Option<game::Deadline>,
    mut each: impl FnMut(&Job, &Progress) -> Result<(), CliError>,
) -> Result<bool, CliError> {
    let bar = Progress::bar(jobs.len() as u64);
    let mut stopped = false;
    for job in jobs {
        if deadline.is_some_and(|d| d.passed()) {
            stopped = true;
            break;
        }
        bar.message(&job.name);
        each(job, &bar)?;
    }
    bar.finish();
    Ok(stopped)
}

/// `--timeout SECS` as a duration; anything but a positive finite number is an error.
fn positive_timeout(secs: f64) -> Result<Duration, CliError> {
    if !(secs > 0.0 && secs.is_finite()) {
        return Err(CliError::Other(
            "--timeout must be a positive number of seconds".into(),
        ));
    }
    Ok(Duration::from_secs_f64(secs))
}

/// What every spec of a run is solved with.
struct Plan<'a> {
    /// The command line.
    args: &'a BenchArgs,
    /// Slugs, when `SLUGS` and `SLUGS_COMPILER` are set.
    runner: Option<SlugsRunner>,
    /// The limits and semantics of every solve; its deadline is the run's.
    opts: SolveOptions,
    /// How long a Slugs run may take.
    timeout: Duration,
    /// The worker threads our solver runs on (when not `--isolate`).
    pool: rayon::ThreadPool,
}

/// What the rows reported so far add up to.
#[derive(Default)]
struct Tally {
    /// Rows reported.
    done: usize,
    /// Rows whose answer differs from a reference.
    disagree: usize,
    /// Rows where our solver failed.
    errors: usize,
    /// Rows where a state, memory or time limit stopped our solver.
    limits: usize,
    /// Whether `--time-limit` passed before every spec was run.
    out_of_time: bool,
}

impl Tally {
    /// Counts a row with our answer `ours` and its agreement `agree`.
    fn count(&mut self, ours: &Ours, agree: &str) {
        match ours {
            Ours::StateLimit | Ours::TimeLimit => self.limits += 1,
            Ours::Error(_) => self.errors += 1,
            Ours::Answer(_) => {}
        }
        if agree == "NO" && !matches!(ours, Ours::Error(_)) {
            self.disagree += 1;
        }
    }
}

/// One spec's results: ours, Slugs' and how they compare.
struct Row<'a> {
    /// The spec.
    job: &'a Job,
    /// Our run (its peak RSS the spec's own with `--isolate`).
    ours: Measured,
    /// Slugs on the same spec.
    slugs: SlugsSide,
    /// Slugs' seconds over ours, when both answered in time.
    ratio: Option<f64>,
    /// `yes`, `NO` or `-` (nothing to compare with, or a limit).
    agree: &'static str,
}

/// Slugs' part of a row.
struct SlugsSide {
    /// Its run, when it ran.
    run: Option<SlugsRun>,
    /// The time it was given.
    timeout: Duration,
    /// Whether it was killed at `timeout`.
    timed_out: bool,
    /// Its seconds, unless it failed.
    seconds: Option<f64>,
}

/// Runs `bench`; returns 0 when every row agrees with every reference it has, 1 otherwise.
pub fn run(args: &BenchArgs) -> Result<i32, CliError> {
    let Setup {
        timeout,
        jobs,
        runner,
        opts,
        mut stream,
    } = Setup::new(
        args.timeout,
        &args.dirs,
        args.robotics_init,
        &args.limits,
        args.jsonl.as_deref(),
    )?;
    let threads = capped_threads(args.threads);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::Other(format!("cannot start {} threads: {e}", args.threads)))?;
    let plan = Plan {
        args,
        runner,
        opts,
        timeout,
        pool,
    };
    let table = print_header(&plan, &jobs)?;
    let mut tally = Tally::default();
    let stopped = each_job(&jobs, plan.opts.deadline, |job, bar| {
        bench_job(&plan, job, &table, bar, stream.as_mut(), &mut tally)
    })?;
    tally.out_of_time |= stopped;
    Ok(finish(&tally, jobs.len(), plan.opts.deadline))
}

/// The table of the run's columns, its header printed unless `--json`.
fn print_header(plan: &Plan, jobs: &[Job]) -> Result<Table, CliError> {
    let mut header: Vec<String> = [
        "spec",
        "answer",
        "expected",
        "agree",
        "ours_s",
        "backend",
        "states",
        "edges",
        "graph_MiB",
        "rss_MiB",
        "states/s",
        "visits/s",
    ]
    .map(String::from)
    .to_vec();
    if plan.runner.is_some() {
        header.extend(["slugs_s", "slugs", "ratio"].map(String::from));
    }
    let name_w = jobs.iter().map(|j| j.name.len()).max().unwrap_or(0).max(4);
    let exp_w = jobs
        .iter()
        .filter_map(|j| j.expected.as_ref().map(String::len))
        .max()
        .unwrap_or(0)
        .max(8);
    let mut widths = vec![name_w, 12, exp_w, 5, 8, 8, 10, 10, 9, 8, 8, 8];
    if plan.runner.is_some() {
        widths.extend([8, 12, 7]);
    }
    let table = Table { widths };
    if !plan.args.json {
        say!("{}", table.line(&header))?;
    }
    Ok(table)
}

/// Solves one spec, with Slugs too when it is set up, counts it in `tally` and
/// reports its row.
fn bench_job(
    plan: &Plan,
    job: &Job,
    table: &Table,
    bar: &Progress,
    stream: Option<&mut jsonl::JsonlWriter>,
    tally: &mut Tally,
) -> Result<(), CliError> {
    let measured = run_ours(plan, job);
    let run = &measured.run;
    if let Ours::Error(msg) = &run.ours {
        bar.note(&format!("error: {msg}"));
    }
    tally.out_of_time |= matches!(run.ours, Ours::TimeLimit);
    let slugs = run_slugs(plan, job, bar, tally.out_of_time);
    let agree = agreement(job, &run.ours, slugs.run.as_ref());
    tally.count(&run.ours, agree);
    let ratio = match (&run.stats, slugs.seconds) {
        (Some(_), Some(s)) if !slugs.timed_out && run.seconds > 0.0 => Some(s / run.seconds),
        _ => None,
    };
    let row = Row {
        job,
        ours: measured,
        slugs,
        ratio,
        agree,
    };
    let doc = json_row(plan, &row);
    // The file first: a row shown on stdout is always already in the file.
    if let Some(w) = stream {
        w.write(&doc)?;
    }
    tally.done += 1;
    bar.inc();
    if plan.args.json {
        bar.suspend(|| say!("{doc}"))?;
    } else {
        let cells = text_row(&row);
        bar.suspend(|| say!("{}", table.line(&cells)))?;
    }
    Ok(())
}

/// Our solver on one spec, in a child process with `--isolate`, else on the pool.
fn run_ours(plan: &Plan, job: &Job) -> Measured {
    let args = plan.args;
    if args.isolate {
        let child = Isolated {
            backend: args.backend,
            threads: args.threads,
            robotics_init: args.robotics_init,
        };
        run_isolated(&job.path, &child, &plan.opts)
    } else {
        let (run, profile) = plan
            .pool
            .install(|| solve_one_profiled(&job.path, args.backend, &plan.opts));
        Measured {
            run,
            profile,
            rss_kib: peak_rss_kib(),
        }
    }
}

/// Slugs on one spec, unless it is not set up or the run is out of time; a failure
/// is a warning.
fn run_slugs(plan: &Plan, job: &Job, bar: &Progress, out_of_time: bool) -> SlugsSide {
    // Slugs gets what is left of the run's time limit, at most --timeout.
    let timeout = plan.opts.deadline.map_or(plan.timeout, |d| {
        plan.timeout
            .min(d.at.saturating_duration_since(Instant::now()))
    });
    let run: Option<SlugsRun> = plan
        .runner
        .as_ref()
        .filter(|_| !out_of_time && !timeout.is_zero())
        .map(|r| r.run(&job.path, plan.args.robotics_init, timeout));
    if let Some(SlugsRun {
        outcome: SlugsOutcome::Failed(msg),
        ..
    }) = &run
    {
        bar.note(&format!("warning: slugs on {}: {msg}", job.path.display()));
    }
    let timed_out = matches!(
        run,
        Some(SlugsRun {
            outcome: SlugsOutcome::Timeout,
            ..
        })
    );
    let seconds = run
        .as_ref()
        .filter(|s| !matches!(s.outcome, SlugsOutcome::Failed(_)))
        .map(|s| s.seconds);
    SlugsSide {
        run,
        timeout,
        timed_out,
        seconds,
    }
}

/// Whether `ours` agrees with the expected answer and Slugs' (the references there
/// are): `yes`, `NO`, or `-` when there are none or a limit stopped our solver.
fn agreement(job: &Job, ours: &Ours, slugs: Option<&SlugsRun>) -> &'static str {
    let mut refs: Vec<bool> = Vec::new();
    refs.extend(job.expected.as_deref().and_then(expected_answer));
    refs.extend(slugs.and_then(|s| s.outcome.realizable()));
    match ours {
        _ if refs.is_empty() => "-",
        Ours::StateLimit | Ours::TimeLimit => "-",
        Ours::Answer(b) if refs.iter().all(|r| r == b) => "yes",
        _ => "NO",
    }
}

/// One row as JSON (`--json` and `--jsonl`).
fn json_row(plan: &Plan, row: &Row) -> serde_json::Value {
    let (job, run) = (row.job, &row.ours.run);
    let ours = &run.ours;
    serde_json::json!({
        "spec": job.name,
        "path": job.path.display().to_string(),
        "semantics": semantics_name(plan.opts.semantics),
        "answer": ours.as_str(),
        "backend": run.used.map(Backend::name),
        "error": match ours { Ours::Error(m) => Some(m.clone()), _ => None },
        "expected": job.expected,
        "agree": row.agree,
        "seconds": run.seconds,
        "parse_seconds": run.parse_seconds,
        "stats": run.stats,
        "profile": row.ours.profile,
        "rss_kib": row.ours.rss_kib,
        "isolated": plan.args.isolate,
        "slugs_answer": row.slugs.run.as_ref().map(|s| s.outcome.as_str()),
        "slugs_seconds": row.slugs.seconds,
        "slugs_timed_out": row.slugs.timed_out,
        "ratio": row.ratio,
    })
}

/// One row's table cells, in the columns of [`print_header`].
fn text_row(row: &Row) -> Vec<String> {
    let dash = || "-".to_string();
    let (job, run) = (row.job, &row.ours.run);
    let stats = run.stats.as_ref();
    let mut cells = vec![
        job.name.clone(),
        run.ours.as_str().to_string(),
        job.expected.clone().unwrap_or_else(dash),
        row.agree.to_string(),
        secs(run.seconds),
        run.used.map_or_else(dash, |b| b.name().to_string()),
        stats.map_or_else(dash, |s| s.states.to_string()),
        stats.map_or_else(dash, |s| s.edges.to_string()),
        stats.map_or_else(dash, |s| mib(s.graph_bytes as f64)),
        row.ours
            .rss_kib
            .map_or_else(dash, |k| mib(k as f64 * 1024.0)),
        stats
            .and_then(|s| mega_per_s(s.states as f64, s.build_seconds))
            .unwrap_or_else(dash),
        row.ours
            .profile
            .as_ref()
            .and_then(|p| mega_per_s(p.edge_visits as f64, p.fixpoint_seconds))
            .unwrap_or_else(dash),
    ];
    if let Some(s) = &row.slugs.run {
        cells.push(match (&s.outcome, row.slugs.timed_out) {
            (_, true) => format!(">{}", row.slugs.timeout.as_secs_f64()),
            (SlugsOutcome::Failed(_), _) => dash(),
            _ => secs(s.seconds),
        });
        cells.push(s.outcome.as_str().to_string());
        cells.push(row.ratio.map_or_else(dash, |r| format!("{r:.2}")));
    }
    cells
}

/// Prints the run's summary on stderr and returns the exit code of [`run`].
fn finish(tally: &Tally, n: usize, deadline: Option<game::Deadline>) -> i32 {
    let Tally {
        done,
        disagree,
        errors,
        limits,
        out_of_time,
    } = *tally;
    eprintln!(
        "{done} specs: {} agree or unchecked, {disagree} disagree, {limits} over a limit, {errors} errors",
        done - disagree - errors - limits
    );
    if out_of_time {
        let limit = deadline.map_or(0.0, |d| d.limit.as_secs_f64());
        eprintln!(
            "error: time limit reached (--time-limit {limit}): {done} of {n} specs reported, {} not run",
            n - done
        );
        return EXIT_LIMIT;
    }
    if disagree > 0 || errors > 0 {
        EXIT_ERROR
    } else {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_construction_compares_by_prefix() {
        assert_eq!(expected_answer("realizable"), Some(true));
        assert_eq!(expected_answer("unrealizable"), Some(false));
        assert_eq!(expected_answer("realizable-by-construction"), Some(true));
        assert_eq!(expected_answer("unrealizable-by-construction"), Some(false));
        assert_eq!(expected_answer("compile-error"), None);
    }
}
