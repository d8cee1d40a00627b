//! `taskrepair learn DIR`: learn a skill model from `DIR/transitions.csv` and write it
//! as `skills.json`; `--report` prints the Table-1 figures and the time per stage.
//!
//! The CSV is the one `domains` writes (`episode,step,pre_<var>…,skill,post_<var>…,
//! executable`, the given skills in `DIR/skills.txt`), read by
//! `domains::dataset::read_transitions`; numeric states only for now (camera datasets
//! are refused with a clear error until ICA is wired to the command line).

use super::output::{write_atomic, write_or_stdout};
use super::CliError;
use crate::domains::dataset::{self, read_transitions, Observation};
use crate::learn::evaluate::agreement;
use crate::learn::{learn_with_progress, LearnOptions, LearnReport, Progress, Row, Transitions};
use crate::skills::compare::{compare, Comparison};
use crate::skills::encode::encode_skills;
use crate::skills::figure::symbols_png;
use crate::skills::SkillModel;
use std::io::{IsTerminal, Write};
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
    /// Learn as if this skill had never been given: its transitions and its oracle
    /// column are dropped first (blocks' spec 4: `--drop-skill c_to_b`). Repeatable.
    #[arg(long = "drop-skill", value_name = "SKILL")]
    pub drop_skill: Vec<String>,
    /// With `--report`: the model to compare with (default `DIR/ground_truth.skills.json`
    /// when it exists).
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Draw the learned symbols' groundings as a PNG picture (the paper's Figure 4):
    /// boxes over the table seen from above, one strip per other variable.
    #[arg(long, value_name = "FILE")]
    pub png: Option<PathBuf>,
}

/// Runs `learn`; returns 0.
pub fn run(args: &LearnArgs) -> Result<i32, CliError> {
    let mut data = read_dir(&args.dir)?;
    for name in &args.drop_skill {
        data = data.without_skill(name).ok_or_else(|| {
            CliError::Other(format!(
                "--drop-skill {name}: {} has no skill `{name}` (its skills: {})",
                args.dir.display(),
                data.skills.join(", ")
            ))
        })?;
    }
    let opts = LearnOptions {
        seed: args.seed,
        ..LearnOptions::default()
    };
    // Progress only for a person watching: stderr is also where errors go.
    let show = std::io::stderr().is_terminal();
    let progress = |p: Progress| {
        if show {
            let mut e = std::io::stderr().lock();
            let _ = write!(e, "\r\x1b[Klearning: {} {}/{}", p.stage, p.done, p.total);
            let _ = e.flush();
        }
    };
    let learned = learn_with_progress(&data, &opts, &progress);
    if show {
        eprint!("\r\x1b[K");
    }
    let (model, report) = learned.map_err(|e| CliError::Other(e.to_string()))?;
    write_or_stdout(args.output.as_deref(), &model.to_json())?;
    if let Some(p) = &args.png {
        let png = symbols_png(&model).map_err(CliError::Other)?;
        write_atomic(p, &png)?;
    }
    if args.report {
        eprint!("{}", format_report(&report));
        eprintln!("{}", table_one(&model, &report)?);
        let truth = args.truth.clone().or_else(|| {
            let p = args.dir.join("ground_truth.skills.json");
            p.exists().then_some(p)
        });
        if let Some(t) = truth {
            let reference =
                SkillModel::read_file(&t).map_err(|e| CliError::Other(e.to_string()))?;
            eprint!("{}", format_comparison(&compare(&model, &reference), &t));
        }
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

/// The paper's Table 1 row for the learned model: given and partitioned skills, symbols
/// (factors), formulas of φ_skills (preconditions, effects, frame axiom, mutual
/// exclusions: the lines the encoder writes besides the start) and transitions.
fn table_one(model: &SkillModel, r: &LearnReport) -> Result<String, CliError> {
    let spec = encode_skills(model).map_err(|e| CliError::Other(e.to_string()))?;
    let formulas = spec.env_trans.len()
        + spec.sys_trans.len()
        + spec.env_trans_hard.len()
        + spec.sys_trans_hard.len();
    Ok(format!(
        "table 1: given skills {}, partitioned {}, symbols {} ({} factors), formulas {}, transitions {}",
        r.given_skills,
        r.partitions,
        model.symbols.len(),
        model.factors.len(),
        formulas,
        r.transitions
    ))
}

/// The comparison with a reference model as lines of text.
pub fn format_comparison(c: &Comparison, reference: &Path) -> String {
    // A handful of differing skills; the rest are usually alike.
    const SHOWN: usize = 6;
    let mut s = format!("compared with {}:\n", reference.display());
    if c.matched.is_empty() && !c.reference_only.is_empty() {
        s.push_str(
            "  no symbol corresponds (the models are over different state variables or groundings)\n",
        );
    }
    s.push_str(&format!(
        "  symbols: {} correspond, {} only learned, {} only in the reference\n",
        c.matched.len(),
        c.model_only.len(),
        c.reference_only.len()
    ));
    let list = |v: &[String]| v.join(", ");
    if !c.model_only.is_empty() {
        s.push_str(&format!("    only learned: {}\n", list(&c.model_only)));
    }
    if !c.reference_only.is_empty() {
        s.push_str(&format!(
            "    only in the reference: {}\n",
            list(&c.reference_only)
        ));
    }
    s.push_str(&format!(
        "  skills: {} the same (partitions, preconditions, effects), {} differ, {} in one model only\n",
        c.same_skills.len(),
        c.different_skills.len(),
        c.missing_skills.len()
    ));
    for (name, why) in c.different_skills.iter().take(SHOWN) {
        s.push_str(&format!("    {name}: {why}\n"));
    }
    if c.different_skills.len() > SHOWN {
        s.push_str(&format!(
            "    ... and {} more\n",
            c.different_skills.len() - SHOWN
        ));
    }
    if !c.missing_skills.is_empty() {
        s.push_str(&format!(
            "    in one model only: {}\n",
            list(&c.missing_skills)
        ));
    }
    s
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

/// Reads `dir/transitions.csv` with its `skills.txt` through the dataset reader (errors
/// name file, line and column) into the learner's rows.
pub fn read_dir(dir: &Path) -> Result<Transitions, CliError> {
    let data = read_transitions(&dir.join("transitions.csv"))
        .map_err(|e| CliError::Other(e.to_string()))?;
    to_rows(data, dir)
}

/// The learner's input from a read dataset: numeric readings, executable flags per skill.
fn to_rows(data: dataset::Transitions, dir: &Path) -> Result<Transitions, CliError> {
    if data.images {
        return Err(CliError::Other(format!(
            "{}: a camera dataset (images); learning from images (ICA) is not wired to the \
             command line yet",
            dir.display()
        )));
    }
    let n = data.skills.len();
    let mut rows = Vec::with_capacity(data.rows.len());
    for t in data.rows {
        let (Observation::State(pre), Observation::State(post)) = (t.pre, t.post) else {
            // `images` is false, so the reader produced numbers for every reading.
            continue;
        };
        let mut executable = vec![false; n];
        for k in t.executable {
            executable[k] = true;
        }
        rows.push(Row {
            pre,
            skill: t.skill,
            post,
            executable,
        });
    }
    Ok(Transitions {
        state_variables: data.state_variables,
        skills: data.skills,
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learn_reads_the_bundled_blocks_dataset() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/blocks");
        let t = read_dir(&dir).expect("reads");
        assert_eq!(t.rows.len(), 1050);
        assert_eq!(t.state_variables.len(), 9);
        assert!(t.rows.iter().all(|r| r.executable[r.skill]));
        let plates = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/plates");
        let e = read_dir(&plates).expect_err("images are not wired yet");
        assert!(e.to_string().contains("camera dataset"), "{e}");
    }
}
