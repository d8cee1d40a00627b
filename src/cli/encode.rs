//! `taskrepair encode`: a skill model (`skills.json`) plus a task (`.structuredslugs`)
//! to the full GR(1) specification (the paper's eq. 6), written as `.structuredslugs`.

use super::output::{check_output, write_or_stdout};
use super::CliError;
use crate::skills::{encode::encode_with_predicates, EncodeError, Predicates, SkillModel};
use crate::spec::write::to_structuredslugs;
use std::path::{Path, PathBuf};

/// Arguments of `taskrepair encode`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Example:
  taskrepair encode datasets/blocks/ground_truth.skills.json datasets/blocks/tasks/base.structuredslugs \\
      --predicates datasets/blocks/tasks/base.predicates.json -o base.structuredslugs

Exit code 0: written; 1: an error (an unknown symbol, a predicate no symbol grounds, ...).")]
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

/// What `encode` and `repair` read: the skill model, the task text and the predicates
/// (with their example images loaded when the model senses images).
pub struct TaskInputs {
    /// The skill model.
    pub model: SkillModel,
    /// The task's text.
    pub task: String,
    /// The predicates (none without `--predicates`).
    pub predicates: Predicates,
}

impl TaskInputs {
    /// Reads the three files; errors name the file and the place in it.
    pub fn read(
        skills: &Path,
        task: &Path,
        predicates: Option<&Path>,
    ) -> Result<TaskInputs, CliError> {
        let model = SkillModel::read_file(skills).map_err(|e| CliError::Other(e.to_string()))?;
        let text = std::fs::read_to_string(task).map_err(|e| CliError::io(task, e))?;
        let mut predicates = match predicates {
            Some(p) => Predicates::read_file(p).map_err(|e| CliError::Other(e.to_string()))?,
            None => Predicates::default(),
        };
        // A model that senses images grounds predicates by their example images.
        if model.projection.is_some() {
            crate::domains::image::load_predicate_images(&mut predicates)
                .map_err(|e| CliError::Other(e.to_string()))?;
        }
        Ok(TaskInputs {
            model,
            task: text,
            predicates,
        })
    }

    /// An encoding error worded for the user: a model error inside a predicate names
    /// the predicates file and its place there.
    pub fn encode_error(&self, e: EncodeError) -> CliError {
        match e {
            EncodeError::Model(m) => CliError::Other(self.predicates.place(m).to_string()),
            e => CliError::Other(e.to_string()),
        }
    }
}

/// Runs `encode`; returns 0.
pub fn run(args: &EncodeArgs) -> Result<i32, CliError> {
    if let Some(p) = &args.output {
        let mut ins = vec![args.skills.as_path(), args.task.as_path()];
        ins.extend(args.predicates.as_deref());
        check_output(p, "the spec", &ins)?;
    }
    let inputs = TaskInputs::read(&args.skills, &args.task, args.predicates.as_deref())?;
    let spec = encode_with_predicates(
        &inputs.model,
        &inputs.predicates.predicates,
        &inputs.task,
        &args.task.display().to_string(),
    )
    .map_err(|e| inputs.encode_error(e))?;
    let spec = if args.keep_hard {
        spec
    } else {
        spec.to_plain()
    };
    write_or_stdout(args.output.as_deref(), &to_structuredslugs(&spec))?;
    Ok(0)
}
