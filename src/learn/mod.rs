//! Symbol generation from transition data (the paper's section 3.2 after Konidaris et
//! al. 2018; `../shared/design/algorithms.md` §5): from rows `(x_pre, skill, x_post,
//! executable skills)` alone, learn a [`SkillModel`] — factors, symbols with Gaussian or
//! KDE groundings and their 5-sd boxes, skills split into partitions, σ_pre
//! combinations and outcomes with True/False/stay sets.
//!
//! One small module per stage, each a plain function over plain data:
//! [`masks`] (step 1), [`partition`] (2), [`factors`] (3), [`symbols`] (4: densities and
//! merging), [`precondition`] (5–6: SVM, feature selection, σ_pre sampling), [`effects`]
//! (7: False and stay sets), and [`ica`] (8: images to independent components);
//! [`evaluate`] measures learned preconditions against an oracle.
//! [`learn`] runs them in order. Everything random takes a generator seeded from
//! [`LearnOptions::seed`], so a run is deterministic.
//!
//! This module never sees a simulator's ground truth: only [`Transitions`].

pub mod effects;
mod error;
pub mod evaluate;
pub mod factors;
pub mod ica;
pub mod masks;
pub mod partition;
pub mod precondition;
pub mod symbols;

pub use error::LearnError;

use crate::skills::{Factor, Outcome, Partition, Skill, SkillModel};
use std::time::{Duration, Instant};

/// The learner's input: recorded transitions over named continuous state variables.
#[derive(Clone, Debug, PartialEq)]
pub struct Transitions {
    /// Names of the state variables, in the order of every state vector.
    pub state_variables: Vec<String>,
    /// Names of the given (unpartitioned) skills; [`Row::skill`] indexes this list.
    pub skills: Vec<String>,
    /// The recorded transitions.
    pub rows: Vec<Row>,
}

impl Transitions {
    /// The data as if skill `name` had never been given: its rows and its column of
    /// executable flags removed (blocks' spec 4 learns without the `c_to_b` data).
    /// `None` if no skill has that name.
    pub fn without_skill(&self, name: &str) -> Option<Transitions> {
        let gone = self.skills.iter().position(|s| s == name)?;
        let rows = self
            .rows
            .iter()
            .filter(|r| r.skill != gone)
            .map(|r| Row {
                pre: r.pre.clone(),
                skill: if r.skill > gone { r.skill - 1 } else { r.skill },
                post: r.post.clone(),
                executable: r
                    .executable
                    .iter()
                    .enumerate()
                    .filter(|&(i, _)| i != gone)
                    .map(|(_, &e)| e)
                    .collect(),
            })
            .collect();
        let mut skills = self.skills.clone();
        skills.remove(gone);
        Some(Transitions {
            state_variables: self.state_variables.clone(),
            skills,
            rows,
        })
    }
}

/// One recorded transition.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The state before the skill ran (one value per state variable).
    pub pre: Vec<f64>,
    /// The skill that ran (index into [`Transitions::skills`]).
    pub skill: usize,
    /// The state after it.
    pub post: Vec<f64>,
    /// Which skills the oracle allowed in `pre` (one flag per skill).
    pub executable: Vec<bool>,
}

/// How the effect-mask tolerance is chosen (step 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MaskTolerance {
    /// `k` times the per-variable noise of a difference, estimated from the data as the
    /// median |x_post − x_pre| / 0.6745 (robust as long as most transitions leave a
    /// variable alone, as when each skill moves one object).
    Auto {
        /// Multiple of the estimated noise sd.
        k: f64,
    },
    /// The same absolute tolerance for every variable.
    Absolute(f64),
}

/// The density fitted to a symbol's data (step 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DensityKind {
    /// A Gaussian with the sample mean and covariance.
    Gaussian,
    /// A Gaussian KDE with the bandwidth chosen by 3-fold cross-validated likelihood.
    Kde,
}

/// Parameters of the learner; [`Default`] suits object positions in metres with
/// millimetre noise (the blocks and vials domains).
#[derive(Clone, Debug, PartialEq)]
pub struct LearnOptions {
    /// Seed of every random choice (SVM subsampling and folds, σ_pre sampling).
    pub seed: u64,
    /// Effect-mask tolerance.
    pub mask: MaskTolerance,
    /// DBSCAN radius over post-states, in units of each variable's estimated observation
    /// noise sd.
    pub dbscan_eps: f64,
    /// DBSCAN's minimum number of points of a core point's neighbourhood.
    pub dbscan_min_points: usize,
    /// Two effect clusters of one skill are outcomes of one partition when their start
    /// states are shared: the share of the smaller cluster's starts that equal, up to
    /// the effect-mask tolerance in every variable, a start of the other is at least
    /// this.
    pub start_separation: f64,
    /// Density of the symbols.
    pub density: DensityKind,
    /// Two 1-D symbols of a factor merge when the two-sample KS test's p-value is above
    /// this.
    pub ks_alpha: f64,
    /// SVM penalty C.
    pub svm_c: f64,
    /// RBF kernel γ in exp(−γ |x − x'|²), over features scaled to unit variance.
    pub svm_gamma: f64,
    /// At most this many training points per classifier (subsampled, seeded), which
    /// bounds the SVM's quadratic cost.
    pub svm_max_points: usize,
    /// Feature selection drops a factor when 3-fold cross-validated balanced accuracy falls by at most this.
    pub selection_tolerance: f64,
    /// Draws per candidate symbol combination when computing σ_pre.
    pub precondition_samples: usize,
    /// A combination is in σ_pre when the classifier's mean score over its draws is
    /// above this.
    pub precondition_threshold: f64,
    /// What the classifier's score of a state is.
    pub score: Score,
    /// How the precondition mask is chosen.
    pub selection: MaskSelection,
}

/// How a partition's precondition mask is chosen (backward elimination over factors,
/// in factor order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaskSelection {
    /// Drop a factor when the symbols of the remaining ones still separate every
    /// positive from every negative example (the default: on the vials data the
    /// cross-validated variant dropped the factor of a vial blocking the destination,
    /// whose few negatives moved the accuracy by less than the noise of the estimate).
    Consistency,
    /// Drop a factor when 3-fold cross-validated balanced accuracy falls by at most
    /// [`LearnOptions::selection_tolerance`].
    CrossValidated,
}

/// How a precondition classifier scores a state (for σ_pre sampling and for the
/// cross-validated accuracy of feature selection).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Score {
    /// 1 inside the SVM's decision boundary, 0 outside: the mean over a combination's
    /// draws is the share of its grounding the classifier accepts. Used as a fallback
    /// where Platt scores leave σ_pre empty: Platt scaling fitted on the training data
    /// (linfa does not cross-validate it) gave real start states 0.42–0.6 on the vials
    /// data. As the default it let more combinations through (precision 0.80 on the
    /// blocks test world).
    Vote,
    /// The Platt probability of the SVM's decision value (the default, as in
    /// algorithms.md §5 step 6).
    Platt,
}

/// The default effect-mask tolerance, in estimated noise sds of a difference (also the
/// t-test level at which the image reduction calls a component moved by a skill).
pub const DEFAULT_MASK_K: f64 = 5.0;

impl Default for LearnOptions {
    fn default() -> LearnOptions {
        LearnOptions {
            seed: 0,
            mask: MaskTolerance::Auto { k: DEFAULT_MASK_K },
            dbscan_eps: 5.0,
            dbscan_min_points: 3,
            start_separation: 0.5,
            density: DensityKind::Gaussian,
            ks_alpha: 0.01,
            svm_c: 2.0,
            svm_gamma: 4.0,
            svm_max_points: 400,
            selection_tolerance: 0.01,
            precondition_samples: 100,
            precondition_threshold: 0.5,
            score: Score::Platt,
            selection: MaskSelection::Consistency,
        }
    }
}

/// Wall-clock time of each stage.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// Step 1: noise estimate and effect masks.
    pub masks: Duration,
    /// Step 2: partitions and outcomes.
    pub partition: Duration,
    /// Step 3: factors.
    pub factors: Duration,
    /// Step 4: densities and merging.
    pub symbols: Duration,
    /// Steps 5–6: classifiers, feature selection, σ_pre.
    pub precondition: Duration,
    /// Step 7: True/False/stay sets.
    pub effects: Duration,
    /// Step 8 (camera data only): images to components.
    pub ica: Duration,
    /// All of it.
    pub total: Duration,
}

/// What a run found, with the paper's Table-1 figures.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LearnReport {
    /// Time per stage.
    pub times: StageTimes,
    /// Table 1: given skills.
    pub given_skills: usize,
    /// Table 1: partitioned skills (spec system variables).
    pub partitions: usize,
    /// Table 1: symbols after merging.
    pub symbols: usize,
    /// Table 1: transitions used.
    pub transitions: usize,
    /// Factors with at least one symbol.
    pub factors: usize,
    /// Symbols before merging (one per partition, outcome and factor of its mask).
    pub symbols_before_merging: usize,
    /// Merges forced because two groundings still overlapped after the statistical
    /// tests (the encoding's mutual exclusion needs disjoint symbols of a factor).
    pub overlap_merges: usize,
    /// Transitions DBSCAN called noise (not used for symbols).
    pub noise_rows: usize,
    /// Per-variable effect-mask tolerance used.
    pub tolerance: Vec<f64>,
    /// Per partition (in skill-variable order): the factors its precondition mask kept.
    pub precondition_masks: Vec<Vec<String>>,
}

/// Learns a skill model from transitions. Deterministic given `opts.seed`.
pub fn learn(
    data: &Transitions,
    opts: &LearnOptions,
) -> Result<(SkillModel, LearnReport), LearnError> {
    learn_with_progress(data, opts, &|_| {})
}

/// Where learning is, for a progress display: a stage's name and how much of it is done
/// (`done` of `total` units; stages without units report 0 of 1, then 1 of 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Progress {
    /// The stage (`masks`, `partition`, `factors`, `symbols`, `preconditions`, `effects`).
    pub stage: &'static str,
    /// Units done.
    pub done: usize,
    /// Units in the stage.
    pub total: usize,
}

/// [`learn`], reporting progress to `progress` (called from worker threads too, so it
/// must be `Sync`). The result is the same as [`learn`]'s.
pub fn learn_with_progress(
    data: &Transitions,
    opts: &LearnOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<(SkillModel, LearnReport), LearnError> {
    let stage = |stage: &'static str, done: usize| {
        progress(Progress {
            stage,
            done,
            total: 1,
        })
    };
    let start = Instant::now();
    validate(data)?;
    let mut report = LearnReport {
        given_skills: data.skills.len(),
        transitions: data.rows.len(),
        ..LearnReport::default()
    };

    stage("masks", 0);
    let t = Instant::now();
    let noise = masks::Noise::estimate(data, opts.mask)?;
    let row_masks = masks::effect_masks(data, &noise);
    report.tolerance = noise.tolerance.clone();
    report.times.masks = t.elapsed();

    stage("partition", 0);
    let t = Instant::now();
    let parts = partition::partition(data, &row_masks, &noise, opts)?;
    report.noise_rows = parts.noise_rows;
    report.partitions = parts.partitions.len();
    report.times.partition = t.elapsed();

    stage("factors", 0);
    let t = Instant::now();
    let facs = factors::factors(data.state_variables.len(), &parts.partitions);
    report.times.factors = t.elapsed();

    stage("symbols", 0);
    let t = Instant::now();
    let syms = symbols::symbols(data, &parts.partitions, &facs, opts)?;
    report.symbols = syms.symbols.len();
    report.symbols_before_merging = syms.before_merging;
    report.overlap_merges = syms.overlap_merges;
    report.factors = facs
        .iter()
        .enumerate()
        .filter(|(f, _)| syms.symbols.iter().any(|s| s.factor == *f))
        .count();
    report.times.symbols = t.elapsed();

    // The model so far (factors and symbols) is what σ_pre sampling and the False sets
    // query; skills are filled in below.
    let names = factors::names(&data.state_variables, &facs);
    let mut model = SkillModel {
        state_variables: data.state_variables.clone(),
        factors: facs
            .iter()
            .zip(&names)
            .map(|(vars, name)| Factor {
                name: name.clone(),
                variables: vars
                    .iter()
                    .map(|&v| data.state_variables[v].clone())
                    .collect(),
            })
            .collect(),
        symbols: syms.symbols.iter().map(|s| s.to_symbol(&names)).collect(),
        skills: Vec::new(),
        projection: None,
    };

    let t = Instant::now();
    let pre = precondition::preconditions_with_progress(
        data,
        &parts.partitions,
        &facs,
        &model,
        opts,
        &|done, total| {
            progress(Progress {
                stage: "preconditions",
                done,
                total,
            })
        },
    )?;
    report.precondition_masks = pre
        .iter()
        .map(|p| p.mask.iter().map(|&f| names[f].clone()).collect())
        .collect();
    report.times.precondition = t.elapsed();

    stage("effects", 0);
    let t = Instant::now();
    let skill_names = unique_names(&data.skills);
    for (a, name) in skill_names.iter().enumerate() {
        let mut partitions = Vec::new();
        for (p, part) in parts.partitions.iter().enumerate() {
            if part.skill != a {
                continue;
            }
            let outcomes = part
                .outcomes
                .iter()
                .enumerate()
                .map(|(o, out)| {
                    let sets = effects::outcome_sets(&model, &facs, &syms.assignment[p][o]);
                    Outcome {
                        frequency: out.frequency,
                        becomes_true: sets.becomes_true,
                        becomes_false: sets.becomes_false,
                        stay: sets.stay,
                    }
                })
                .collect();
            partitions.push(Partition {
                precondition: pre[p].combinations.clone(),
                outcomes,
            });
        }
        // A skill never observed has no partition; it cannot be in the model.
        if !partitions.is_empty() {
            model.skills.push(Skill {
                name: name.clone(),
                partitions,
            });
        }
    }
    report.times.effects = t.elapsed();
    stage("effects", 1);
    model.validate()?;
    report.times.total = start.elapsed();
    Ok((model, report))
}

/// Learns a skill model from transitions whose states are camera images (`width ·
/// height` grey levels each, row-major): step 8 reduces them to `components`
/// components ([`ica::reduce`]), steps 1–7 run on those, and the model keeps the
/// projection so that it senses new images the same way. Deterministic given
/// `opts.seed`; `progress` as for [`learn_with_progress`] (plus the stage `ICA`).
pub fn learn_images(
    data: &Transitions,
    width: usize,
    height: usize,
    components: usize,
    opts: &LearnOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<(SkillModel, LearnReport, ica::IcaFit), LearnError> {
    let start = Instant::now();
    progress(Progress {
        stage: "ICA",
        done: 0,
        total: 1,
    });
    let k = match opts.mask {
        MaskTolerance::Auto { k } => k,
        MaskTolerance::Absolute(_) => DEFAULT_MASK_K,
    };
    let (reduced, projection, fit) = ica::reduce(data, width, height, components, k)?;
    let ica_time = start.elapsed();
    let (mut model, mut report) = learn_with_progress(&reduced, opts, progress)?;
    model.projection = Some(projection);
    model.validate()?;
    report.times.ica = ica_time;
    report.times.total = start.elapsed();
    Ok((model, report, fit))
}

/// Checks shapes and values before any stage runs.
fn validate(data: &Transitions) -> Result<(), LearnError> {
    let n = data.state_variables.len();
    if n == 0 {
        return Err(LearnError::Input("no state variables".into()));
    }
    if data.rows.is_empty() {
        return Err(LearnError::Input("no transitions".into()));
    }
    for (i, r) in data.rows.iter().enumerate() {
        if r.pre.len() != n || r.post.len() != n {
            return Err(LearnError::Row {
                row: i,
                message: format!(
                    "{} values before and {} after, expected {n}",
                    r.pre.len(),
                    r.post.len()
                ),
            });
        }
        if r.skill >= data.skills.len() {
            return Err(LearnError::Row {
                row: i,
                message: format!("skill index {} out of range", r.skill),
            });
        }
        if r.executable.len() != data.skills.len() {
            return Err(LearnError::Row {
                row: i,
                message: format!(
                    "{} executable flags, expected {}",
                    r.executable.len(),
                    data.skills.len()
                ),
            });
        }
        if r.pre.iter().chain(&r.post).any(|x| !x.is_finite()) {
            return Err(LearnError::Row {
                row: i,
                message: "a value is not finite".into(),
            });
        }
    }
    Ok(())
}

/// A name usable as a spec variable: characters outside `[A-Za-z0-9_.]` become `_`, and
/// a name not starting with a letter or `_` gets a `_` in front.
pub fn spec_name(raw: &str) -> String {
    let mut s: String = raw
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if !s.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        s.insert(0, '_');
    }
    s
}

/// Spec names for the given skills, made distinct by a numeric suffix where two raw
/// names map to the same one.
fn unique_names(raw: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in raw {
        let base = spec_name(r);
        let mut name = base.clone();
        let mut k = 1;
        while out.contains(&name) {
            name = format!("{base}_{k}");
            k += 1;
        }
        out.push(name);
    }
    out
}

#[cfg(test)]
mod tests;
