//! `taskrepair encode`: a skill model (`skills.json`) plus a task (`.structuredslugs`)
//! to the full GR(1) specification (the paper's eq. 6), written as `.structuredslugs`.

use super::output::write_or_stdout;
use super::CliError;
use crate::skills::{encode::encode_with_predicates, EncodeError, Predicates, SkillModel};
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
    /// Named predicates grounded by example states (`predicates.json`) that the task
    /// may use; each is replaced by the symbols whose groundings contain its examples.
    #[arg(long, value_name = "FILE")]
    pub predicates: Option<PathBuf>,
    /// Keep the hard safety apart in `[ENV_TRANS_HARD]`/`[SYS_TRANS_HARD]` (mutual
    /// exclusions and the task's system safety, which repair must not change). Slugs'
    /// compiler does not know these sections, so by default they are merged into
    /// `[ENV_TRANS]`/`[SYS_TRANS]`; the realizability answer is the same.
    #[arg(long)]
    pub keep_hard: bool,
}

/// Runs `encode`; returns 0.
pub fn run(args: &EncodeArgs) -> Result<i32, CliError> {
    let model = SkillModel::read_file(&args.skills).map_err(|e| CliError::Other(e.to_string()))?;
    let task = std::fs::read_to_string(&args.task).map_err(|e| CliError::io(&args.task, e))?;
    let mut predicates = match &args.predicates {
        Some(p) => Predicates::read_file(p).map_err(|e| CliError::Other(e.to_string()))?,
        None => Predicates::default(),
    };
    // A model that senses images grounds predicates by their example images.
    if model.projection.is_some() {
        crate::domains::image::load_predicate_images(&mut predicates)
            .map_err(|e| CliError::Other(e.to_string()))?;
    }
    let spec = encode_with_predicates(
        &model,
        &predicates.predicates,
        &task,
        &args.task.display().to_string(),
    )
    .map_err(|e| match e {
        EncodeError::Model(m) => CliError::Other(predicates.place(m).to_string()),
        e => CliError::Other(e.to_string()),
    })?;
    let spec = if args.keep_hard {
        spec
    } else {
        spec.to_plain()
    };
    write_or_stdout(args.output.as_deref(), &to_structuredslugs(&spec))?;
    Ok(0)
}
