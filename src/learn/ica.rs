//! Step 8: images. Greyscale camera images, flattened to vectors, are reduced to a few
//! components by independent component analysis; the learner then runs on those. The
//! projection (mean image, one row per component, per-component scale) is kept with the
//! model ([`Projection`]) so that a new image is sensed exactly as the training images
//! were.
//!
//! Components, for `k` asked (the paper keeps 5):
//!
//! * `exposure`: the image's mean grey level. A camera's exposure shifts every pixel of
//!   an image by one amount; it is an independent source of the images that no skill
//!   moves. It is taken out exactly (each image's mean is subtracted before the ICA),
//!   not left to the ICA: on the plates data FastICA did isolate it, but with 105 images
//!   its sample correlation with the plates leaked it into every plate component (a
//!   within-configuration sd of 0.1, five times the rest of the noise).
//! * `ic0` … `ic{k−2}`: independent components of the mean-free images. Whitening uses
//!   the second moments of the transitions' *differences* (`post − pre`), not of the
//!   images. In the images, where the objects happen to be is correlated (on the plates
//!   data the green plate is dirty in 25 of the 36 images with blue clean and in 17 of
//!   35 with blue dirty); whitening on them forces the components to be uncorrelated
//!   there, so every component mixed both plates (a plate's component moved by 0.3–0.45
//!   of its unit sd when the *other* plate moved, which inflated the symbols' sd until
//!   their 5-sd boxes overlapped and merged). A transition moves one object (or
//!   nothing), so in the differences the objects' subspaces are uncorrelated by
//!   construction, and after whitening there they are orthogonal. The rotation inside
//!   the whitened space then maximises the components' non-Gaussianity on the images
//!   (negentropy with the log-cosh contrast, as FastICA), by Jacobi sweeps of plane
//!   rotations over a fine angle grid, each component standardised on the images.
//!   linfa's FastICA cannot be used for this: it always whitens the data it is fitted
//!   on. The sweeps are deterministic (no seed), and FastICA's dependence on its random
//!   start (two of eight seeds ended in another optimum on the plates data) is gone.
//!
//! What the differences span is reported ([`IcaFit::difference_spectrum`]): on the
//! plates data four directions (two per plate: three regions) carry the moves and the
//! fifth is an order of magnitude weaker and is the plates' jitter within a region.
//! So of the paper's five components, four carry the plates and one is the exposure.

use super::{LearnError, Row, Transitions};
use crate::skills::Projection;
use hashbrown::HashMap;
use nalgebra::{DMatrix, SymmetricEigen};

/// The number of components the paper keeps (section 7.3).
pub const PAPER_COMPONENTS: usize = 5;

/// At most this many differences enter the whitening (evenly spaced over the rows): the
/// eigen-decomposition is cubic in their number.
pub const MAX_DIFFERENCES: usize = 2000;

/// Angle steps of a plane rotation's coarse grid over a quarter turn (rotations by a
/// quarter turn only permute and negate the two components).
const ANGLE_STEPS: usize = 180;

/// At most this many Jacobi sweeps.
const MAX_SWEEPS: usize = 50;

/// E[log cosh Z] for a standard normal Z: the Gaussian reference of the contrast.
const GAUSS_LOGCOSH: f64 = 0.374_567_207_529_814_6;

/// Name of the exposure component.
pub const EXPOSURE: &str = "exposure";

/// What the fit found besides the projection.
#[derive(Clone, Debug, PartialEq)]
pub struct IcaFit {
    /// Distinct images the components were fitted on.
    pub images: usize,
    /// Differences the whitening used.
    pub differences: usize,
    /// The largest second-moment eigenvalues of the mean-free differences (grey levels²
    /// summed over pixels), one more than the independent components kept, so that the
    /// drop after the kept ones shows.
    pub difference_spectrum: Vec<f64>,
    /// Negentropy (log-cosh contrast) of each independent component on the images.
    pub negentropy: Vec<f64>,
    /// Jacobi sweeps until no rotation improved the contrast.
    pub sweeps: usize,
}

/// The names of `components` components: `exposure`, then `ic0`, `ic1`, ….
pub fn component_names(components: usize) -> Vec<String> {
    (0..components)
        .map(|c| {
            if c == 0 {
                EXPOSURE.to_string()
            } else {
                format!("ic{}", c - 1)
            }
        })
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// `v` minus its own mean (the exposure taken out).
fn mean_free(v: &[f64]) -> Vec<f64> {
    let m = mean(v);
    v.iter().map(|x| x - m).collect()
}

/// Standard deviation, in pixels, of the Gaussian low-pass the images get before the
/// ICA (the rows read the raw image through its adjoint). Every component is a sum of
/// training differences, so without it each row carries those images' pixel noise and
/// the training images project tighter than fresh ones (a symbol's sd 0.039 on the
/// training images against 0.06 on fresh ones), which made 5-sd boxes miss; a plate's
/// jitter (at most 3 px) is smoothed at the same scale. On the plates data, with KDE
/// symbols, 4 px gives the lowest recall 0.998 on 10,000 fresh images (2 px: 0.988;
/// no low-pass: 0.87 with Gaussian symbols).
pub const BLUR_SD: f64 = 4.0;

/// One pass of a Gaussian low-pass along one axis of a `width × height` image, weights
/// renormalised at the borders; with `transpose` the adjoint map (for rows).
fn blur_axis(
    v: &[f64],
    width: usize,
    height: usize,
    sd: f64,
    along_x: bool,
    transpose: bool,
) -> Vec<f64> {
    let r = (3.0 * sd).ceil() as i64;
    let k: Vec<f64> = (-r..=r)
        .map(|i| (-((i * i) as f64) / (2.0 * sd * sd)).exp())
        .collect();
    let len = if along_x { width } else { height } as i64;
    let norm: Vec<f64> = (0..len)
        .map(|p| {
            (-r..=r)
                .filter(|o| (0..len).contains(&(p + o)))
                .map(|o| k[(o + r) as usize])
                .sum()
        })
        .collect();
    let mut out = vec![0.0; v.len()];
    for y in 0..height {
        for x in 0..width {
            let p = if along_x { x } else { y } as i64;
            let mut acc = 0.0;
            for o in -r..=r {
                let q = p + o;
                if !(0..len).contains(&q) {
                    continue;
                }
                let (qx, qy) = if along_x {
                    (q as usize, y)
                } else {
                    (x, q as usize)
                };
                let w = k[(o + r) as usize]
                    / if transpose {
                        norm[q as usize]
                    } else {
                        norm[p as usize]
                    };
                acc += w * v[qy * width + qx];
            }
            out[y * width + x] = acc;
        }
    }
    out
}

fn blur(v: &[f64], width: usize, height: usize, sd: f64, transpose: bool) -> Vec<f64> {
    if sd <= 0.0 {
        return v.to_vec();
    }
    let a = blur_axis(v, width, height, sd, true, transpose);
    blur_axis(&a, width, height, sd, false, transpose)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Negentropy approximation of a sample, standardised first: (E[log cosh ŷ] − γ)².
fn negentropy(y: &[f64]) -> f64 {
    let m = mean(y);
    let sd = (y.iter().map(|v| (v - m).powi(2)).sum::<f64>() / y.len().max(1) as f64).sqrt();
    if sd.is_nan() || sd <= 0.0 {
        return 0.0;
    }
    // log cosh t = |t| + ln(1 + e^{−2|t|}) − ln 2, without overflow for large |t|.
    let e = y
        .iter()
        .map(|v| {
            let t = ((v - m) / sd).abs();
            t + (-2.0 * t).exp().ln_1p() - std::f64::consts::LN_2
        })
        .sum::<f64>()
        / y.len() as f64;
    (e - GAUSS_LOGCOSH).powi(2)
}

fn rotate(a: &[f64], b: &[f64], theta: f64) -> (Vec<f64>, Vec<f64>) {
    let (c, s) = (theta.cos(), theta.sin());
    let ra = a.iter().zip(b).map(|(p, q)| c * p + s * q).collect();
    let rb = a.iter().zip(b).map(|(p, q)| -s * p + c * q).collect();
    (ra, rb)
}

/// The best angle of a plane rotation of `(a, b)`: a coarse grid over a quarter turn,
/// then a finer one around its best point. Returns (angle, contrast gain).
fn best_rotation(a: &[f64], b: &[f64]) -> (f64, f64) {
    let base = negentropy(a) + negentropy(b);
    let score = |t: f64| {
        let (ra, rb) = rotate(a, b, t);
        negentropy(&ra) + negentropy(&rb)
    };
    let step = std::f64::consts::FRAC_PI_2 / ANGLE_STEPS as f64;
    let mut best = (0.0, base);
    for k in 1..ANGLE_STEPS {
        let t = k as f64 * step;
        let v = score(t);
        if v > best.1 {
            best = (t, v);
        }
    }
    let centre = best.0;
    for k in -10i32..=10 {
        let t = centre + f64::from(k) * step / 10.0;
        if t == 0.0 {
            continue;
        }
        let v = score(t);
        if v > best.1 {
            best = (t, v);
        }
    }
    (best.0, best.1 - base)
}

/// Fits `components` components to `images` (distinct training images, each
/// `width · height` grey levels) with the whitening taken from `differences` (post −
/// pre of the transitions, same length). Deterministic.
pub fn fit(
    images: &[Vec<f64>],
    differences: &[Vec<f64>],
    width: usize,
    height: usize,
    components: usize,
) -> Result<(Projection, IcaFit), LearnError> {
    let d = width.checked_mul(height).unwrap_or(0);
    if d == 0 || d > crate::skills::projection::MAX_PIXELS {
        return Err(LearnError::Input(format!(
            "images of {width} x {height} pixels"
        )));
    }
    if images.is_empty() || differences.is_empty() {
        return Err(LearnError::Input("no images to reduce".into()));
    }
    for (i, v) in images.iter().chain(differences).enumerate() {
        if v.len() != d {
            return Err(LearnError::Input(format!(
                "image {i} has {} values, expected {d}",
                v.len()
            )));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(LearnError::Input(format!(
                "image {i}: a value is not finite"
            )));
        }
    }
    let ics = components.saturating_sub(1);
    if components == 0 || ics > differences.len().min(images.len()) {
        return Err(LearnError::Input(format!(
            "{components} components asked of {} images and {} differences",
            images.len(),
            differences.len()
        )));
    }
    let n = images.len();
    let raw_mean: Vec<f64> = (0..d)
        .map(|j| images.iter().map(|im| im[j]).sum::<f64>() / n as f64)
        .collect();
    let sd = BLUR_SD;
    let free: Vec<Vec<f64>> = images
        .iter()
        .map(|im| blur(&mean_free(im), width, height, sd, false))
        .collect();
    let free_mean: Vec<f64> = (0..d)
        .map(|j| free.iter().map(|im| im[j]).sum::<f64>() / n as f64)
        .collect();
    let stride = differences.len().div_ceil(MAX_DIFFERENCES).max(1);
    let diffs: Vec<Vec<f64>> = differences
        .iter()
        .step_by(stride)
        .map(|v| blur(&mean_free(v), width, height, sd, false))
        .collect();
    let m = diffs.len();

    // Whitening from the differences' second moments, through their m × m Gram matrix:
    // eigenvector u with eigenvalue λ gives the pixel direction Dᵀu / √λ, along which
    // the differences have mean square λ / m.
    let gram = DMatrix::from_fn(m, m, |i, j| dot(&diffs[i], &diffs[j]));
    let eig = SymmetricEigen::new(gram);
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let spectrum: Vec<f64> = order
        .iter()
        .take(ics + 1)
        .map(|&k| eig.eigenvalues[k].max(0.0))
        .collect();
    let top = spectrum.first().copied().unwrap_or(0.0);
    let mut white: Vec<Vec<f64>> = Vec::with_capacity(ics);
    for &k in order.iter().take(ics) {
        let lambda = eig.eigenvalues[k];
        if !lambda.is_finite() || lambda <= 1e-9 * top {
            return Err(LearnError::Input(format!(
                "the transitions' differences span only {} directions; {ics} independent \
                 components were asked",
                white.len()
            )));
        }
        let mut v = vec![0.0; d];
        for (r, diff) in diffs.iter().enumerate() {
            let u = eig.eigenvectors[(r, k)];
            for (vj, dj) in v.iter_mut().zip(diff) {
                *vj += u * dj;
            }
        }
        let f = 1.0 / (lambda.sqrt() * (lambda / m as f64).sqrt());
        v.iter_mut().for_each(|x| *x *= f);
        white.push(v);
    }

    // The images in the whitened coordinates, then Jacobi sweeps.
    let centred: Vec<Vec<f64>> = free
        .iter()
        .map(|im| im.iter().zip(&free_mean).map(|(x, mu)| x - mu).collect())
        .collect();
    let mut y: Vec<Vec<f64>> = white
        .iter()
        .map(|w| centred.iter().map(|im| dot(w, im)).collect())
        .collect();
    let mut rot = DMatrix::<f64>::identity(ics, ics);
    let mut sweeps = 0;
    while sweeps < MAX_SWEEPS {
        sweeps += 1;
        let mut improved = false;
        for a in 0..ics {
            for b in a + 1..ics {
                let (t, gain) = best_rotation(&y[a], &y[b]);
                if gain > 1e-12 {
                    improved = true;
                    let (ra, rb) = rotate(&y[a], &y[b], t);
                    y[a] = ra;
                    y[b] = rb;
                    let (c, s) = (t.cos(), t.sin());
                    for j in 0..ics {
                        let (p, q) = (rot[(a, j)], rot[(b, j)]);
                        rot[(a, j)] = c * p + s * q;
                        rot[(b, j)] = -s * p + c * q;
                    }
                }
            }
        }
        if !improved {
            break;
        }
    }

    // Pixel rows of the components, made orthogonal to the constant image (so that they
    // read the mean-free image from the raw one), ordered by the share of the
    // differences they carry, each signed so that its largest weight is positive.
    let mut ic_rows: Vec<(f64, Vec<f64>)> = (0..ics)
        .map(|c| {
            let mut row = vec![0.0; d];
            for (a, w) in white.iter().enumerate() {
                let r = rot[(c, a)];
                for (x, wj) in row.iter_mut().zip(w) {
                    *x += r * wj;
                }
            }
            let mut row = blur(&row, width, height, sd, true);
            let rm = mean(&row);
            row.iter_mut().for_each(|x| *x -= rm);
            let energy: f64 = (0..ics)
                .map(|a| rot[(c, a)].powi(2) * eig.eigenvalues[order[a]])
                .sum();
            let peak = row
                .iter()
                .copied()
                .max_by(|p, q| p.abs().total_cmp(&q.abs()))
                .unwrap_or(0.0);
            if peak < 0.0 {
                row.iter_mut().for_each(|x| *x = -*x);
            }
            (energy, row)
        })
        .collect();
    ic_rows.sort_by(|p, q| q.0.total_cmp(&p.0));
    let mut rows = vec![vec![1.0 / d as f64; d]];
    rows.extend(ic_rows.into_iter().map(|(_, r)| r));
    let mut p = Projection {
        width,
        height,
        mean: raw_mean,
        rows,
        scale: vec![1.0; components],
    };
    let values: Vec<Vec<f64>> = images
        .iter()
        .map(|im| p.project(im))
        .collect::<Result<_, _>>()?;
    for c in 0..components {
        let col: Vec<f64> = values.iter().map(|v| v[c]).collect();
        let mu = mean(&col);
        let sd = (col.iter().map(|v| (v - mu).powi(2)).sum::<f64>() / n as f64).sqrt();
        p.scale[c] = if sd > 1e-12 { sd } else { 1.0 };
    }
    let negentropy = (1..components)
        .map(|c| negentropy(&values.iter().map(|v| v[c]).collect::<Vec<_>>()))
        .collect();
    Ok((
        p,
        IcaFit {
            images: n,
            differences: m,
            difference_spectrum: spectrum,
            negentropy,
            sweeps,
        },
    ))
}

/// Reduces transitions whose states are images (`width · height` grey levels each) to
/// transitions over `components` components ([`component_names`]), fitted on the
/// distinct pre- and post-images and the rows' differences; returns them with the
/// projection and what the fit found.
pub fn reduce(
    data: &Transitions,
    width: usize,
    height: usize,
    components: usize,
) -> Result<(Transitions, Projection, IcaFit), LearnError> {
    let mut seen: HashMap<Vec<u64>, ()> = HashMap::new();
    let mut images: Vec<Vec<f64>> = Vec::new();
    for r in &data.rows {
        for x in [&r.pre, &r.post] {
            let key: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
            if seen.insert(key, ()).is_none() {
                images.push(x.clone());
            }
        }
    }
    let differences: Vec<Vec<f64>> = data
        .rows
        .iter()
        .map(|r| r.post.iter().zip(&r.pre).map(|(a, b)| a - b).collect())
        .collect();
    let (p, fit) = fit(&images, &differences, width, height, components)?;
    let mut rows = Vec::with_capacity(data.rows.len());
    for r in &data.rows {
        rows.push(Row {
            pre: p.project(&r.pre)?,
            skill: r.skill,
            post: p.project(&r.post)?,
            executable: r.executable.clone(),
        });
    }
    Ok((
        Transitions {
            state_variables: component_names(components),
            skills: data.skills.clone(),
            rows,
        },
        p,
        fit,
    ))
}
