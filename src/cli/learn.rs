//! `taskrepair learn DIR`: learn a skill model from `DIR/transitions.csv` and write it
//! as `skills.json`; `--report` prints the Table-1 figures and the time per stage.
//!
//! The CSV is the one `domains` writes (`episode,step,pre_<var>…,skill,post_<var>…,
//! executable`, the given skills in `DIR/skills.txt`), read by
//! `domains::dataset::read_transitions`. A camera dataset (`pre_image`, `post_image`:
//! PNG files) is learned from the images alone: each image flattened to its grey
//! levels, reduced to `--components` components (`learn::ica`), and the model keeps the
//! projection; `--png` then draws the components' pixel rows side by side.

use super::output::{check_output, write_atomic, write_or_stdout};
use super::progress::Progress as Bar;
use super::CliError;
use crate::domains::dataset::{self, read_transitions, Observation};
use crate::domains::GrayImage;
use crate::learn::evaluate::agreement;
use crate::learn::ica::{IcaFit, PAPER_COMPONENTS};
use crate::learn::{
    learn_images, learn_with_progress, DensityKind, LearnOptions, LearnReport, Progress, Row,
    Transitions,
};
use crate::skills::compare::{compare, Comparison};
use crate::skills::encode::encode_skills;
use crate::skills::figure::symbols_png;
use crate::skills::SkillModel;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Arguments of `taskrepair learn`.
#[derive(clap::Args, Debug)]
#[command(after_help = "Examples:
  taskrepair learn datasets/blocks -o learned.json --report --png symbols.png
  taskrepair learn datasets/blocks --drop-skill c_to_b -o without_c_to_b.json

Exit code 0: learned; 3: --time-limit passed (nothing written); 1: an error.")]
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
    #[arg(long, default_value_t = 0, allow_hyphen_values = true,
          value_parser = super::limits::parse_u64)]
    pub seed: u64,
    /// Learn as if this skill had never been given: its transitions and its oracle
    /// column are dropped first (blocks' spec 4: `--drop-skill c_to_b`). Repeatable.
    #[arg(long = "drop-skill", value_name = "SKILL")]
    pub drop_skill: Vec<String>,
    /// With `--report`: the model to compare with (default `DIR/ground_truth.skills.json`
    /// when it exists).
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Camera datasets: the number of components images are reduced to (the first is
    /// the exposure, the others independent components; the paper keeps 5).
    #[arg(long, value_name = "K", default_value_t = PAPER_COMPONENTS, allow_hyphen_values = true,
          value_parser = super::limits::parse_positive)]
    pub components: usize,
    /// Draw the model as a PNG picture: the learned symbols' groundings (the paper's
    /// Figure 4: boxes over the table seen from above, one strip per other variable),
    /// or for a camera dataset the components' pixel rows (each rescaled to 0–255) side
    /// by side.
    #[arg(long, value_name = "FILE")]
    pub png: Option<PathBuf>,
    /// Stop after this many seconds (exit code 3, nothing written).
    #[arg(long, value_name = "SECS", allow_hyphen_values = true,
          value_parser = super::limits::parse_seconds)]
    pub time_limit: Option<f64>,
}

/// A dataset read for learning: numeric states, or flattened images of one size.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    /// The rows (for images: one value per pixel, row-major).
    pub data: Transitions,
    /// For a camera dataset, the images' width and height.
    pub image: Option<(usize, usize)>,
}

/// What `learn` made of a dataset.
#[derive(Clone, Debug)]
pub struct Learned {
    /// The model.
    pub model: SkillModel,
    /// The learner's report.
    pub report: LearnReport,
    /// For a camera dataset, what the ICA found.
    pub ica: Option<IcaFit>,
}

/// Learns from a read dataset: numeric states directly, images through
/// [`learn_images`] with `components` components and KDE symbol densities, as the paper
/// did for its camera images (7.3): a symbol's data there are a handful of post-states
/// (green dirty → clean has 9 rows), whose Gaussian sd underestimates the jitter of
/// fresh images (lowest recall 0.987 against 0.998 with KDE, on 10,000 fresh images).
pub fn learn_dataset(
    ds: &Dataset,
    components: usize,
    opts: &LearnOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Learned, CliError> {
    let other = |e: crate::learn::LearnError| CliError::Other(e.to_string());
    match ds.image {
        Some((w, h)) => {
            let opts = LearnOptions {
                density: DensityKind::Kde,
                ..opts.clone()
            };
            let (model, report, fit) =
                learn_images(&ds.data, w, h, components, &opts, progress).map_err(other)?;
            Ok(Learned {
                model,
                report,
                ica: Some(fit),
            })
        }
        None => {
            let (model, report) = learn_with_progress(&ds.data, opts, progress).map_err(other)?;
            Ok(Learned {
                model,
                report,
                ica: None,
            })
        }
    }
}

/// Learns on a worker thread while this one draws the progress (on a terminal) and
/// watches the time limit, counted from `start`: `None` when it passed first (the
/// worker is left to the process's exit).
fn learn_until(
    ds: Dataset,
    components: usize,
    opts: LearnOptions,
    limit: Option<f64>,
    start: Instant,
) -> Option<Result<Learned, CliError>> {
    enum Msg {
        Progress(Progress),
        Done(Box<Result<Learned, CliError>>),
    }
    let (tx, rx) = std::sync::mpsc::channel();
    let progress_tx = std::sync::Mutex::new(tx.clone());
    std::thread::spawn(move || {
        let progress = |p: Progress| {
            if let Ok(t) = progress_tx.lock() {
                let _ = t.send(Msg::Progress(p));
            }
        };
        let learned = learn_dataset(&ds, components, &opts, &progress);
        let _ = tx.send(Msg::Done(Box::new(learned)));
    });
    // Progress only for a person watching: stderr is also where errors go.
    let bar = Bar::bar(0);
    let deadline = limit.map(|s| start + Duration::from_secs_f64(s));
    let out = loop {
        let wait = match deadline {
            Some(d) => match d.checked_duration_since(Instant::now()) {
                Some(w) => w,
                None => break None,
            },
            None => Duration::from_secs(3600),
        };
        match rx.recv_timeout(wait) {
            Ok(Msg::Progress(p)) => {
                bar.message(format!("learning: {}", p.stage));
                bar.set(p.done as u64, p.total as u64);
            }
            Ok(Msg::Done(r)) => break Some(*r),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => continue,
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                break Some(Err(CliError::Other(
                    "the learner stopped without an answer".into(),
                )))
            }
        }
    };
    bar.finish();
    out
}

/// Runs `learn`; returns 0 (3 when `--time-limit` passed first).
pub fn run(args: &LearnArgs) -> Result<i32, CliError> {
    let t = Instant::now();
    let csv = args.dir.join("transitions.csv");
    for (out, what) in [(&args.output, "the model"), (&args.png, "the picture")] {
        if let Some(p) = out {
            check_output(p, what, &[&csv])?;
        }
    }
    let mut ds = read_dataset(&args.dir)?;
    let read_time = t.elapsed();
    for name in &args.drop_skill {
        ds.data = ds.data.without_skill(name).ok_or_else(|| {
            CliError::Other(format!(
                "--drop-skill {name}: {} has no skill `{name}` (its skills: {})",
                args.dir.display(),
                ds.data.skills.join(", ")
            ))
        })?;
    }
    let opts = LearnOptions {
        seed: args.seed,
        ..LearnOptions::default()
    };
    let Some(learned) = learn_until(ds.clone(), args.components, opts, args.time_limit, t) else {
        eprintln!(
            "error: time limit reached while learning (limit --time-limit {}); nothing written",
            args.time_limit.unwrap_or_default()
        );
        return Ok(super::EXIT_LIMIT);
    };
    let learned = learned?;
    let model = &learned.model;
    write_or_stdout(args.output.as_deref(), &model.to_json())?;
    if let Some(path) = &args.png {
        let png = symbols_png(model).map_err(CliError::Other)?;
        write_atomic(path, &png)?;
    }
    if args.report {
        eprint!("{}", format_report(&learned.report));
        eprintln!("time (ms): reading the dataset {:.1}", ms(read_time));
        if let Some(fit) = &learned.ica {
            eprint!("{}", format_ica(fit));
        }
        eprintln!("{}", table_one(model, &learned.report)?);
        let truth = args.truth.clone().or_else(|| {
            let p = args.dir.join("ground_truth.skills.json");
            p.exists().then_some(p)
        });
        if let Some(t) = truth {
            let reference =
                SkillModel::read_file(&t).map_err(|e| CliError::Other(e.to_string()))?;
            if reference.state_variables == model.state_variables {
                eprint!("{}", format_comparison(&compare(model, &reference), &t));
            } else {
                // Symbols over image components cannot be matched with symbols over
                // positions by their groundings.
                eprintln!(
                    "not compared with {}: it is over other state variables ({}) than the learned model ({})",
                    t.display(),
                    reference.state_variables.join(", "),
                    model.state_variables.join(", ")
                );
            }
        }
        // A self-check on the training rows (fresh states need the simulator).
        let states: Vec<(Vec<f64>, Vec<bool>)> = match &model.projection {
            Some(p) => ds
                .data
                .rows
                .iter()
                .map(|r| Ok((p.project(&r.pre)?, r.executable.clone())))
                .collect::<Result<_, crate::skills::ModelError>>()
                .map_err(|e| CliError::Other(e.to_string()))?,
            None => ds
                .data
                .rows
                .iter()
                .map(|r| (r.pre.clone(), r.executable.clone()))
                .collect(),
        };
        let agree = agreement(model, &ds.data.skills, &states)
            .map_err(|e| CliError::Other(e.to_string()))?;
        let worst = |f: fn(&crate::learn::evaluate::Agreement) -> f64| {
            agree.iter().map(f).fold(1.0f64, f64::min)
        };
        for a in &agree {
            if a.precision() < 1.0 || a.recall() < 1.0 {
                eprintln!("  {a}");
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

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

/// What the ICA found, as lines of text.
pub fn format_ica(f: &IcaFit) -> String {
    let spectrum: Vec<String> = f
        .difference_spectrum
        .iter()
        .map(|v| format!("{v:.3e}"))
        .collect();
    let neg: Vec<String> = f.negentropy.iter().map(|v| format!("{v:.4}")).collect();
    let groups: Vec<String> = f
        .groups
        .iter()
        .map(|g| {
            let names: Vec<String> = g.iter().map(|c| format!("ic{c}")).collect();
            format!("{{{}}}", names.join(", "))
        })
        .collect();
    format!(
        "ICA: {} distinct images, whitened on {} differences; largest eigenvalues of the \
         differences {} (the last is the first one left out); negentropy of the independent \
         components {}; {} Jacobi sweeps; components moved together {}; training images \
         read through {} held-out fits\n",
        f.images,
        f.differences,
        spectrum.join(", "),
        neg.join(", "),
        f.sweeps,
        groups.join(" "),
        f.held_out_folds
    )
}

/// The report as lines of text.
pub fn format_report(r: &LearnReport) -> String {
    let t = &r.times;
    format!(
        "given skills: {}\npartitioned skills: {}\nsymbols: {} ({} before merging, {} merged for overlap)\n\
         factors: {}\ntransitions: {} ({} left out as noise)\n\
         time (ms): ICA {:.1}, masks {:.1}, partition {:.1}, factors {:.1}, symbols {:.1}, preconditions {:.1}, effects {:.1}, total {:.1}\n",
        r.given_skills,
        r.partitions,
        r.symbols,
        r.symbols_before_merging,
        r.overlap_merges,
        r.factors,
        r.transitions,
        r.noise_rows,
        ms(t.ica),
        ms(t.masks),
        ms(t.partition),
        ms(t.factors),
        ms(t.symbols),
        ms(t.precondition),
        ms(t.effects),
        ms(t.total),
    )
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

/// Reads `dir/transitions.csv` with its `skills.txt` through the dataset reader (errors
/// name file, line and column) into the learner's rows (images flattened).
pub fn read_dir(dir: &Path) -> Result<Transitions, CliError> {
    Ok(read_dataset(dir)?.data)
}

/// Reads a dataset folder: numeric states as they are, camera images decoded (each file
/// once) and flattened to their grey levels, all of one size.
pub fn read_dataset(dir: &Path) -> Result<Dataset, CliError> {
    let data = read_transitions(&dir.join("transitions.csv"))
        .map_err(|e| CliError::Other(e.to_string()))?;
    to_rows(data)
}

/// One decoded image per file, with the size every image must share.
struct ImageCache {
    size: Option<(usize, usize)>,
    pixels: hashbrown::HashMap<PathBuf, Vec<f64>>,
}

impl ImageCache {
    fn load(&mut self, p: &Path) -> Result<Vec<f64>, CliError> {
        if let Some(v) = self.pixels.get(p) {
            return Ok(v.clone());
        }
        let bytes = std::fs::read(p).map_err(|e| CliError::io(p, e))?;
        let im = GrayImage::from_png(&bytes)
            .map_err(|e| CliError::Other(format!("{}: {e}", p.display())))?;
        match self.size {
            None => self.size = Some((im.width, im.height)),
            Some((w, h)) if (w, h) != (im.width, im.height) => {
                return Err(CliError::Other(format!(
                    "{}: an image of {} x {} pixels, the others are {w} x {h}",
                    p.display(),
                    im.width,
                    im.height
                )))
            }
            Some(_) => {}
        }
        let v: Vec<f64> = im.pixels.iter().map(|&b| f64::from(b)).collect();
        self.pixels.insert(p.to_path_buf(), v.clone());
        Ok(v)
    }
}

/// The learner's input from a read dataset: readings, executable flags per skill.
fn to_rows(data: dataset::Transitions) -> Result<Dataset, CliError> {
    let n = data.skills.len();
    let mut cache = ImageCache {
        size: None,
        pixels: hashbrown::HashMap::new(),
    };
    let mut rows = Vec::with_capacity(data.rows.len());
    for t in data.rows {
        let (pre, post) = match (t.pre, t.post) {
            (Observation::State(a), Observation::State(b)) => (a, b),
            (Observation::Image(a), Observation::Image(b)) => (cache.load(&a)?, cache.load(&b)?),
            // The reader gives one kind of reading for a whole file.
            _ => {
                return Err(CliError::Other(
                    "a row mixes a numeric state and an image".into(),
                ))
            }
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
    let state_variables = match (cache.size, data.images) {
        (Some((w, h)), true) => (0..w * h).map(|i| format!("px{i}")).collect(),
        _ => data.state_variables,
    };
    Ok(Dataset {
        data: Transitions {
            state_variables,
            skills: data.skills,
            rows,
        },
        image: if data.images { cache.size } else { None },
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
        let ds = read_dataset(&plates).expect("reads");
        assert_eq!(ds.image, Some((120, 72)));
        assert_eq!(ds.data.rows.len(), crate::domains::plates::TRANSITIONS);
        assert!(ds.data.rows.iter().all(|r| r.pre.len() == 120 * 72));
    }
}
