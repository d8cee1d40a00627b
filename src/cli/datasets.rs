//! `taskrepair datasets`: regenerates `datasets/<domain>/` for every simulated domain
//! (transitions, ground-truth model, tasks, expected repairs) from a seed.
//!
//! A domain's folder is written beside the target first and compared with what is
//! there: a folder whose files would change is replaced only with `--force` (so the
//! bundled data, or a user's own files, are never overwritten without a word).

use super::CliError;
use crate::domains::{self, bundle};
use std::path::{Path, PathBuf};

/// Arguments of `taskrepair datasets`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair datasets --seed 1                      # the bundled data, byte for byte
  taskrepair datasets --seed 7 --out /tmp/data --domain vials

Exit code 0: written (or unchanged); 1: an error, or files would change without --force.")]
pub struct DatasetsArgs {
    /// The seed of data collection (the bundled data uses 1).
    #[arg(long, default_value_t = 1, allow_hyphen_values = true,
          value_parser = super::limits::parse_u64)]
    pub seed: u64,
    /// The folder to write `<domain>/` into.
    #[arg(long, value_name = "DIR", default_value = "datasets")]
    pub out: PathBuf,
    /// Only these domains (default: all).
    #[arg(long = "domain", value_name = "NAME")]
    pub domains: Vec<String>,
    /// Replace a domain's folder even when files in it would change or go.
    #[arg(long)]
    pub force: bool,
}

/// The files below `dir` (paths relative to it), sorted; none when it does not exist.
fn files_below(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut out = Vec::new();
    let mut todo = vec![PathBuf::new()];
    while let Some(rel) = todo.pop() {
        let here = dir.join(&rel);
        let entries = match std::fs::read_dir(&here) {
            Ok(e) => e,
            Err(_) if rel.as_os_str().is_empty() => return Ok(out),
            Err(e) => return Err(CliError::io(here, e)),
        };
        for entry in entries {
            let entry = entry.map_err(|e| CliError::io(&here, e))?;
            let path = rel.join(entry.file_name());
            if entry
                .file_type()
                .map_err(|e| CliError::io(&here, e))?
                .is_dir()
            {
                todo.push(path);
            } else {
                out.push(path);
            }
        }
    }
    out.sort();
    Ok(out)
}

/// The files of `old` that `new` changes or drops, and those it adds (relative paths).
fn changes(old: &Path, new: &Path) -> Result<(Vec<PathBuf>, usize), CliError> {
    let (before, after) = (files_below(old)?, files_below(new)?);
    let mut changed = Vec::new();
    for f in &before {
        let same =
            after.contains(f) && std::fs::read(old.join(f)).ok() == std::fs::read(new.join(f)).ok();
        if !same {
            changed.push(f.clone());
        }
    }
    let added = after.iter().filter(|f| !before.contains(f)).count();
    Ok((changed, added))
}

/// Writes `domain`'s bundle to `dir` through a fresh folder beside it; refuses (and
/// leaves `dir` as it was) when files of `dir` would change or go, unless `force`.
/// Returns the summary and whether anything changed.
fn write_domain(
    d: &dyn domains::Domain,
    seed: u64,
    dir: &Path,
    force: bool,
) -> Result<(bundle::Summary, bool), CliError> {
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let fresh = dir.with_file_name(format!(".{name}.new.{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&fresh);
    let summary = bundle::write_bundle(d, seed, &fresh).map_err(|e| {
        let _ = std::fs::remove_dir_all(&fresh);
        CliError::Other(e.to_string())
    })?;
    let (changed, added) = changes(dir, &fresh)?;
    if changed.is_empty() && added == 0 {
        let _ = std::fs::remove_dir_all(&fresh);
        return Ok((summary, false));
    }
    if !changed.is_empty() && !force {
        let _ = std::fs::remove_dir_all(&fresh);
        let shown: Vec<String> = changed
            .iter()
            .take(5)
            .map(|p| p.display().to_string())
            .collect();
        let more = changed.len().saturating_sub(shown.len());
        return Err(CliError::Other(format!(
            "{}: {} file(s) would change or go ({}{}); nothing was written. Rerun with \
             --force to replace them, or write elsewhere with --out DIR",
            dir.display(),
            changed.len(),
            shown.join(", "),
            if more > 0 {
                format!(", and {more} more")
            } else {
                String::new()
            }
        )));
    }
    if dir.exists() {
        std::fs::remove_dir_all(dir).map_err(|e| CliError::io(dir, e))?;
    }
    std::fs::rename(&fresh, dir).map_err(|e| CliError::io(dir, e))?;
    Ok((summary, true))
}

/// Runs `datasets`; returns 0.
pub fn run(args: &DatasetsArgs) -> Result<i32, CliError> {
    let names: Vec<String> = if args.domains.is_empty() {
        domains::names().into_iter().map(String::from).collect()
    } else {
        args.domains.clone()
    };
    for name in &names {
        let Some(d) = domains::by_name(name) else {
            if args.domains.is_empty() {
                eprintln!("{name}: not in this build, skipped");
                continue;
            }
            return Err(CliError::Other(format!(
                "unknown domain `{name}` (known: {})",
                domains::names().join(", ")
            )));
        };
        let dir = args.out.join(name);
        std::fs::create_dir_all(&args.out).map_err(|e| CliError::io(&args.out, e))?;
        let (s, changed) = write_domain(d.as_ref(), args.seed, &dir, args.force)?;
        say!(
            "{name}: {} transitions in {} episodes, {} images, {} files in {}{}",
            s.rows,
            s.episodes,
            s.images,
            s.files,
            dir.display(),
            if changed { "" } else { " (unchanged)" }
        )?;
    }
    Ok(0)
}
