//! `taskrepair learn DIR`: learn a skill model from `DIR/transitions.csv` and write it
//! as `skills.json`; `--report` prints the Table-1 figures and the time per stage.
//!
//! The CSV is the one `domains` writes: `episode,step,pre_<var>…,skill,post_<var>…,
//! executable`, with `executable` the `;`-joined names of the skills the oracle allowed,
//! and the given skills listed one per line in `DIR/skills.txt` (when that file is
//! absent, the skills named in the CSV, in order of first mention). The reader below is
//! a minimal private one, to be replaced by `domains::dataset::read_transitions` when
//! that lands; it reads numeric states only (not the camera datasets' PNG cells).

use super::output::write_or_stdout;
use super::CliError;
use crate::learn::evaluate::agreement;
use crate::learn::{learn, LearnOptions, LearnReport, Row, Transitions};
use std::path::{Path, PathBuf};

/// Arguments of `taskrepair learn`.
#[derive(clap::Args, Debug)]
pub struct LearnArgs {
    /// A dataset folder holding `transitions.csv` (and `skills.txt`).
    pub dir: PathBuf,
    /// Write the model here (atomically) instead of stdout.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Print the Table-1 figures, counts and time per stage to stderr.
    #[arg(long)]
    pub report: bool,
    /// Seed of the learner's random choices.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// A transitions file larger than this is refused rather than read whole.
const MAX_CSV_BYTES: u64 = 256 << 20;

/// Runs `learn`; returns 0.
pub fn run(args: &LearnArgs) -> Result<i32, CliError> {
    let data = read_dir(&args.dir)?;
    let opts = LearnOptions {
        seed: args.seed,
        ..LearnOptions::default()
    };
    let (model, report) = learn(&data, &opts).map_err(|e| CliError::Other(e.to_string()))?;
    write_or_stdout(args.output.as_deref(), &model.to_json())?;
    if args.report {
        eprint!("{}", format_report(&report));
        // A self-check on the training rows (fresh states need the simulator).
        let states: Vec<(Vec<f64>, Vec<bool>)> = data
            .rows
            .iter()
            .map(|r| (r.pre.clone(), r.executable.clone()))
            .collect();
        let agree =
            agreement(&model, &data.skills, &states).map_err(|e| CliError::Other(e.to_string()))?;
        let worst = |f: fn(&crate::learn::evaluate::Agreement) -> f64| {
            agree.iter().map(f).fold(1.0f64, f64::min)
        };
        for a in &agree {
            if a.precision() < 1.0 || a.recall() < 1.0 {
                eprintln!(
                    "  {}: precision {:.4} recall {:.4} ({} tp, {} fp, {} fn)",
                    a.skill,
                    a.precision(),
                    a.recall(),
                    a.true_positives,
                    a.false_positives,
                    a.false_negatives
                );
            }
        }
        eprintln!(
            "preconditions on the training states: lowest precision {:.4}, lowest recall {:.4}",
            worst(|a| a.precision()),
            worst(|a| a.recall())
        );
    }
    Ok(0)
}

/// The report as lines of text.
pub fn format_report(r: &LearnReport) -> String {
    let ms = |d: std::time::Duration| d.as_secs_f64() * 1000.0;
    let t = &r.times;
    format!(
        "given skills: {}\npartitioned skills: {}\nsymbols: {} ({} before merging, {} merged for overlap)\n\
         factors: {}\ntransitions: {} ({} left out as noise)\n\
         time (ms): masks {:.1}, partition {:.1}, factors {:.1}, symbols {:.1}, preconditions {:.1}, effects {:.1}, total {:.1}\n",
        r.given_skills,
        r.partitions,
        r.symbols,
        r.symbols_before_merging,
        r.overlap_merges,
        r.factors,
        r.transitions,
        r.noise_rows,
        ms(t.masks),
        ms(t.partition),
        ms(t.factors),
        ms(t.symbols),
        ms(t.precondition),
        ms(t.effects),
        ms(t.total),
    )
}

fn other(file: &Path, line: usize, col: usize, msg: impl std::fmt::Display) -> CliError {
    CliError::Other(format!("{}:{line}:{col}: {msg}", file.display()))
}

/// Reads `dir/transitions.csv` (and `dir/skills.txt` if present).
pub fn read_dir(dir: &Path) -> Result<Transitions, CliError> {
    let csv = dir.join("transitions.csv");
    let meta = std::fs::metadata(&csv).map_err(|e| CliError::io(&csv, e))?;
    if meta.len() > MAX_CSV_BYTES {
        return Err(CliError::Other(format!(
            "{}: larger than {MAX_CSV_BYTES} bytes",
            csv.display()
        )));
    }
    let text = std::fs::read_to_string(&csv).map_err(|e| CliError::io(&csv, e))?;
    let skills_file = dir.join("skills.txt");
    let given: Option<Vec<String>> = match std::fs::read_to_string(&skills_file) {
        Ok(s) => Some(
            s.lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .map(String::from)
                .collect(),
        ),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(CliError::io(&skills_file, e)),
    };
    parse_csv(&text, &csv, given)
}

/// Parses the CSV text; `given` fixes the skill list (else it grows as names appear).
pub fn parse_csv(
    text: &str,
    file: &Path,
    given: Option<Vec<String>>,
) -> Result<Transitions, CliError> {
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next() else {
        return Err(other(file, 1, 1, "empty file, expected a header"));
    };
    let names: Vec<&str> = header.trim_end_matches('\r').split(',').collect();
    let n = names.len();
    let bad_header = || {
        other(
            file,
            1,
            1,
            "expected `episode,step,pre_<var>...,skill,post_<var>...,executable`",
        )
    };
    if n < 6
        || !n.is_multiple_of(2)
        || names[0] != "episode"
        || names[1] != "step"
        || names[n - 1] != "executable"
    {
        return Err(bad_header());
    }
    let k = (n - 4) / 2;
    if names[2 + k] != "skill" {
        return Err(bad_header());
    }
    let mut vars = Vec::with_capacity(k);
    for i in 0..k {
        let (Some(pre), Some(post)) = (
            names[2 + i].strip_prefix("pre_"),
            names[3 + k + i].strip_prefix("post_"),
        ) else {
            return Err(bad_header());
        };
        if pre != post {
            return Err(bad_header());
        }
        vars.push(pre.to_string());
    }
    if vars == ["image"] {
        return Err(other(
            file,
            1,
            1,
            "camera datasets (PNG cells) need the domains reader, which this command does not have yet",
        ));
    }
    let fixed = given.is_some();
    let mut skills = given.unwrap_or_default();
    // (pre, skill, post, executable skills) per row, before the skill list is final.
    type RawRow = (Vec<f64>, usize, Vec<f64>, Vec<usize>);
    let mut raw: Vec<RawRow> = Vec::new();
    for (i, line) in lines {
        let line = line.trim_end_matches('\r');
        if line.is_empty() {
            continue;
        }
        let ln = i + 1;
        let cells: Vec<&str> = line.split(',').collect();
        if cells.len() != n {
            return Err(other(
                file,
                ln,
                1,
                format!("{} cells, expected {n}", cells.len()),
            ));
        }
        let col_of = |c: usize| {
            cells[..c]
                .iter()
                .map(|s| s.chars().count() + 1)
                .sum::<usize>()
                + 1
        };
        let mut skill_index = |name: &str, c: usize| -> Result<usize, CliError> {
            if let Some(p) = skills.iter().position(|s| s == name) {
                return Ok(p);
            }
            if fixed || name.is_empty() {
                return Err(other(
                    file,
                    ln,
                    col_of(c),
                    format!("unknown skill `{name}`"),
                ));
            }
            skills.push(name.to_string());
            Ok(skills.len() - 1)
        };
        let num = |c: usize| -> Result<f64, CliError> {
            match cells[c].trim().parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(other(
                    file,
                    ln,
                    col_of(c),
                    format!("not a finite number: `{}`", cells[c]),
                )),
            }
        };
        let pre = (0..k).map(|j| num(2 + j)).collect::<Result<Vec<_>, _>>()?;
        let post = (0..k)
            .map(|j| num(3 + k + j))
            .collect::<Result<Vec<_>, _>>()?;
        let skill = skill_index(cells[2 + k].trim(), 2 + k)?;
        let mut ex = Vec::new();
        for name in cells[n - 1]
            .split(';')
            .map(str::trim)
            .filter(|s| !s.is_empty())
        {
            ex.push(skill_index(name, n - 1)?);
        }
        raw.push((pre, skill, post, ex));
    }
    let m = skills.len();
    let rows = raw
        .into_iter()
        .map(|(pre, skill, post, ex)| {
            let mut executable = vec![false; m];
            for e in ex {
                executable[e] = true;
            }
            Row {
                pre,
                skill,
                post,
                executable,
            }
        })
        .collect();
    Ok(Transitions {
        state_variables: vars,
        skills,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learn_csv_reader_reads_and_locates_errors() {
        let head = "episode,step,pre_x,pre_y,skill,post_x,post_y,executable\n";
        let ok = format!("{head}0,0,0.1,0.2,go,0.3,0.2,go;back\n0,1,0.3,0.2,back,0.1,0.2,back\n");
        let t = parse_csv(&ok, Path::new("t.csv"), None).expect("reads");
        assert_eq!(t.state_variables, ["x", "y"]);
        assert_eq!(t.skills, ["go", "back"]);
        assert_eq!(t.rows[1].executable, [false, true]);
        assert_eq!(t.rows[0].post, [0.3, 0.2]);
        let e = parse_csv(
            &format!("{head}0,0,0.1,oops,go,0.3,0.2,go\n"),
            Path::new("t.csv"),
            None,
        )
        .expect_err("bad number");
        assert_eq!(e.to_string(), "t.csv:2:9: not a finite number: `oops`");
        let e = parse_csv(&ok, Path::new("t.csv"), Some(vec!["go".into()])).expect_err("unknown");
        assert!(e.to_string().starts_with("t.csv:2:"), "{e}");
        let e = parse_csv("episode,step\n", Path::new("t.csv"), None).expect_err("header");
        assert!(e.to_string().starts_with("t.csv:1:1:"), "{e}");
    }
}
