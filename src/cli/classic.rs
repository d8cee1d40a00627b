//! `taskrepair classic`: writes instances of the classic GR(1) benchmark families
//! (`crate::classic`: Cinderella–Stepmother, AMBA AHB, GenBuf) as `.structuredslugs`
//! files, either a family's whole size ladder or instances named by their parameters.

use super::output::write_atomic;
use super::CliError;
use crate::classic;
use std::path::PathBuf;

/// Arguments of `taskrepair classic`.
#[derive(clap::Args, Debug)]
pub struct ClassicArgs {
    /// Instances by name (`cinderella_n5_k2_c6_b4`, `amba_3`, `genbuf_2`); without
    /// names, the ladders of the families given by `--family`.
    #[arg(value_name = "NAME")]
    pub names: Vec<String>,
    /// A family whose ladder to write: cinderella, amba or genbuf (repeatable; default
    /// all three when no names are given).
    #[arg(long = "family", value_name = "F")]
    pub families: Vec<String>,
    /// The folder the `NAME.structuredslugs` files go into (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs `classic`; returns 0.
pub fn run(args: &ClassicArgs) -> Result<i32, CliError> {
    let fail = |e: classic::ClassicError| CliError::Other(e.to_string());
    let mut instances = Vec::new();
    for name in &args.names {
        instances.push(classic::by_name(name).map_err(fail)?);
    }
    let families: Vec<String> = if args.families.is_empty() && args.names.is_empty() {
        classic::FAMILIES.iter().map(|f| f.to_string()).collect()
    } else {
        args.families.clone()
    };
    for f in &families {
        if !classic::FAMILIES.contains(&f.as_str()) {
            return Err(CliError::Other(format!(
                "unknown family `{f}` (known: {})",
                classic::FAMILIES.join(", ")
            )));
        }
        instances.extend(classic::ladder(f).map_err(fail)?);
    }
    std::fs::create_dir_all(&args.out).map_err(|e| CliError::io(&args.out, e))?;
    for inst in &instances {
        let path = args.out.join(format!("{}.structuredslugs", inst.name));
        write_atomic(&path, inst.text.as_bytes())?;
        say!("{}", path.display())?;
    }
    Ok(0)
}
