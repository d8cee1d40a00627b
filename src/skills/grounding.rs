//! Grounding queries: which symbols hold in a continuous state, and sampling a state
//! from a symbol's grounding set.
//!
//! The paper (section 3.2) grounds a symbol σ to G(σ) = {x : |x − μ| < 5 sd}, the states
//! within five standard deviations of the mean of the density fitted to σ's data, read
//! per component: an open box around μ. A symbol holds in a state when the state's
//! values for the symbol's factor lie in that box.

use super::{Bounds, Grounding, ModelError, ModelErrorKind, SkillModel};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};

/// The random number generator of every sampling function: seeded, so that a run is
/// reproducible (ChaCha8: portable, the same stream on every platform).
pub type ChaCha = rand_chacha::ChaCha8Rng;

/// A generator seeded with `seed`.
pub fn seeded(seed: u64) -> ChaCha {
    ChaCha::seed_from_u64(seed)
}

/// How many standard deviations the grounding set spans on each side of the mean.
pub const SD_SPAN: f64 = 5.0;

/// Rejection sampling gives up after this many draws outside the box and clamps the
/// last one into it; for a Gaussian the box holds all but about 6e-7 of the mass per
/// component, so this is never reached in practice with a stored box derived from it.
const MAX_REJECTIONS: usize = 10_000;

fn finite(xs: &[f64], path: &str) -> Result<(), ModelError> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(ModelError::at(
            format!("{path}[{i}]"),
            ModelErrorKind::NonFinite,
        )),
        None => Ok(()),
    }
}

fn dim(found: usize, expected: usize, path: &str) -> Result<(), ModelError> {
    if found == expected {
        Ok(())
    } else {
        Err(ModelError::at(
            path,
            ModelErrorKind::Dimension { expected, found },
        ))
    }
}

/// The Cholesky factor L (L Lᵀ = Σ) of a covariance given row by row, if Σ is symmetric
/// positive definite.
fn cholesky(cov: &[Vec<f64>]) -> Option<DMatrix<f64>> {
    let d = cov.len();
    let m = DMatrix::from_fn(d, d, |i, j| cov[i][j]);
    let scale = m.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1.0);
    for i in 0..d {
        for j in 0..i {
            if (m[(i, j)] - m[(j, i)]).abs() > 1e-9 * scale {
                return None;
            }
        }
    }
    nalgebra::Cholesky::new(m).map(|c| c.l())
}

/// Checks a grounding over a factor of `d` variables.
pub(crate) fn validate(g: &Grounding, d: usize, path: &str) -> Result<(), ModelError> {
    match g {
        Grounding::Gaussian { mean, covariance } => {
            dim(mean.len(), d, &format!("{path}.mean"))?;
            finite(mean, &format!("{path}.mean"))?;
            dim(covariance.len(), d, &format!("{path}.covariance"))?;
            for (i, row) in covariance.iter().enumerate() {
                let p = format!("{path}.covariance[{i}]");
                dim(row.len(), d, &p)?;
                finite(row, &p)?;
            }
            if cholesky(covariance).is_none() {
                return Err(ModelError::at(
                    format!("{path}.covariance"),
                    ModelErrorKind::NotPositiveDefinite,
                ));
            }
        }
        Grounding::Kde { samples, bandwidth } => {
            if samples.is_empty() {
                return Err(ModelError::at(
                    format!("{path}.samples"),
                    ModelErrorKind::OutOfRange("a KDE needs at least one sample".into()),
                ));
            }
            for (i, s) in samples.iter().enumerate() {
                let p = format!("{path}.samples[{i}]");
                dim(s.len(), d, &p)?;
                finite(s, &p)?;
            }
            finite(&[*bandwidth], &format!("{path}.bandwidth"))
                .map_err(|e| ModelError::at(format!("{path}.bandwidth"), e.kind))?;
            if *bandwidth <= 0.0 {
                return Err(ModelError::at(
                    format!("{path}.bandwidth"),
                    ModelErrorKind::OutOfRange(format!("bandwidth {bandwidth} is not positive")),
                ));
            }
        }
    }
    Ok(())
}

/// Relative width below which a box is treated as empty: an open box narrower than this
/// (relative to its position) holds too few floating-point values for sampling to find
/// one inside it (e.g. a mean of 1e300 with sd 0.02 gives low = high).
const MIN_RELATIVE_WIDTH: f64 = 1e-9;

/// Checks that box `b` (stored or derived, at `path`) is wide enough at floating-point
/// precision to hold the values that sampling clamps into it.
pub(crate) fn check_width(b: &Bounds, path: &str) -> Result<(), ModelError> {
    for (i, (lo, hi)) in b.low.iter().zip(&b.high).enumerate() {
        if !lo.is_finite() || !hi.is_finite() {
            return Err(ModelError::at(
                path,
                ModelErrorKind::OutOfRange(format!(
                    "the grounding set overflows on component {i} (from {lo:?} to {hi:?})"
                )),
            ));
        }
        if hi - lo <= MIN_RELATIVE_WIDTH * lo.abs().max(hi.abs()) {
            return Err(ModelError::at(
                path,
                ModelErrorKind::OutOfRange(format!(
                    "the grounding set is empty at floating-point precision on component \
                     {i} (from {lo:?} to {hi:?})"
                )),
            ));
        }
    }
    Ok(())
}

/// Checks a stored box over a factor of `d` variables.
pub(crate) fn validate_bounds(b: &Bounds, d: usize, path: &str) -> Result<(), ModelError> {
    dim(b.low.len(), d, &format!("{path}.low"))?;
    dim(b.high.len(), d, &format!("{path}.high"))?;
    finite(&b.low, &format!("{path}.low"))?;
    finite(&b.high, &format!("{path}.high"))?;
    if let Some(i) = (0..d).find(|&i| b.low[i] >= b.high[i]) {
        return Err(ModelError::at(
            format!("{path}.low[{i}]"),
            ModelErrorKind::OutOfRange(format!("low {} is not below high {}", b.low[i], b.high[i])),
        ));
    }
    check_width(b, path)?;
    Ok(())
}

impl Grounding {
    /// The mean μ and per-component standard deviation sd of the fitted density. For a
    /// KDE (a mixture of N(sample, h²I)) that is the sample mean and
    /// sqrt(sample variance + h²).
    pub fn mean_sd(&self) -> (Vec<f64>, Vec<f64>) {
        match self {
            Grounding::Gaussian { mean, covariance } => {
                let sd = (0..mean.len()).map(|i| covariance[i][i].sqrt()).collect();
                (mean.clone(), sd)
            }
            Grounding::Kde { samples, bandwidth } => {
                let n = samples.len() as f64;
                let d = samples.first().map_or(0, Vec::len);
                let mean: Vec<f64> = (0..d)
                    .map(|i| samples.iter().map(|s| s[i]).sum::<f64>() / n)
                    .collect();
                let sd = (0..d)
                    .map(|i| {
                        let var = samples
                            .iter()
                            .map(|s| (s[i] - mean[i]).powi(2))
                            .sum::<f64>()
                            / n;
                        (var + bandwidth * bandwidth).sqrt()
                    })
                    .collect();
                (mean, sd)
            }
        }
    }

    /// The grounding set's box: μ ± 5 sd per component (section 3.2).
    pub fn five_sd_box(&self) -> Bounds {
        let (mean, sd) = self.mean_sd();
        Bounds {
            low: mean.iter().zip(&sd).map(|(m, s)| m - SD_SPAN * s).collect(),
            high: mean.iter().zip(&sd).map(|(m, s)| m + SD_SPAN * s).collect(),
        }
    }

    /// One draw from the density (not restricted to the box).
    fn draw(&self, rng: &mut ChaCha) -> Vec<f64> {
        match self {
            Grounding::Gaussian { mean, covariance } => {
                let d = mean.len();
                // Validation proved Σ positive definite; if a caller built an invalid
                // model by hand, fall back to independent components.
                let l = cholesky(covariance).unwrap_or_else(|| {
                    DMatrix::from_fn(d, d, |i, j| {
                        if i == j {
                            covariance[i][i].abs().sqrt()
                        } else {
                            0.0
                        }
                    })
                });
                let z = DVector::from_fn(d, |_, _| std_normal(rng));
                let x = l * z;
                (0..d).map(|i| mean[i] + x[i]).collect()
            }
            Grounding::Kde { samples, bandwidth } => {
                let c = &samples[rng.gen_range(0..samples.len())];
                c.iter().map(|m| m + bandwidth * std_normal(rng)).collect()
            }
        }
    }
}

impl Bounds {
    /// Whether `x` lies strictly inside the box.
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.low.len()
            && x.iter()
                .zip(self.low.iter().zip(&self.high))
                .all(|(v, (lo, hi))| lo < v && v < hi)
    }
}

/// A standard normal draw (Box–Muller), so no distribution crate is needed.
fn std_normal(rng: &mut ChaCha) -> f64 {
    // 1 - u is in (0, 1], so the logarithm is finite.
    let u: f64 = 1.0 - rng.gen::<f64>();
    let v: f64 = rng.gen::<f64>();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

impl SkillModel {
    /// The grounding box of symbol `s` (index into `symbols`): the stored one, else
    /// derived from its density.
    pub fn bounds(&self, s: usize) -> Bounds {
        let sym = &self.symbols[s];
        sym.bounds
            .clone()
            .unwrap_or_else(|| sym.grounding.five_sd_box())
    }

    /// The positions in a state vector of factor `f`'s variables.
    pub fn factor_positions(&self, f: usize) -> Vec<usize> {
        self.factors[f]
            .variables
            .iter()
            .filter_map(|v| self.state_variables.iter().position(|n| n == v))
            .collect()
    }

    fn check_state(&self, state: &[f64]) -> Result<(), ModelError> {
        dim(state.len(), self.state_variables.len(), "state")?;
        finite(state, "state")
    }

    /// The factor index of symbol `s`, if its factor exists (always, for a validated
    /// model).
    pub fn factor_of(&self, s: usize) -> Option<usize> {
        self.factor_index(&self.symbols[s].factor)
    }

    /// Whether symbol `s` holds in the continuous `state` (one value per state
    /// variable): its factor's values lie in the grounding box.
    pub fn holds(&self, s: usize, state: &[f64]) -> Result<bool, ModelError> {
        self.check_state(state)?;
        let f = self.factor_of(s).ok_or_else(|| {
            ModelError::at(
                format!("symbols[{s}].factor"),
                ModelErrorKind::UnknownFactor(self.symbols[s].factor.clone()),
            )
        })?;
        let x: Vec<f64> = self.factor_positions(f).iter().map(|&i| state[i]).collect();
        Ok(self.bounds(s).contains(&x))
    }

    /// The symbols (indices) that hold in `state`, in model order.
    pub fn holding(&self, state: &[f64]) -> Result<Vec<usize>, ModelError> {
        let mut out = Vec::new();
        for s in 0..self.symbols.len() {
            if self.holds(s, state)? {
                out.push(s);
            }
        }
        Ok(out)
    }

    /// Draws values for symbol `s`'s factor variables from its density, restricted to
    /// its grounding box (rejection sampling), so the symbol holds at the result.
    /// Deterministic given the generator's state.
    pub fn sample(&self, s: usize, rng: &mut ChaCha) -> Vec<f64> {
        let b = self.bounds(s);
        let g = &self.symbols[s].grounding;
        let mut x = g.draw(rng);
        for _ in 0..MAX_REJECTIONS {
            if b.contains(&x) {
                return x;
            }
            x = g.draw(rng);
        }
        // Pull the last draw just inside the open box.
        x.iter()
            .zip(b.low.iter().zip(&b.high))
            .map(|(v, (lo, hi))| {
                let eps = (hi - lo) * 1e-6;
                let (a, b) = (lo + eps, hi - eps);
                // Validation keeps boxes finite and wide enough for a < b; a model built
                // by hand may not be, and `clamp` must not panic on it.
                if a < b && !v.is_nan() {
                    v.clamp(a, b)
                } else {
                    lo + (hi - lo) / 2.0
                }
            })
            .collect()
    }

    /// A full state where the given symbols hold: starts from `base` (one value per state
    /// variable) and overwrites each symbol's factor with a sample from it.
    pub fn sample_state(
        &self,
        symbols: &[usize],
        base: &[f64],
        rng: &mut ChaCha,
    ) -> Result<Vec<f64>, ModelError> {
        self.check_state(base)?;
        let mut state = base.to_vec();
        for &s in symbols {
            let Some(f) = self.factor_of(s) else {
                return Err(ModelError::at(
                    format!("symbols[{s}].factor"),
                    ModelErrorKind::UnknownFactor(self.symbols[s].factor.clone()),
                ));
            };
            for (pos, v) in self
                .factor_positions(f)
                .into_iter()
                .zip(self.sample(s, rng))
            {
                state[pos] = v;
            }
        }
        Ok(state)
    }
}
