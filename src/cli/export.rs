//! `taskrepair export`: read a spec and write it in one of Slugs' formats.

use super::output::{check_output, write_or_stdout};
use super::CliError;
use crate::spec::structured::is_infix_name;
use crate::spec::write::{to_slugsin, to_structuredslugs};
use crate::spec::Spec;
use std::path::PathBuf;

/// The formats `export` can write.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Slugs' prefix input format (integer variables as their bits; `_HARD` sections merged).
    Slugsin,
    /// The infix format of Slugs' `compiler.py`.
    Structuredslugs,
}

/// Arguments of `taskrepair export`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair export datasets/examples/patrol.structuredslugs --to slugsin -o patrol.slugsin
  taskrepair export some.slugsin --to structuredslugs

Exit code 0: written; 1: an error.")]
pub struct ExportArgs {
    /// The spec to read (`.slugsin` or `.structuredslugs`).
    pub spec: PathBuf,
    /// The format to write.
    #[arg(long = "to", value_enum, value_name = "FORMAT")]
    pub to: Format,
    /// Write here (atomically) instead of stdout.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// Runs `export`; returns 0.
pub fn run(args: &ExportArgs) -> Result<i32, CliError> {
    if let Some(p) = &args.output {
        check_output(p, "the spec", &[&args.spec])?;
    }
    let spec = Spec::read_file(&args.spec)?;
    if args.to == Format::Structuredslugs {
        // `.slugsin` names may be anything without spaces; the infix format cannot
        // declare some of them, and a file that cannot be read back is no export.
        if let Some((_, v)) = spec.vocab.iter().find(|(_, v)| !is_infix_name(&v.name)) {
            return Err(CliError::Other(format!(
                "{}: variable '{}' cannot be written in .structuredslugs (names there start with a letter, '_', '.' or '@' and continue with letters, digits, '_', '.' or '@', and are not keywords)",
                args.spec.display(),
                v.name
            )));
        }
    }
    let structured_input = args.spec.extension().and_then(|e| e.to_str()) != Some("slugsin");
    let text = match args.to {
        Format::Slugsin => to_slugsin(&spec),
        // A structured file read without error is already what it would be written
        // as: keep its integers, comments and layout rather than the bit formulas.
        Format::Structuredslugs if structured_input => {
            std::fs::read_to_string(&args.spec).map_err(|e| CliError::io(&args.spec, e))?
        }
        Format::Structuredslugs => to_structuredslugs(&spec),
    };
    write_or_stdout(args.output.as_deref(), &text)?;
    Ok(0)
}
