//! Step 1: effect masks. A transition's mask holds the state variables whose value
//! changed by more than a tolerance; the tolerance comes from the noise the data shows.

use super::{LearnError, MaskTolerance, Transitions};

/// Per-variable noise figures estimated from the data.
#[derive(Clone, Debug, PartialEq)]
pub struct Noise {
    /// The sd of one observation's noise (a difference of two observations has √2 times
    /// this); the unit in which DBSCAN measures distances.
    pub obs_sd: Vec<f64>,
    /// The effect-mask tolerance: |x_post − x_pre| above it is a change.
    pub tolerance: Vec<f64>,
}

/// 0.6745 is the median of |Z| for a standard normal Z: median |d| / 0.6745 estimates
/// the sd of d.
const MAD_TO_SD: f64 = 0.6745;

/// The smallest sd used, relative to a variable's magnitude: noise-free data would give
/// zero and make every distance infinite.
const SD_FLOOR: f64 = 1e-9;

/// Skills with fewer rows than this are too few for a median of their own.
pub const MIN_ROWS_PER_SKILL: usize = 5;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        0.0
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

impl Noise {
    /// Estimates the noise of every variable: per skill, the median |x_post − x_pre|
    /// over its rows, divided by 0.6745, and the smallest of these over the skills with
    /// at least [`MIN_ROWS_PER_SKILL`] rows. A skill that leaves a variable alone (one
    /// moving another object) shows only noise there; the minimum over skills makes the
    /// estimate hold even when most transitions move the variable.
    pub fn estimate(data: &Transitions, mode: MaskTolerance) -> Result<Noise, LearnError> {
        let n = data.state_variables.len();
        let mut obs_sd = Vec::with_capacity(n);
        let mut tolerance = Vec::with_capacity(n);
        for i in 0..n {
            let diffs_of = |skill: Option<usize>| -> Vec<f64> {
                data.rows
                    .iter()
                    .filter(|r| skill.is_none_or(|a| r.skill == a))
                    .map(|r| (r.post[i] - r.pre[i]).abs())
                    .collect()
            };
            let per_skill = (0..data.skills.len())
                .map(|a| diffs_of(Some(a)))
                .filter(|d| d.len() >= MIN_ROWS_PER_SKILL)
                .map(median)
                .fold(f64::INFINITY, f64::min);
            let med = if per_skill.is_finite() {
                per_skill
            } else {
                median(diffs_of(None))
            };
            let scale = data
                .rows
                .iter()
                .map(|r| r.pre[i].abs().max(r.post[i].abs()))
                .fold(1.0f64, f64::max);
            let start = (med / MAD_TO_SD).max(SD_FLOOR * scale);
            let all: Vec<f64> = diffs_of(None);
            let diff_sd = refine(&all, start, REFINE_K).max(SD_FLOOR * scale);
            obs_sd.push(diff_sd / std::f64::consts::SQRT_2);
            tolerance.push(match mode {
                MaskTolerance::Auto { k } => {
                    if !(k.is_finite() && k > 0.0) {
                        return Err(LearnError::Input(format!(
                            "mask tolerance factor {k} is not positive"
                        )));
                    }
                    k * diff_sd
                }
                MaskTolerance::Absolute(t) => {
                    if !(t.is_finite() && t > 0.0) {
                        return Err(LearnError::Input(format!(
                            "mask tolerance {t} is not positive"
                        )));
                    }
                    t
                }
            });
        }
        Ok(Noise { obs_sd, tolerance })
    }
}

/// The cut of [`refine`], in sds: a difference above it counts as a move.
const REFINE_K: f64 = 5.0;

/// Refines a noise sd estimate `sd` of differences `d` (absolute values): the root mean
/// square of the differences within `k` sds, again with the new sd, until it settles.
/// The starting estimate is the smallest per-skill median, which a skill with a few
/// rows (the plates' 8-10 per green skill) and a variable whose noise depends on where
/// its object is (an image component reading a plate in one region more than in
/// another) make low: on the plates it was a third of the noise of the rows where the
/// plate stayed, and a failed skill's jitter then passed for a move. Every row where
/// the variable did not change contributes, so the estimate is the pooled noise; a cut
/// at 5 sds leaves out moves and keeps all but 6e-7 of the noise.
fn refine(d: &[f64], mut sd: f64, k: f64) -> f64 {
    for _ in 0..100 {
        let inside: Vec<f64> = d.iter().copied().filter(|v| *v <= k * sd).collect();
        if inside.is_empty() {
            return sd;
        }
        let next = (inside.iter().map(|v| v * v).sum::<f64>() / inside.len() as f64).sqrt();
        if !(next.is_finite() && next > 0.0) || (next - sd).abs() <= 1e-9 * sd {
            return if next.is_finite() && next > 0.0 {
                next
            } else {
                sd
            };
        }
        sd = next;
    }
    sd
}

/// The effect mask of every row: which variables changed beyond their tolerance.
pub fn effect_masks(data: &Transitions, noise: &Noise) -> Vec<Vec<bool>> {
    data.rows
        .iter()
        .map(|r| {
            (0..r.pre.len())
                .map(|i| (r.post[i] - r.pre[i]).abs() > noise.tolerance[i])
                .collect()
        })
        .collect()
}
