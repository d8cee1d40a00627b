//! `taskrepair encode`: a skill model (`skills.json`) plus a task (`.structuredslugs`)
//! to the full GR(1) specification (the paper's eq. 6), written as `.structuredslugs`.

use super::output::write_or_stdout;
use super::CliError;
use crate::skills::{encode::encode, SkillModel};
use crate::spec::write::to_structuredslugs;
use std::path::PathBuf;

/// Arguments of `taskrepair encode`.
#[derive(clap::Args, Debug)]
pub struct EncodeArgs {
    /// The skill model (`skills.json`).
    pub skills: PathBuf,
    /// The task over symbol and skill names and its own variables (`.structuredslugs`).
    pub task: PathBuf,
    /// Write here (atomically) instead of stdout.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Merge the `_HARD` sections into `[ENV_TRANS]`/`[SYS_TRANS]` (Slugs' compiler does
    /// not know `_HARD` sections; the realizability answer is the same).
    #[arg(long)]
    pub merge_hard: bool,
}

/// Runs `encode`; returns 0.
pub fn run(args: &EncodeArgs) -> Result<i32, CliError> {
    let model = SkillModel::read_file(&args.skills).map_err(|e| CliError::Other(e.to_string()))?;
    let task = std::fs::read_to_string(&args.task).map_err(|e| CliError::io(&args.task, e))?;
    let spec = encode(&model, &task, &args.task.display().to_string())
        .map_err(|e| CliError::Other(e.to_string()))?;
    let spec = if args.merge_hard {
        spec.to_plain()
    } else {
        spec
    };
    write_or_stdout(args.output.as_deref(), &to_structuredslugs(&spec))?;
    Ok(0)
}
