//! `taskrepair fuzz`: cross-check the explicit and BDD solvers on random specs, under
//! both initial-state semantics. Every disagreement is shrunk (while the two still
//! disagree) and written to `--out` as `.structuredslugs` with both answers in a
//! comment; the run goes on, and ends with exit code 1 if there was any. With
//! `--jsonl FILE` every spec's result is one flushed JSON line, and `--time-limit` ends
//! the run (exit code 3) keeping everything found before.

use super::jsonl;
use super::limits::{Limits, EXIT_LIMIT};
use super::output::write_atomic;
use super::progress::Progress;
use super::{semantics_name, CliError};
use crate::bdd::{self, BddError};
use crate::game::{self, Deadline, GameError, InitSemantics, SolveOptions};
use crate::spec::random::{self, generate, GenConfig, RandomSpec};
use std::path::PathBuf;
use std::time::Instant;

/// Most state bits of a fuzzed spec (`--max-vars`).
pub const MAX_VARS: usize = 64;

/// Arguments of `taskrepair fuzz`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair fuzz --count 1000 --seed 1
  taskrepair fuzz --count 200 --seed 9 --max-vars 12 --out failures --jsonl fuzz.jsonl

Exit code 0: no disagreement; 1: one was found (shrunk and written to --out); 3: --time-limit.")]
pub struct FuzzArgs {
    /// How many random specs to check.
    #[arg(long, value_name = "N", default_value_t = 1000, allow_hyphen_values = true,
          value_parser = |s: &str| super::limits::parse_count(s).map(|v| v as u64))]
    pub count: u64,
    /// Seed of the run: spec k is generated from seed + k, so a run is reproducible
    /// and a single spec can be regenerated.
    #[arg(long, value_name = "S", default_value_t = 0, allow_hyphen_values = true,
          value_parser = super::limits::parse_u64)]
    pub seed: u64,
    /// Most boolean state bits per spec (booleans plus integer bits), 1 to 64.
    #[arg(long, value_name = "K", default_value_t = 6, allow_hyphen_values = true,
          value_parser = |s: &str| super::limits::parse_count_in(s, 1, MAX_VARS))]
    pub max_vars: usize,
    /// Most lines per formula section, 0 to 1000 (the lines of a spec share a budget of
    /// 100,000 formula nodes).
    #[arg(long, value_name = "L", default_value_t = 3, allow_hyphen_values = true,
          value_parser = |s: &str| super::limits::parse_count_in(s, 0, random::MAX_LINES))]
    pub max_lines: usize,
    /// Deepest formula nesting, 0 to 64.
    #[arg(long, value_name = "D", default_value_t = 3, allow_hyphen_values = true,
          value_parser = |s: &str| super::limits::parse_count_in(s, 0, random::MAX_DEPTH))]
    pub max_depth: usize,
    /// Folder for the shrunk spec of every disagreement.
    #[arg(long, value_name = "DIR", default_value = "fuzz-failures")]
    pub out: PathBuf,
    /// Also write every spec's result as one JSON line to this file, flushed per line
    /// (an interrupted or killed run keeps every line it wrote).
    #[arg(long, value_name = "FILE")]
    pub jsonl: Option<PathBuf>,
    /// Limits: `--max-states`/`--max-memory` per solve (a spec over them is skipped,
    /// not a disagreement); `--time-limit` for the whole run.
    #[command(flatten)]
    pub limits: Limits,
}

/// One solver's answer on one spec in one semantics.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Answer {
    /// It decided.
    Realizable(bool),
    /// The state or memory limit stopped it (the spec is skipped).
    Limit,
    /// The time limit stopped it (the run ends).
    TimeLimit,
    /// Anything else: a bug in one of them.
    Error(String),
}

impl Answer {
    /// `realizable`, `unrealizable`, `limit`, `time limit` or `error: ...`.
    pub fn text(&self) -> String {
        match self {
            Answer::Realizable(true) => "realizable".into(),
            Answer::Realizable(false) => "unrealizable".into(),
            Answer::Limit => "limit".into(),
            Answer::TimeLimit => "time limit".into(),
            Answer::Error(e) => format!("error: {e}"),
        }
    }

    fn of_game(r: Result<game::Solution, GameError>) -> Answer {
        match r {
            Ok(s) => Answer::Realizable(s.realizable),
            Err(GameError::TimeLimit { .. }) => Answer::TimeLimit,
            Err(GameError::StateLimit { .. } | GameError::MemoryLimit { .. }) => Answer::Limit,
            Err(e) => Answer::Error(e.to_string()),
        }
    }

    fn of_bdd(r: Result<game::Solution, BddError>) -> Answer {
        match r {
            Ok(s) => Answer::Realizable(s.realizable),
            Err(BddError::TimeLimit { .. }) => Answer::TimeLimit,
            Err(BddError::NodeLimit { .. }) => Answer::Limit,
            Err(e) => Answer::Error(e.to_string()),
        }
    }
}

/// Both solvers' answers on one spec in one semantics.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Answers {
    /// The semantics.
    pub semantics: InitSemantics,
    /// The explicit solver's answer.
    pub explicit: Answer,
    /// The BDD solver's answer.
    pub bdd: Answer,
}

impl Answers {
    /// Whether the two disagree or one failed (a limit on either side is neither).
    pub fn bad(&self) -> bool {
        let limit = |a: &Answer| matches!(a, Answer::Limit | Answer::TimeLimit);
        if limit(&self.explicit) || limit(&self.bdd) {
            return false;
        }
        self.explicit != self.bdd || matches!(self.explicit, Answer::Error(_))
    }

    /// Whether a time limit stopped either solver.
    pub fn timed_out(&self) -> bool {
        self.explicit == Answer::TimeLimit || self.bdd == Answer::TimeLimit
    }
}

/// Both solvers on `r` under both semantics (stopping after the first bad pair), with
/// the limits of `base` (its semantics is replaced).
pub fn check(r: &RandomSpec, base: &SolveOptions) -> Vec<Answers> {
    let spec = match r.to_spec() {
        Ok(s) => s,
        Err(e) => {
            // The generator only writes well-formed specs; report a bad one loudly.
            let err = Answer::Error(e.to_string());
            return vec![Answers {
                semantics: InitSemantics::Slugs,
                explicit: err.clone(),
                bdd: err,
            }];
        }
    };
    let mut out = Vec::new();
    for semantics in [InitSemantics::Slugs, InitSemantics::Robotics] {
        let opts = SolveOptions {
            semantics,
            ..base.clone()
        };
        let a = Answers {
            semantics,
            explicit: Answer::of_game(game::solve(&spec, &opts)),
            bdd: Answer::of_bdd(bdd::solve(&spec, &opts)),
        };
        let stop = a.bad() || a.timed_out();
        out.push(a);
        if stop {
            break;
        }
    }
    out
}

/// The first semantics in which the two solvers disagree on `r` (or fail), if any,
/// with default limits.
pub fn disagreement(r: &RandomSpec) -> Option<Answers> {
    check(r, &SolveOptions::default())
        .into_iter()
        .find(Answers::bad)
}

/// Shrinks the disagreement `found` on `r` (spec number `seed`) and writes it to
/// `--out`; returns the file written. Shrinking stops at the deadline.
fn shrink_and_write(
    args: &FuzzArgs,
    seed: u64,
    r: &RandomSpec,
    found: &Answers,
    base: &SolveOptions,
    deadline: Option<Deadline>,
) -> Result<PathBuf, CliError> {
    let bad = |c: &RandomSpec| check(c, base).into_iter().find(Answers::bad);
    let passed = || deadline.is_some_and(|d| d.passed());
    let small = r.minimise(500, &mut |c| bad(c).is_some(), &passed);
    let last = bad(&small).unwrap_or_else(|| found.clone());
    let mut text = format!(
        "# fuzz seed {seed} (taskrepair fuzz --seed {} --max-vars {} --max-lines {} --max-depth {}), shrunk\n\
         # {} semantics: explicit {}, bdd {}\n",
        args.seed,
        args.max_vars,
        args.max_lines,
        args.max_depth,
        semantics_name(last.semantics),
        last.explicit.text(),
        last.bdd.text()
    );
    text.push_str(&small.to_structured());
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::io(&args.out, e))?;
    let path = args.out.join(format!("fuzz_seed{seed}.structuredslugs"));
    write_atomic(&path, text.as_bytes())?;
    Ok(path)
}

/// What every spec of a run is generated and checked with.
struct Fuzz<'a> {
    /// The command line.
    args: &'a FuzzArgs,
    /// The generator's bounds.
    cfg: GenConfig,
    /// The limits of every solve; its deadline is the run's.
    base: SolveOptions,
    /// The progress on stderr.
    bar: Progress,
}

/// What the specs checked so far add up to.
#[derive(Default)]
struct Tally {
    /// Specs checked to the end.
    checked: u64,
    /// Specs checked that a state or memory limit stopped.
    skipped: u64,
    /// The file written for every disagreement.
    found: Vec<PathBuf>,
    /// Whether `--time-limit` ended the run.
    out_of_time: bool,
}

/// Runs `fuzz`; returns 0 when every spec agreed, 1 when some disagreed (each one
/// written to `--out`), [`EXIT_LIMIT`] when `--time-limit` ended the run first.
pub fn run(args: &FuzzArgs) -> Result<i32, CliError> {
    let start = Instant::now();
    let cfg = GenConfig {
        max_bits: args.max_vars.max(1),
        max_lines: args.max_lines,
        max_depth: args.max_depth,
        ..GenConfig::default()
    };
    let base = args.limits.solve_options(start);
    let deadline = base.deadline;
    let mut stream = jsonl::open(args.jsonl.as_deref(), false, &[])?;
    let fz = Fuzz {
        args,
        cfg,
        base,
        bar: Progress::bar(args.count),
    };
    let mut tally = Tally::default();
    for k in 0..args.count {
        if deadline.is_some_and(|d| d.passed()) {
            tally.out_of_time = true;
            break;
        }
        check_spec(&fz, k, stream.as_mut(), &mut tally)?;
        if tally.out_of_time {
            break;
        }
    }
    fz.bar.finish();
    finish(args, &tally, deadline)
}

/// Generates and checks spec number `k`, writes any disagreement out, streams its
/// line and counts it in `tally` (a time limit sets `tally.out_of_time` instead).
fn check_spec(
    fz: &Fuzz,
    k: u64,
    stream: Option<&mut jsonl::JsonlWriter>,
    tally: &mut Tally,
) -> Result<(), CliError> {
    let seed = fz.args.seed.wrapping_add(k);
    let t = Instant::now();
    let r = generate(seed, &fz.cfg);
    let answers = check(&r, &fz.base);
    let seconds = t.elapsed().as_secs_f64();
    let bad = answers.iter().find(|a| a.bad()).cloned();
    let timed_out = answers.iter().any(Answers::timed_out);
    let limited = answers.iter().any(|a| {
        matches!(
            (&a.explicit, &a.bdd),
            (Answer::Limit, _) | (_, Answer::Limit)
        )
    });
    let written = match &bad {
        Some(b) => {
            let p = write_disagreement(fz, seed, &r, b)?;
            tally.found.push(p.clone());
            Some(p)
        }
        None => None,
    };
    let status = if bad.is_some() {
        "disagree"
    } else if timed_out {
        "time limit"
    } else if limited {
        "limit"
    } else {
        "agree"
    };
    if let Some(w) = stream {
        w.write(&serde_json::json!({
            "k": k,
            "seed": seed,
            "status": status,
            "answers": answers_json(&answers),
            "seconds": seconds,
            "written": written.as_ref().map(|p| p.display().to_string()),
        }))?;
    }
    if timed_out {
        tally.out_of_time = true;
        return Ok(());
    }
    if limited {
        tally.skipped += 1;
    }
    tally.checked += 1;
    fz.bar.inc();
    Ok(())
}

/// Reports the disagreement `b` on `r` (spec number `seed`), shrinks it and writes it
/// to `--out`; returns the file written.
fn write_disagreement(
    fz: &Fuzz,
    seed: u64,
    r: &RandomSpec,
    b: &Answers,
) -> Result<PathBuf, CliError> {
    fz.bar.note(&format!(
        "seed {seed}: explicit says {}, bdd says {} ({} semantics); shrinking",
        b.explicit.text(),
        b.bdd.text(),
        semantics_name(b.semantics)
    ));
    let p = shrink_and_write(fz.args, seed, r, b, &fz.base, fz.base.deadline)?;
    fz.bar
        .suspend(|| say!("disagreement written to {}", p.display()))?;
    Ok(p)
}

/// Both solvers' answers per semantics, as a `--jsonl` line gives them.
fn answers_json(answers: &[Answers]) -> serde_json::Map<String, serde_json::Value> {
    answers
        .iter()
        .map(|a| {
            (
                semantics_name(a.semantics).to_string(),
                serde_json::json!({
                    "explicit": a.explicit.text(),
                    "bdd": a.bdd.text(),
                }),
            )
        })
        .collect()
}

/// Prints the run's summary and returns the exit code of [`run`].
fn finish(args: &FuzzArgs, tally: &Tally, deadline: Option<Deadline>) -> Result<i32, CliError> {
    let Tally {
        checked,
        skipped,
        found,
        out_of_time,
    } = tally;
    let summary = format!(
        "{checked} of {} random specs checked ({skipped} skipped over a limit): {}",
        args.count,
        if found.is_empty() {
            "explicit and bdd agree under both semantics".to_string()
        } else {
            format!(
                "{} disagreements written to {}",
                found.len(),
                args.out.display()
            )
        }
    );
    say!("{summary}")?;
    if *out_of_time {
        let limit = deadline.map_or(0.0, |d| d.limit.as_secs_f64());
        eprintln!("error: time limit reached (--time-limit {limit}) after {checked} specs");
        return Ok(EXIT_LIMIT);
    }
    Ok(if found.is_empty() {
        0
    } else {
        super::EXIT_ERROR
    })
}
