//! Steps 5–6: preconditions. Per partition an RBF SVM with Platt probabilities
//! (linfa-svm) separates its start states (positives; for a skill of one partition also
//! the states where the oracle allowed it) from the states where its skill
//! was not executable and the starts of the skill's other partitions (negatives). The
//! precondition mask is chosen by backward elimination over factors: by default a
//! factor goes when the symbols of the others still separate every positive from every
//! negative example ([`MaskSelection::Consistency`]), else by 3-fold cross-validated
//! balanced accuracy. σ_pre is every combination of one symbol per mask factor whose
//! grounding samples the classifier accepts on average; combinations the data already
//! settles (read only where the partition ran, or where it could not) are not sampled.

use super::partition::LearnedPartition;
use super::{LearnError, LearnOptions, MaskSelection, Score, Transitions};
use crate::skills::{grounding::seeded, ChaCha, SkillModel};
use linfa::dataset::{Dataset, Pr};
use linfa::traits::{Fit, Predict};
use linfa_svm::Svm;
use ndarray::{Array1, Array2};
use rand::seq::SliceRandom;
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// The learned precondition of one partition.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnedPrecondition {
    /// The factors (indices) of its precondition mask.
    pub mask: Vec<usize>,
    /// σ_pre as symbol names (each combination one symbol per mask factor); `[[]]` when
    /// the skill was executable wherever it was recorded (no negatives).
    pub combinations: Vec<Vec<String>>,
    /// 3-fold cross-validated balanced accuracy of the chosen mask.
    pub cv_accuracy: f64,
}

/// At most this many candidate combinations per partition; beyond it the product of
/// the mask factors' symbol sets is too large to sample (reported, not truncated).
pub const MAX_COMBINATIONS: usize = 100_000;

/// A trained classifier over some state variables, on z-scored features.
struct Classifier {
    vars: Vec<usize>,
    mean: Vec<f64>,
    sd: Vec<f64>,
    svm: Model,
    score: Score,
}

enum Model {
    Prob(Svm<f64, Pr>),
    Sign(Svm<f64, bool>),
    /// One class only in the training data.
    Constant(f64),
}

impl Classifier {
    fn features(&self, state: &[f64]) -> Array1<f64> {
        Array1::from_iter(
            self.vars
                .iter()
                .enumerate()
                .map(|(k, &v)| (state[v] - self.mean[k]) / self.sd[k]),
        )
    }

    /// The score of `state` (a full state vector): with [`Score::Vote`] 1 or 0 by the
    /// side of the decision boundary, with [`Score::Platt`] the Platt probability.
    fn prob(&self, state: &[f64]) -> f64 {
        let x = self.features(state);
        match &self.svm {
            Model::Prob(m) if self.score == Score::Vote => {
                if m.weighted_sum(&x) - m.rho > 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Model::Prob(m) => f64::from(*m.predict(x.view())),
            Model::Sign(m) => {
                if m.predict(x.view()) {
                    1.0
                } else {
                    0.0
                }
            }
            Model::Constant(p) => *p,
        }
    }
}

/// Trains a classifier on `(state, label)` examples over the given variables.
fn train(
    examples: &[(&[f64], bool)],
    vars: &[usize],
    scale: &(Vec<f64>, Vec<f64>),
    opts: &LearnOptions,
) -> Result<Classifier, LearnError> {
    let mean: Vec<f64> = vars.iter().map(|&v| scale.0[v]).collect();
    let sd: Vec<f64> = vars.iter().map(|&v| scale.1[v]).collect();
    let mut c = Classifier {
        vars: vars.to_vec(),
        mean,
        sd,
        svm: Model::Constant(0.0),
        score: opts.score,
    };
    let pos = examples.iter().filter(|e| e.1).count();
    if pos == 0 || pos == examples.len() || vars.is_empty() {
        c.svm = Model::Constant(pos as f64 / examples.len().max(1) as f64);
        return Ok(c);
    }
    let x = Array2::from_shape_fn((examples.len(), vars.len()), |(i, k)| {
        (examples[i].0[vars[k]] - c.mean[k]) / c.sd[k]
    });
    let y = Array1::from_iter(examples.iter().map(|e| e.1));
    let ds = Dataset::new(x, y);
    let eps = 1.0 / opts.svm_gamma;
    // Balanced class weights: a partition's starts are usually far fewer than the
    // negatives, and equal weights would let the SVM give the rare class up.
    let n = examples.len() as f64;
    let c_pos = opts.svm_c * n / (2.0 * pos as f64);
    let c_neg = opts.svm_c * n / (2.0 * (examples.len() - pos) as f64);
    let fitted = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        match Svm::<f64, Pr>::params()
            .pos_neg_weights(c_pos, c_neg)
            .gaussian_kernel(eps)
            .eps(1e-3)
            .fit(&ds)
        {
            Ok(m) => Ok(Model::Prob(m)),
            // Platt scaling can fail to converge; the plain decision still classifies.
            Err(_) => Svm::<f64, bool>::params()
                .pos_neg_weights(c_pos, c_neg)
                .gaussian_kernel(eps)
                .eps(1e-3)
                .fit(&ds)
                .map(Model::Sign)
                .map_err(|e| e.to_string()),
        }
    }));
    c.svm = match fitted {
        Ok(Ok(m)) => m,
        Ok(Err(e)) => {
            return Err(LearnError::Numerical {
                stage: "precondition SVM",
                message: e,
            })
        }
        Err(_) => {
            return Err(LearnError::Numerical {
                stage: "precondition SVM",
                message: "the SVM library panicked".into(),
            })
        }
    };
    Ok(c)
}

/// Balanced accuracy (mean of the true-positive and true-negative rates).
fn balanced_accuracy(c: &Classifier, examples: &[(&[f64], bool)]) -> f64 {
    let (mut tp, mut p, mut tn, mut n) = (0usize, 0usize, 0usize, 0usize);
    for (x, label) in examples {
        let yes = c.prob(x) > 0.5;
        if *label {
            p += 1;
            tp += usize::from(yes);
        } else {
            n += 1;
            tn += usize::from(!yes);
        }
    }
    let rate = |a: usize, b: usize| if b == 0 { 1.0 } else { a as f64 / b as f64 };
    (rate(tp, p) + rate(tn, n)) / 2.0
}

/// Per-variable mean and sd over all start states (the SVM's feature scaling).
fn scaling(data: &Transitions) -> (Vec<f64>, Vec<f64>) {
    let n = data.state_variables.len();
    let m = data.rows.len().max(1) as f64;
    let mean: Vec<f64> = (0..n)
        .map(|i| data.rows.iter().map(|r| r.pre[i]).sum::<f64>() / m)
        .collect();
    let sd = (0..n)
        .map(|i| {
            let v = data
                .rows
                .iter()
                .map(|r| (r.pre[i] - mean[i]).powi(2))
                .sum::<f64>()
                / m;
            v.sqrt().max(1e-12 * mean[i].abs().max(1.0))
        })
        .collect();
    (mean, sd)
}

/// Learns the preconditions of all partitions, in partition order.
pub fn preconditions(
    data: &Transitions,
    partitions: &[LearnedPartition],
    factors: &[Vec<usize>],
    model: &SkillModel,
    opts: &LearnOptions,
) -> Result<Vec<LearnedPrecondition>, LearnError> {
    preconditions_with_progress(data, partitions, factors, model, opts, &|_, _| {})
}

/// [`preconditions`], calling `progress(done, total)` as partitions finish. Partitions
/// are independent (each has its own seeded generator), so they run in parallel and
/// the result does not depend on the number of threads.
pub fn preconditions_with_progress(
    data: &Transitions,
    partitions: &[LearnedPartition],
    factors: &[Vec<usize>],
    model: &SkillModel,
    opts: &LearnOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<LearnedPrecondition>, LearnError> {
    let scale = scaling(data);
    let done = AtomicUsize::new(0);
    (0..partitions.len())
        .into_par_iter()
        .map(|p| {
            let r = one_partition(data, partitions, p, factors, model, opts, &scale);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, partitions.len());
            r
        })
        .collect()
}

/// σ_pre and the mask of partition `p`.
fn one_partition(
    data: &Transitions,
    partitions: &[LearnedPartition],
    p: usize,
    factors: &[Vec<usize>],
    model: &SkillModel,
    opts: &LearnOptions,
    scale: &(Vec<f64>, Vec<f64>),
) -> Result<LearnedPrecondition, LearnError> {
    let part = &partitions[p];
    let mut rng = seeded(opts.seed ^ (p as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let own = part.rows();
    let mut pos: Vec<&[f64]> = own.iter().map(|&r| data.rows[r].pre.as_slice()).collect();
    // A skill with one partition may run wherever the oracle allowed it, also where
    // another skill was picked: those states are positives too. (With several
    // partitions it is unknown which one such a state belongs to.)
    if partitions.iter().filter(|q| q.skill == part.skill).count() == 1 {
        pos.extend(
            data.rows
                .iter()
                .filter(|r| r.executable[part.skill] && r.skill != part.skill)
                .map(|r| r.pre.as_slice()),
        );
    }
    let mut neg: Vec<&[f64]> = data
        .rows
        .iter()
        .filter(|r| !r.executable[part.skill])
        .map(|r| r.pre.as_slice())
        .collect();
    for (q, other) in partitions.iter().enumerate() {
        if q != p && other.skill == part.skill {
            neg.extend(other.rows().iter().map(|&r| data.rows[r].pre.as_slice()));
        }
    }
    if neg.is_empty() {
        return Ok(LearnedPrecondition {
            mask: Vec::new(),
            combinations: vec![Vec::new()],
            cv_accuracy: 1.0,
        });
    }
    // The symbol reading of every example, before subsampling: the consistency
    // test and the observed combinations need the rare near-miss negatives (a vial
    // blocking the destination) that subsampling would likely drop.
    let labelled: Vec<(&[f64], bool)> = pos
        .iter()
        .map(|&x| (x, true))
        .chain(neg.iter().map(|&x| (x, false)))
        .collect();
    let all_tuples = symbol_tuples(model, &labelled)?;
    // Bound the SVM's cost: at most half the budget for either class.
    let half = (opts.svm_max_points / 2).max(1);
    pos.shuffle(&mut rng);
    neg.shuffle(&mut rng);
    let keep_pos = pos
        .len()
        .min(half.max(opts.svm_max_points.saturating_sub(neg.len())));
    let keep_neg = neg
        .len()
        .min(opts.svm_max_points.saturating_sub(keep_pos).max(1));
    pos.truncate(keep_pos.max(1));
    neg.truncate(keep_neg);
    let mut examples: Vec<(&[f64], bool)> = pos
        .iter()
        .map(|&x| (x, true))
        .chain(neg.iter().map(|&x| (x, false)))
        .collect();
    examples.shuffle(&mut rng);
    let vars_of = |mask: &[usize]| -> Vec<usize> {
        let mut v: Vec<usize> = mask
            .iter()
            .flat_map(|&f| factors[f].iter().copied())
            .collect();
        v.sort_unstable();
        v
    };
    // 3-fold cross-validated balanced accuracy (folds: every third example of the
    // shuffled list); one hold-out third was too noisy with a dozen positives.
    let cv = |mask: &[usize]| -> Result<f64, LearnError> {
        if examples.len() < 9 {
            let c = train(&examples, &vars_of(mask), scale, opts)?;
            return Ok(balanced_accuracy(&c, &examples));
        }
        let mut sum = 0.0;
        for k in 0..3 {
            let split = |keep: bool| -> Vec<(&[f64], bool)> {
                examples
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| (i % 3 == k) != keep)
                    .map(|(_, e)| *e)
                    .collect()
            };
            let c = train(&split(true), &vars_of(mask), scale, opts)?;
            sum += balanced_accuracy(&c, &split(false));
        }
        Ok(sum / 3.0)
    };
    let mut mask: Vec<usize> = (0..factors.len()).collect();
    let acc;
    match opts.selection {
        MaskSelection::Consistency => {
            for f in 0..factors.len() {
                let trial: Vec<usize> = mask.iter().copied().filter(|&g| g != f).collect();
                if consistent(&all_tuples, &trial) {
                    mask = trial;
                }
            }
            acc = cv(&mask)?;
        }
        MaskSelection::CrossValidated => {
            let full_acc = cv(&mask)?;
            let mut best = full_acc;
            for f in 0..factors.len() {
                let trial: Vec<usize> = mask.iter().copied().filter(|&g| g != f).collect();
                let a = cv(&trial)?;
                if a >= full_acc - opts.selection_tolerance {
                    mask = trial;
                    best = a;
                }
            }
            acc = best;
        }
    }
    let mut classifier = train(&examples, &vars_of(&mask), scale, opts)?;
    let seen = observed_only_at_positives(&all_tuples, &mask);
    let mut combinations = sample_combinations(model, &mask, &classifier, &seen, opts, &mut rng)?;
    if combinations.is_empty() && classifier.score == Score::Platt {
        // The partition was seen to run, so some combination must allow it; Platt
        // probabilities fitted on few positives can sit below the threshold
        // everywhere (seen on the vials data), the decision boundary does not.
        classifier.score = Score::Vote;
        combinations = sample_combinations(model, &mask, &classifier, &seen, opts, &mut rng)?;
    }
    Ok(LearnedPrecondition {
        mask,
        combinations,
        cv_accuracy: acc,
    })
}

/// A state read as symbols (per factor, the first symbol holding there, if any) with
/// its label.
type Tuple = (Vec<Option<usize>>, bool);

/// Per example: for each factor, the first symbol holding there (`None` when none
/// does), with its label.
fn symbol_tuples(
    model: &SkillModel,
    examples: &[(&[f64], bool)],
) -> Result<Vec<Tuple>, LearnError> {
    examples
        .iter()
        .map(|(x, label)| {
            let holding = model.holding(x)?;
            let t = (0..model.factors.len())
                .map(|f| {
                    holding
                        .iter()
                        .copied()
                        .find(|&s| model.factor_of(s) == Some(f))
                })
                .collect();
            Ok((t, *label))
        })
        .collect()
}

/// Whether no positive and negative example read the same symbols on `mask`'s factors,
/// i.e. the symbols of the mask still tell them apart.
fn consistent(tuples: &[Tuple], mask: &[usize]) -> bool {
    let key = |t: &[Option<usize>]| -> Vec<Option<usize>> { mask.iter().map(|&f| t[f]).collect() };
    let positives: hashbrown::HashSet<Vec<Option<usize>>> = tuples
        .iter()
        .filter(|(_, l)| *l)
        .map(|(t, _)| key(t))
        .collect();
    !tuples
        .iter()
        .any(|(t, l)| !*l && positives.contains(&key(t)))
}

/// The symbol combinations on `mask` (one symbol per factor, all present) that some
/// positive example reads and no negative one does.
fn observed_only_at_positives(tuples: &[(Vec<Option<usize>>, bool)], mask: &[usize]) -> Observed {
    let key = |t: &[Option<usize>]| -> Option<Vec<usize>> { mask.iter().map(|&f| t[f]).collect() };
    let negatives: hashbrown::HashSet<Vec<usize>> = tuples
        .iter()
        .filter(|(_, l)| !*l)
        .filter_map(|(t, _)| key(t))
        .collect();
    let positives = tuples
        .iter()
        .filter(|(_, l)| *l)
        .filter_map(|(t, _)| key(t))
        .filter(|k| !negatives.contains(k))
        .collect();
    Observed {
        positives,
        negatives,
    }
}

/// Whether each of `combo`'s symbols occurs, at its factor, in some combination read
/// only where the partition ran. The RBF classifier is local: a combination the data
/// never showed (the vials data has 11 of the 12 placements of the other two vials
/// around an empty destination) sits far from every training point and is rejected
/// even though each of its parts was seen allowed. Accepting it generalises over the
/// factors one at a time, never over what the data contradicts (combinations read at
/// a negative are decided before this).
fn supported_per_factor(combo: &[usize], positives: &hashbrown::HashSet<Vec<usize>>) -> bool {
    (0..combo.len()).all(|i| positives.iter().any(|p| p[i] == combo[i]))
}

/// Symbol combinations on a mask read in the data.
struct Observed {
    /// Read at some positive and at no negative: accepted without sampling.
    positives: hashbrown::HashSet<Vec<usize>>,
    /// Read at some negative (a state where the partition could not run): rejected
    /// without sampling, which also keeps σ_pre consistent with the data.
    negatives: hashbrown::HashSet<Vec<usize>>,
}

/// σ_pre: the combinations (one symbol per mask factor) whose grounding samples the
/// classifier accepts with mean score above the threshold; combinations the data
/// settles are not sampled: those read where the partition ran and never where it
/// could not are in (the RBF classifier is local and may reject a combination it saw a
/// handful of times), those read where it could not run are out.
fn sample_combinations(
    model: &SkillModel,
    mask: &[usize],
    classifier: &Classifier,
    seen: &Observed,
    opts: &LearnOptions,
    rng: &mut ChaCha,
) -> Result<Vec<Vec<String>>, LearnError> {
    let per_factor: Vec<Vec<usize>> = mask.iter().map(|&f| model.symbols_of(f)).collect();
    let total = per_factor
        .iter()
        .try_fold(1usize, |acc, s| acc.checked_mul(s.len()))
        .unwrap_or(usize::MAX);
    if total > MAX_COMBINATIONS {
        return Err(LearnError::Input(format!(
            "a precondition mask of {} factors has {total} symbol combinations (more than {MAX_COMBINATIONS})",
            mask.len()
        )));
    }
    if mask.is_empty() {
        // No factor matters: the classifier is constant; keep "always" when it accepts.
        let p = classifier.prob(&vec![0.0; model.state_variables.len()]);
        return Ok(if p > opts.precondition_threshold {
            vec![Vec::new()]
        } else {
            Vec::new()
        });
    }
    let mut out = Vec::new();
    let mut idx = vec![0usize; per_factor.len()];
    let mut state = vec![0.0; model.state_variables.len()];
    let samples = opts.precondition_samples.max(1);
    'combos: loop {
        if per_factor.iter().any(Vec::is_empty) {
            break;
        }
        let combo: Vec<usize> = idx.iter().zip(&per_factor).map(|(&k, s)| s[k]).collect();
        let (mut sum, draws) = if seen.positives.contains(&combo) {
            (f64::INFINITY, 0)
        } else if seen.negatives.contains(&combo) {
            (0.0, 0)
        } else {
            (0.0, samples)
        };
        for _ in 0..draws {
            for &s in &combo {
                let Some(f) = model.factor_of(s) else {
                    continue;
                };
                for (pos, v) in model
                    .factor_positions(f)
                    .into_iter()
                    .zip(model.sample(s, rng))
                {
                    state[pos] = v;
                }
            }
            sum += classifier.prob(&state);
        }
        if sum / samples as f64 > opts.precondition_threshold
            || (draws > 0 && supported_per_factor(&combo, &seen.positives))
        {
            out.push(
                combo
                    .iter()
                    .map(|&s| model.symbols[s].name.clone())
                    .collect(),
            );
        }
        // Next combination (odometer order).
        for k in (0..idx.len()).rev() {
            idx[k] += 1;
            if idx[k] < per_factor[k].len() {
                continue 'combos;
            }
            idx[k] = 0;
        }
        break;
    }
    Ok(out)
}
