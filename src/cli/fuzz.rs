//! `taskrepair fuzz`: cross-check the explicit and BDD solvers on random specs, under
//! both initial-state semantics. On the first disagreement the spec is shrunk (while
//! the two still disagree), written to `--out` as `.structuredslugs` with both answers
//! in a comment, and the command exits with code 1.

use super::output::write_atomic;
use super::CliError;
use crate::bdd;
use crate::game::{self, InitSemantics, SolveOptions};
use crate::spec::random::{generate, GenConfig, RandomSpec};
use std::io::Write as _;
use std::path::PathBuf;

/// Arguments of `taskrepair fuzz`.
#[derive(clap::Args, Debug)]
pub struct FuzzArgs {
    /// How many random specs to check.
    #[arg(long, value_name = "N", default_value_t = 1000)]
    pub count: u64,
    /// Seed of the run: spec k is generated from seed + k, so a run is reproducible
    /// and a single spec can be regenerated.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Most boolean state bits per spec (booleans plus integer bits).
    #[arg(long, value_name = "K", default_value_t = 6)]
    pub max_vars: usize,
    /// Most lines per formula section.
    #[arg(long, value_name = "L", default_value_t = 3)]
    pub max_lines: usize,
    /// Deepest formula nesting.
    #[arg(long, value_name = "D", default_value_t = 3)]
    pub max_depth: usize,
    /// Folder for the shrunk spec of a disagreement.
    #[arg(long, value_name = "DIR", default_value = "fuzz-failures")]
    pub out: PathBuf,
}

/// Both solvers' answers on one spec in one semantics, as text (`realizable`,
/// `unrealizable` or `error: ...`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Answers {
    /// The semantics.
    pub semantics: InitSemantics,
    /// The explicit solver's answer.
    pub explicit: String,
    /// The BDD solver's answer.
    pub bdd: String,
}

fn answer<E: std::fmt::Display>(r: Result<game::Solution, E>) -> String {
    match r {
        Ok(s) if s.realizable => "realizable".into(),
        Ok(_) => "unrealizable".into(),
        Err(e) => format!("error: {e}"),
    }
}

/// The first semantics in which the two solvers disagree on `r` (or fail), if any.
pub fn disagreement(r: &RandomSpec) -> Option<Answers> {
    let spec = match r.to_spec() {
        Ok(s) => s,
        Err(e) => {
            // The generator only writes well-formed specs; report a bad one loudly.
            return Some(Answers {
                semantics: InitSemantics::Slugs,
                explicit: format!("error: {e}"),
                bdd: format!("error: {e}"),
            });
        }
    };
    for semantics in [InitSemantics::Slugs, InitSemantics::Robotics] {
        let opts = SolveOptions {
            semantics,
            ..SolveOptions::default()
        };
        let explicit = answer(game::solve(&spec, &opts));
        let bdd = answer(bdd::solve(&spec, &opts));
        if explicit != bdd || explicit.starts_with("error") {
            return Some(Answers {
                semantics,
                explicit,
                bdd,
            });
        }
    }
    None
}

/// A progress bar on stderr: `[=====>     ] k/n`.
fn progress(k: u64, n: u64) {
    let width = 40u64;
    let done = (k * width).checked_div(n).unwrap_or(width);
    let bar: String = (0..width)
        .map(|i| match i.cmp(&done) {
            std::cmp::Ordering::Less => '=',
            std::cmp::Ordering::Equal => '>',
            std::cmp::Ordering::Greater => ' ',
        })
        .collect();
    let mut e = std::io::stderr().lock();
    let _ = write!(e, "\r[{bar}] {k}/{n}");
    let _ = e.flush();
}

/// Runs `fuzz`; returns 0 when every spec agreed, 1 after writing a disagreement.
pub fn run(args: &FuzzArgs) -> Result<i32, CliError> {
    let cfg = GenConfig {
        max_bits: args.max_vars.max(1),
        max_lines: args.max_lines,
        max_depth: args.max_depth,
        ..GenConfig::default()
    };
    let step = (args.count / 200).max(1);
    for k in 0..args.count {
        if k % step == 0 {
            progress(k, args.count);
        }
        let seed = args.seed.wrapping_add(k);
        let r = generate(seed, &cfg);
        let Some(found) = disagreement(&r) else {
            continue;
        };
        eprintln!(
            "\nseed {seed}: explicit says {}, bdd says {} ({:?} semantics); shrinking",
            found.explicit, found.bdd, found.semantics
        );
        let small = r.minimise(500, &mut |c| disagreement(c).is_some());
        let last = disagreement(&small).unwrap_or(found);
        let mut text = format!(
            "# fuzz seed {seed} (taskrepair fuzz --seed {} --max-vars {}), shrunk\n\
             # {:?} semantics: explicit {}, bdd {}\n",
            args.seed, args.max_vars, last.semantics, last.explicit, last.bdd
        );
        text.push_str(&small.to_structured());
        std::fs::create_dir_all(&args.out).map_err(|e| CliError::io(&args.out, e))?;
        let path = args.out.join(format!("fuzz_seed{seed}.structuredslugs"));
        write_atomic(&path, text.as_bytes())?;
        println!("disagreement written to {}", path.display());
        return Ok(super::EXIT_ERROR);
    }
    progress(args.count, args.count);
    eprintln!();
    println!(
        "{} random specs: explicit and bdd agree under both semantics",
        args.count
    );
    Ok(0)
}
