//! `taskrepair datasets`: regenerates `datasets/<domain>/` for every simulated domain
//! (transitions, ground-truth model, tasks, expected repairs) from a seed.

use super::CliError;
use crate::domains::{self, bundle};
use std::path::PathBuf;

/// Arguments of `taskrepair datasets`.
#[derive(clap::Args, Debug)]
pub struct DatasetsArgs {
    /// The seed of data collection (the bundled data uses 1).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The folder to write `<domain>/` into.
    #[arg(long, value_name = "DIR", default_value = "datasets")]
    pub out: PathBuf,
    /// Only these domains (default: all).
    #[arg(long = "domain", value_name = "NAME")]
    pub domains: Vec<String>,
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
        let s = bundle::write_bundle(d.as_ref(), args.seed, &dir)
            .map_err(|e| CliError::Other(e.to_string()))?;
        println!(
            "{name}: {} transitions in {} episodes, {} images, {} files in {}",
            s.rows,
            s.episodes,
            s.images,
            s.files,
            dir.display()
        );
    }
    Ok(0)
}
