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
//!   the whitened space is found on the differences too, in two steps (`rotation`).
//!   First, Jacobi sweeps of plane rotations (over a fine angle grid) make the
//!   differences sparse (Σ z⁴): each difference lies in one object's subspace, so the
//!   sparse rotation gives each object components of its own. Negentropy on the
//!   images, used before, is a weak contrast here (0.001–0.003 on 105 images) and on
//!   other seeds' plates data it mixed the two plates or lined a plate's move up with
//!   one component. Second, the components are grouped by the skills that move them
//!   together (a t-test per skill and component at the mask tolerance's `k`), and
//!   inside each group, in units of the group's noise (its covariance where no skill
//!   of the group ran), the skills' mean moves are spread over the group's components
//!   (`spread`), so that every move changes every component of its object by a clear
//!   margin and the effect masks keep the object one factor. The sweeps are
//!   deterministic (no seed); linfa's FastICA cannot be used: it always whitens the
//!   data it is fitted on.
//! * The training images are read through fits that did not see them (`held_out`):
//!   every component is a sum of training differences, so an image read by the fit it
//!   took part in reads tighter and shifted, and symbols drawn from such readings are
//!   too narrow for fresh images.
//!
//! What the differences span is reported ([`IcaFit::difference_spectrum`]): on the
//! plates data four directions (two per plate: three regions) carry the moves and the
//! fifth is an order of magnitude weaker and is the plates' jitter within a region.
//! So of the paper's five components, four carry the plates and one is the exposure.

use super::{LearnError, Row, Transitions};
use crate::skills::Projection;
use hashbrown::HashMap;
use nalgebra::{DMatrix, SymmetricEigen};
use rayon::prelude::*;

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
    /// Jacobi sweeps until no rotation improved the contrast (both steps, every group).
    pub sweeps: usize,
    /// The groups of independent components (indices among `ic0`, `ic1`, …) that some
    /// skill moves together: on the plates, one per plate.
    pub groups: Vec<Vec<usize>>,
    /// Folds whose fit read the held-out images ([`HELD_OUT_FOLDS`] unless the data
    /// were too few).
    pub held_out_folds: usize,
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
/// training differences, so without it each row carries those images' pixel noise; a
/// plate's jitter (at most 3 px) is smoothed at the same scale. A fixed choice (not
/// yet taken from the data): the held-out readings and the boxes from all readings
/// make the symbols hold fresh images whatever the blur leaves of the noise.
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
    let len = if along_x { width } else { height };
    let taps = blur_taps(len, sd, transpose);
    let mut out = vec![0.0; v.len()];
    for y in 0..height {
        for x in 0..width {
            let p = if along_x { x } else { y };
            let (first, weights) = &taps[p];
            let mut acc = 0.0;
            for (i, w) in weights.iter().enumerate() {
                let q = first + i;
                let at = if along_x {
                    y * width + q
                } else {
                    q * width + x
                };
                acc += w * v[at];
            }
            out[y * width + x] = acc;
        }
    }
    out
}

/// Per position along an axis of `len` pixels, the first position it reads and the
/// weights of the Gaussian taps from there (radius 3 sd, cut at the borders), each
/// divided by the norm of the output position's taps, or with `transpose` of the
/// input position's (the adjoint of the renormalised blur).
fn blur_taps(len: usize, sd: f64, transpose: bool) -> Vec<(usize, Vec<f64>)> {
    let r = (3.0 * sd).ceil() as i64;
    let k: Vec<f64> = (-r..=r)
        .map(|i| (-((i * i) as f64) / (2.0 * sd * sd)).exp())
        .collect();
    let len = len as i64;
    let window = |p: i64| (p - r).max(0)..(p + r + 1).min(len);
    let norm: Vec<f64> = (0..len)
        .map(|p| window(p).map(|q| k[(q - p + r) as usize]).sum())
        .collect();
    (0..len)
        .map(|p| {
            let weights = window(p)
                .map(|q| {
                    let d = if transpose {
                        norm[q as usize]
                    } else {
                        norm[p as usize]
                    };
                    k[(q - p + r) as usize] / d
                })
                .collect();
            (window(p).start as usize, weights)
        })
        .collect()
}

fn blur(v: &[f64], width: usize, height: usize, sd: f64, transpose: bool) -> Vec<f64> {
    if sd <= 0.0 {
        return v.to_vec();
    }
    let a = blur_axis(v, width, height, sd, true, transpose);
    blur_axis(&a, width, height, sd, false, transpose)
}

/// The dot product, summed in [`LANES`] interleaved partial sums (a fixed order, so
/// the same on every machine) that the compiler can keep in vector registers.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let (ca, cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..LANES {
            acc[l] += x[l] * y[l];
        }
    }
    acc.iter().sum::<f64>() + tail
}

/// Partial sums of [`dot`].
const LANES: usize = 8;

/// The Gram matrix of `rows` (their pairwise dot products), each pair computed once,
/// rows in parallel.
fn gram(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let m = rows.len();
    let upper: Vec<Vec<f64>> = (0..m)
        .into_par_iter()
        .map(|i| (i..m).map(|j| dot(&rows[i], &rows[j])).collect())
        .collect();
    DMatrix::from_fn(m, m, |i, j| {
        let (a, b) = if i <= j { (i, j) } else { (j, i) };
        upper[a][b - a]
    })
}

/// The transitions' differences as the whitening reads them: at most
/// [`MAX_DIFFERENCES`] (every stride-th), each mean-free and blurred, with their
/// skills and their Gram matrix. Computed once for the full fit; a held-out fold's
/// differences are some of these, so it takes them and its Gram matrix's entries
/// from here ([`Differences::only`]) instead of blurring and multiplying again.
struct Differences {
    all: std::sync::Arc<Blurred>,
    /// Which of `all` this set holds, in order.
    picked: Vec<usize>,
}

/// Every kept difference, blurred, with its transition, its skill and the Gram matrix.
struct Blurred {
    differences: Vec<Vec<f64>>,
    /// The transition (row of the data) of each difference.
    rows: Vec<usize>,
    skills: Vec<usize>,
    gram: DMatrix<f64>,
}

impl Differences {
    /// Every stride-th of `differences` (skill `skills[t]` for difference t), blurred.
    fn new(differences: &[Vec<f64>], skills: &[usize], size: (usize, usize)) -> Differences {
        let (width, height) = size;
        let stride = differences.len().div_ceil(MAX_DIFFERENCES).max(1);
        let rows: Vec<usize> = (0..differences.len()).step_by(stride).collect();
        let blurred: Vec<Vec<f64>> = rows
            .par_iter()
            .map(|&t| blur(&mean_free(&differences[t]), width, height, BLUR_SD, false))
            .collect();
        Differences {
            picked: (0..rows.len()).collect(),
            all: std::sync::Arc::new(Blurred {
                gram: gram(&blurred),
                skills: rows.iter().map(|&t| skills[t]).collect(),
                differences: blurred,
                rows,
            }),
        }
    }

    /// Those of the differences whose transitions `keep` accepts.
    fn only(&self, keep: impl Fn(usize) -> bool) -> Differences {
        Differences {
            all: self.all.clone(),
            picked: self
                .picked
                .iter()
                .copied()
                .filter(|&i| keep(self.all.rows[i]))
                .collect(),
        }
    }

    fn len(&self) -> usize {
        self.picked.len()
    }

    /// The blurred differences, in order.
    fn iter(&self) -> impl Iterator<Item = &Vec<f64>> {
        self.picked.iter().map(|&i| &self.all.differences[i])
    }

    /// Their skills, in order.
    fn skills(&self) -> Vec<usize> {
        self.picked.iter().map(|&i| self.all.skills[i]).collect()
    }

    /// Their Gram matrix.
    fn gram(&self) -> DMatrix<f64> {
        let p = &self.picked;
        DMatrix::from_fn(p.len(), p.len(), |a, b| self.all.gram[(p[a], p[b])])
    }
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

/// The best angle of a plane rotation of `(a, b)` for the pair contrast `score` (to be
/// maximised): a coarse grid over a quarter turn, then a finer one around its best
/// point. Returns (angle, contrast gain).
fn best_rotation(a: &[f64], b: &[f64], score: &dyn Fn(&[f64], &[f64]) -> f64) -> (f64, f64) {
    let base = score(a, b);
    let at = |t: f64| {
        let (ra, rb) = rotate(a, b, t);
        score(&ra, &rb)
    };
    let step = std::f64::consts::FRAC_PI_2 / ANGLE_STEPS as f64;
    let mut best = (0.0, base);
    for k in 1..ANGLE_STEPS {
        let t = k as f64 * step;
        let v = at(t);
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
        let v = at(t);
        if v > best.1 {
            best = (t, v);
        }
    }
    (best.0, best.1 - base)
}

/// Sparsity of a pair of whitened difference components: Σ z⁴ over the differences.
/// A transition moves one object, so each difference lies in one object's subspace
/// (orthogonal to the others' after whitening); a rotation mixing two objects'
/// subspaces spreads every difference over more components and lowers the sum.
fn sparsity(a: &[f64], b: &[f64]) -> f64 {
    a.iter().chain(b).map(|v| v.powi(4)).sum()
}

/// How evenly the mean moves of a group's skills spread over two of its components:
/// Σ_k n_k (ln(a_k² / e_k) + ln(b_k² / e_k)), `e_k` the move's squared length in the
/// group (`weights` holds n_k and e_k per skill). A move along one component alone
/// gives −∞ (floored at 1e-12 of its length), so the optimum keeps every move off
/// every axis: each move changes every component of its object by a clear margin.
fn spread(a: &[f64], b: &[f64], weights: &[(f64, f64)]) -> f64 {
    a.iter()
        .zip(b)
        .zip(weights)
        .map(|((x, y), &(n, e))| {
            let share = |v: f64| (v * v / e).max(1e-12).ln();
            n * (share(*x) + share(*y))
        })
        .sum()
}

/// Jacobi sweeps of plane rotations over the pairs of `pairs`, each maximising
/// `contrast` on the rows of `y` (component × sample); every accepted rotation is
/// applied to `y`, to the rows of `also` and to `rot`. Returns the sweeps made.
fn jacobi(
    y: &mut [Vec<f64>],
    also: &mut [Vec<f64>],
    rot: &mut DMatrix<f64>,
    pairs: &[(usize, usize)],
    contrast: &dyn Fn(&[f64], &[f64]) -> f64,
) -> usize {
    let n = rot.ncols();
    let mut sweeps = 0;
    while sweeps < MAX_SWEEPS {
        sweeps += 1;
        let mut improved = false;
        for &(a, b) in pairs {
            let (t, gain) = best_rotation(&y[a], &y[b], contrast);
            if gain <= 1e-12 * contrast(&y[a], &y[b]).abs().max(1e-300) {
                continue;
            }
            improved = true;
            for rows in [&mut *y, &mut *also] {
                if rows.is_empty() {
                    continue;
                }
                let (ra, rb) = rotate(&rows[a], &rows[b], t);
                rows[a] = ra;
                rows[b] = rb;
            }
            let (c, s) = (t.cos(), t.sin());
            for j in 0..n {
                let (p, q) = (rot[(a, j)], rot[(b, j)]);
                rot[(a, j)] = c * p + s * q;
                rot[(b, j)] = -s * p + c * q;
            }
        }
        if !improved {
            break;
        }
    }
    sweeps
}

/// Per skill (of the differences' `skills`) with at least [`MIN_GROUP_ROWS`] rows: its
/// row count and its mean per component of `z` (component × difference), with whether
/// that mean is significant: above `k` standard errors of the skill's own spread (a
/// t-test per skill and component, so that a region where the objects' images are
/// noisier does not make noise look like a move).
struct SkillMeans {
    /// Per tested skill: the differences (indices) of its rows.
    members: Vec<Vec<usize>>,
    rows: Vec<f64>,
    /// `mean[c][k]`: component c, skill k.
    mean: Vec<Vec<f64>>,
    moved: Vec<Vec<bool>>,
}

/// Fewer rows than this give no standard error worth testing against.
pub const MIN_GROUP_ROWS: usize = 3;

fn skill_means(z: &[Vec<f64>], skills: &[usize], k: f64) -> SkillMeans {
    let n_skills = skills.iter().copied().max().map_or(0, |m| m + 1);
    let members: Vec<Vec<usize>> = (0..n_skills)
        .map(|a| (0..skills.len()).filter(|&t| skills[t] == a).collect())
        .filter(|m: &Vec<usize>| m.len() >= MIN_GROUP_ROWS)
        .collect();
    let mut out = SkillMeans {
        rows: members.iter().map(|m| m.len() as f64).collect(),
        members: Vec::new(),
        mean: Vec::with_capacity(z.len()),
        moved: Vec::with_capacity(z.len()),
    };
    for zc in z {
        let (mut means, mut moved) = (Vec::new(), Vec::new());
        for m in &members {
            let n = m.len() as f64;
            let mu = m.iter().map(|&t| zc[t]).sum::<f64>() / n;
            let var = m.iter().map(|&t| (zc[t] - mu).powi(2)).sum::<f64>() / (n - 1.0);
            means.push(mu);
            moved.push(mu.abs() > k * (var / n).sqrt());
        }
        out.mean.push(means);
        out.moved.push(moved);
    }
    out.members = members;
    out
}

/// The inverse Cholesky factor of the noise covariance of group `g`'s components: their
/// second moments over the differences of the tested skills that move none of them
/// (there the group's object stayed, so its components show only noise and jitter).
/// `None` with fewer such differences than components, or a singular covariance.
fn noise_unwhitening(z: &[Vec<f64>], means: &SkillMeans, g: &[usize]) -> Option<DMatrix<f64>> {
    let quiet: Vec<usize> = (0..means.rows.len())
        .filter(|&s| g.iter().all(|&c| !means.moved[c][s]))
        .flat_map(|s| means.members[s].iter().copied())
        .collect();
    if quiet.len() <= g.len() {
        return None;
    }
    let n = quiet.len() as f64;
    let cov = DMatrix::from_fn(g.len(), g.len(), |i, j| {
        quiet.iter().map(|&t| z[g[i]][t] * z[g[j]][t]).sum::<f64>() / n
    });
    let l = cov.cholesky()?.l();
    l.try_inverse()
}

/// Replaces rows `g` of `rows` by `m` times them (row i of the result: Σ_j m_ij row g_j).
fn map_rows(rows: &mut [Vec<f64>], g: &[usize], m: &DMatrix<f64>) {
    if rows.is_empty() {
        return;
    }
    let old: Vec<Vec<f64>> = g.iter().map(|&c| rows[c].clone()).collect();
    for (i, &c) in g.iter().enumerate() {
        rows[c] = (0..old[0].len())
            .map(|t| (0..g.len()).map(|j| m[(i, j)] * old[j][t]).sum())
            .collect();
    }
}

/// The groups of components that some skill moves together (union–find over the
/// components each skill's mean moves significantly), each listed ascending; a
/// component no skill moves is a group of its own.
fn groups(means: &SkillMeans, components: usize) -> Vec<Vec<usize>> {
    let mut parent: Vec<usize> = (0..components).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for k in 0..means.rows.len() {
        let moved: Vec<usize> = (0..components).filter(|&c| means.moved[c][k]).collect();
        for w in moved.windows(2) {
            let (a, b) = (root(&mut parent, w[0]), root(&mut parent, w[1]));
            parent[a.max(b)] = a.min(b);
        }
    }
    let mut out: Vec<Vec<usize>> = Vec::new();
    for c in 0..components {
        let r = root(&mut parent, c);
        match out.iter_mut().find(|g| g[0] == r) {
            Some(g) => g.push(c),
            None => out.push(vec![c]),
        }
    }
    out
}

/// The differences' whitening: `ics` pixel directions along which the (blurred,
/// mean-free) differences have unit mean square and no correlation, with the
/// largest eigenvalues of their second moments (one more than kept) and the kept ones.
struct Whitening {
    white: Vec<Vec<f64>>,
    spectrum: Vec<f64>,
    kept: Vec<f64>,
}

/// Whitening from the differences' second moments, through their m × m Gram matrix:
/// eigenvector u with eigenvalue λ gives the pixel direction Dᵀu / √λ, along which the
/// differences have mean square λ / m.
fn whiten(diffs: &Differences, d: usize, ics: usize) -> Result<Whitening, LearnError> {
    let m = diffs.len();
    let eig = SymmetricEigen::new(diffs.gram());
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let spectrum: Vec<f64> = order
        .iter()
        .take(ics + 1)
        .map(|&k| eig.eigenvalues[k].max(0.0))
        .collect();
    let top = spectrum.first().copied().unwrap_or(0.0);
    let mut white: Vec<Vec<f64>> = Vec::with_capacity(ics);
    let mut kept = Vec::with_capacity(ics);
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
        kept.push(lambda);
    }
    Ok(Whitening {
        white,
        spectrum,
        kept,
    })
}

/// The map of the whitened space (rows: components over whitened coordinates; a
/// rotation composed with a noise whitening inside each group),
/// the groups of components some skill moves together, and the sweeps made.
struct Rotation {
    rot: DMatrix<f64>,
    groups: Vec<Vec<usize>>,
    sweeps: usize,
}

/// Rotates the whitened differences `z` (component × difference; `skills` the skill of
/// each difference) in two steps. First, over all pairs, towards sparse differences
/// ([`sparsity`]): each object's subspace onto components of its own. Then the
/// components are grouped by the skills that move them together ([`groups`], a t-test
/// at `k` standard errors, the mask tolerance's multiple), and inside each group,
/// mapped to units of the group's noise ([`noise_unwhitening`]; the map is not a
/// rotation, so the rows returned are only a basis of each object's subspace), the
/// skills' mean moves are spread over the group's components ([`spread`]): the first
/// step lines one move of each object up with one component, which the other
/// components of its object then barely see (on the plates, a plate's component moved
/// by 1 of the mask tolerance when that plate went from dirty to clean), and the
/// effect masks would split the object into factors.
fn rotation(z: &[Vec<f64>], skills: &[usize], k: f64) -> Rotation {
    let ics = z.len();
    let mut y = z.to_vec();
    let mut rot = DMatrix::<f64>::identity(ics, ics);
    let all: Vec<(usize, usize)> = (0..ics)
        .flat_map(|a| (a + 1..ics).map(move |b| (a, b)))
        .collect();
    let mut sweeps = jacobi(&mut y, &mut [], &mut rot, &all, &sparsity);
    let means = skill_means(&y, skills, k);
    let groups = groups(&means, ics);
    let mut mu = means.mean.clone();
    for g in &groups {
        // Each skill whose mean moves this group, weighted by its rows.
        let movers: Vec<usize> = (0..means.rows.len())
            .filter(|&s| g.iter().any(|&c| means.moved[c][s]))
            .collect();
        if g.len() < 2 || movers.is_empty() {
            continue;
        }
        // In units of the group's noise, so that spreading a move over the components
        // spreads its signal-to-noise ratio (the mask tests |Δ| against the noise).
        if let Some(m) = noise_unwhitening(&y, &means, g) {
            let mut rows: Vec<Vec<f64>> = (0..ics)
                .map(|c| (0..ics).map(|j| rot[(c, j)]).collect())
                .collect();
            map_rows(&mut rows, g, &m);
            map_rows(&mut mu, g, &m);
            map_rows(&mut y, g, &m);
            for (c, row) in rows.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    rot[(c, j)] = *v;
                }
            }
        }
        // The move's squared length in the group is constant under rotations inside it.
        let weights: Vec<(f64, f64)> = movers
            .iter()
            .map(|&s| (means.rows[s], g.iter().map(|&c| mu[c][s].powi(2)).sum()))
            .collect();
        let mut sub: Vec<Vec<f64>> = (0..ics)
            .map(|c| movers.iter().map(|&s| mu[c][s]).collect())
            .collect();
        let pairs: Vec<(usize, usize)> = g
            .iter()
            .enumerate()
            .flat_map(|(i, &a)| g[i + 1..].iter().map(move |&b| (a, b)))
            .collect();
        let score = |a: &[f64], b: &[f64]| spread(a, b, &weights);
        sweeps += jacobi(&mut sub, &mut mu, &mut rot, &pairs, &score);
    }
    Rotation {
        rot,
        groups,
        sweeps,
    }
}

/// Checks the inputs of [`fit`]; returns the number of pixels.
fn check_inputs(
    images: &[Vec<f64>],
    differences: &[Vec<f64>],
    skills: &[usize],
    width: usize,
    height: usize,
    components: usize,
) -> Result<usize, LearnError> {
    let d = width.checked_mul(height).unwrap_or(0);
    if d == 0 || d > crate::skills::projection::MAX_PIXELS {
        return Err(LearnError::Input(format!(
            "images of {width} x {height} pixels"
        )));
    }
    if images.is_empty() || differences.is_empty() {
        return Err(LearnError::Input("no images to reduce".into()));
    }
    if skills.len() != differences.len() {
        return Err(LearnError::Input(format!(
            "{} skills for {} differences",
            skills.len(),
            differences.len()
        )));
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
    Ok(d)
}

/// Fits `components` components to `images` (distinct training images, each
/// `width · height` grey levels) with the whitening taken from `differences` (post −
/// pre of the transitions, same length; `skills[t]` the skill of difference t), and
/// components grouped by a t-test at `k` standard errors (`rotation`).
/// Deterministic.
pub fn fit(
    images: &[Vec<f64>],
    differences: &[Vec<f64>],
    skills: &[usize],
    size: (usize, usize),
    components: usize,
    k: f64,
) -> Result<(Projection, IcaFit), LearnError> {
    check_inputs(images, differences, skills, size.0, size.1, components)?;
    let diffs = Differences::new(differences, skills, size);
    fit_prepared(images, &diffs, size, components, k)
}

/// [`fit`] on differences already blurred, of inputs already checked.
fn fit_prepared(
    images: &[Vec<f64>],
    diffs: &Differences,
    size: (usize, usize),
    components: usize,
    k: f64,
) -> Result<(Projection, IcaFit), LearnError> {
    let (width, height) = size;
    let d = width * height;
    let ics = components - 1;
    if images.is_empty() || diffs.len() == 0 || ics > diffs.len().min(images.len()) {
        return Err(LearnError::Input(format!(
            "{components} components asked of {} images and {} differences",
            images.len(),
            diffs.len()
        )));
    }
    let n = images.len();
    let raw_mean: Vec<f64> = (0..d)
        .map(|j| images.iter().map(|im| im[j]).sum::<f64>() / n as f64)
        .collect();
    let diff_skills = diffs.skills();
    let m = diffs.len();
    let w = whiten(diffs, d, ics)?;
    let z: Vec<Vec<f64>> = w
        .white
        .iter()
        .map(|wv| diffs.iter().map(|df| dot(wv, df)).collect())
        .collect();
    let r = rotation(&z, &diff_skills, k);
    let ic_rows = component_rows(&w, &r.rot, ics, size);
    let groups = groups_in_row_order(&r.groups, &ic_rows);
    let mut rows = vec![vec![1.0 / d as f64; d]];
    rows.extend(ic_rows.into_iter().map(|(_, _, r)| r));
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
            difference_spectrum: w.spectrum,
            negentropy,
            sweeps: r.sweeps,
            groups,
            held_out_folds: 0,
        },
    ))
}

/// Pixel rows of the `ics` components of rotation `rot` over whitening `w`, made
/// orthogonal to the constant image (so that they read the mean-free image from the
/// raw one), ordered by the share of the differences they carry, each signed so that
/// its largest weight is positive; with each row its share and its component.
fn component_rows(
    w: &Whitening,
    rot: &DMatrix<f64>,
    ics: usize,
    size: (usize, usize),
) -> Vec<(f64, usize, Vec<f64>)> {
    let (width, height) = size;
    let d = width * height;
    let mut ic_rows: Vec<(f64, usize, Vec<f64>)> = (0..ics)
        .map(|c| {
            let mut row = vec![0.0; d];
            for (a, wv) in w.white.iter().enumerate() {
                let r = rot[(c, a)];
                for (x, wj) in row.iter_mut().zip(wv) {
                    *x += r * wj;
                }
            }
            let mut row = blur(&row, width, height, BLUR_SD, true);
            let rm = mean(&row);
            row.iter_mut().for_each(|x| *x -= rm);
            let energy: f64 = (0..ics).map(|a| rot[(c, a)].powi(2) * w.kept[a]).sum();
            let peak = row
                .iter()
                .copied()
                .max_by(|p, q| p.abs().total_cmp(&q.abs()))
                .unwrap_or(0.0);
            if peak < 0.0 {
                row.iter_mut().for_each(|x| *x = -*x);
            }
            (energy, c, row)
        })
        .collect();
    ic_rows.sort_by(|p, q| q.0.total_cmp(&p.0));
    ic_rows
}

/// The rotation's component `groups` renumbered to the order of `ic_rows`
/// ([`component_rows`]), each sorted and in sorted order.
fn groups_in_row_order(
    groups: &[Vec<usize>],
    ic_rows: &[(f64, usize, Vec<f64>)],
) -> Vec<Vec<usize>> {
    let mut position = vec![0; ic_rows.len()];
    for (i, (_, c, _)) in ic_rows.iter().enumerate() {
        position[*c] = i;
    }
    let mut groups: Vec<Vec<usize>> = groups
        .iter()
        .map(|g| {
            let mut v: Vec<usize> = g.iter().map(|&c| position[c]).collect();
            v.sort_unstable();
            v
        })
        .collect();
    groups.sort();
    groups
}

/// Folds of the held-out reading of the training images ([`reduce`]).
pub const HELD_OUT_FOLDS: usize = 5;

/// Each distinct image's components as a fresh image would read them: for each of
/// [`HELD_OUT_FOLDS`] contiguous chunks of rows, the components are fitted again on the
/// rows that share no image with the chunk, mapped affinely onto `full`'s (least
/// squares over that fit's own images, which both fits saw), and the chunk's images
/// are read through that fit. An image read by the projection it was fitted on reads
/// tighter and shifted, since every component is a sum of training differences that
/// hold the image's own noise and jitter (on the plates a symbol's sd was a third of
/// fresh images'); boxes drawn from held-out readings hold fresh images. An image no
/// fold could read (a fold too small to fit) keeps `full`'s reading. Returns the
/// readings and the folds that fitted.
fn held_out(
    images: &[Vec<f64>],
    rows: &[(usize, usize, usize)],
    full: &Projection,
    diffs: &Differences,
    components: usize,
    k: f64,
) -> Result<(Vec<Vec<f64>>, usize), LearnError> {
    // The folds are independent fits, run in parallel and merged in fold order (so the
    // result does not depend on the thread count).
    let folds: Vec<Option<HeldFold>> = (0..HELD_OUT_FOLDS)
        .into_par_iter()
        .map(|f| held_fold(images, rows, full, diffs, components, k, f))
        .collect::<Result<_, _>>()?;
    let mut values: Vec<Option<Vec<f64>>> = vec![None; images.len()];
    let mut fitted = 0;
    for fold in folds.into_iter().flatten() {
        fitted += 1;
        for (i, v) in fold.readings {
            if values[i].is_none() {
                values[i] = Some(v);
            }
        }
    }
    let mut out = Vec::with_capacity(images.len());
    for (i, v) in values.into_iter().enumerate() {
        out.push(match v {
            Some(v) => v,
            None => full.project(&images[i])?,
        });
    }
    Ok((out, fitted))
}

/// What one held-out fold read: (image, reading) for each image of its chunk.
struct HeldFold {
    readings: Vec<(usize, Vec<f64>)>,
}

/// Fold `f` of [`held_out`]; `None` when its rows are too few to fit.
fn held_fold(
    images: &[Vec<f64>],
    rows: &[(usize, usize, usize)],
    full: &Projection,
    diffs: &Differences,
    components: usize,
    k: f64,
    f: usize,
) -> Result<Option<HeldFold>, LearnError> {
    let n = rows.len();
    let chunk = &rows[f * n / HELD_OUT_FOLDS..(f + 1) * n / HELD_OUT_FOLDS];
    let mut held = vec![false; images.len()];
    for &(pre, _, post) in chunk {
        held[pre] = true;
        held[post] = true;
    }
    let trains = |&(pre, _, post): &(usize, usize, usize)| !held[pre] && !held[post];
    let mut seen = vec![false; images.len()];
    let mut own: Vec<usize> = Vec::new();
    for &(pre, _, post) in rows.iter().filter(|r| trains(r)) {
        for i in [pre, post] {
            if !seen[i] {
                seen[i] = true;
                own.push(i);
            }
        }
    }
    let own_images: Vec<Vec<f64>> = own.iter().map(|&i| images[i].clone()).collect();
    let size = (full.width, full.height);
    let Ok((pf, _)) = fit_prepared(
        &own_images,
        &diffs.only(|t| trains(&rows[t])),
        size,
        components,
        k,
    ) else {
        return Ok(None);
    };
    let Some(map) = affine_map(&pf, full, &own_images)? else {
        return Ok(None);
    };
    let mut readings = Vec::new();
    for (i, &h) in held.iter().enumerate() {
        if h {
            readings.push((i, apply_affine(&map, &pf.project(&images[i])?)));
        }
    }
    Ok(Some(HeldFold { readings }))
}

/// The affine map (rows: intercept, then one per component of `from`) taking `from`'s
/// readings of `images` to `to`'s by least squares; `None` when the readings do not
/// determine it.
fn affine_map(
    from: &Projection,
    to: &Projection,
    images: &[Vec<f64>],
) -> Result<Option<DMatrix<f64>>, LearnError> {
    let c = to.rows.len();
    let x: Vec<Vec<f64>> = images
        .iter()
        .map(|im| from.project(im))
        .collect::<Result<_, _>>()?;
    let y: Vec<Vec<f64>> = images
        .iter()
        .map(|im| to.project(im))
        .collect::<Result<_, _>>()?;
    let n = images.len();
    let cols = x.first().map_or(0, Vec::len) + 1;
    if n < cols {
        return Ok(None);
    }
    let xm = DMatrix::from_fn(n, cols, |i, j| if j == 0 { 1.0 } else { x[i][j - 1] });
    let ym = DMatrix::from_fn(n, c, |i, j| y[i][j]);
    Ok(xm.svd(true, true).solve(&ym, 1e-10).ok())
}

fn apply_affine(map: &DMatrix<f64>, x: &[f64]) -> Vec<f64> {
    (0..map.ncols())
        .map(|j| {
            map[(0, j)]
                + x.iter()
                    .enumerate()
                    .map(|(i, v)| v * map[(i + 1, j)])
                    .sum::<f64>()
        })
        .collect()
}

/// Reduces transitions whose states are images (`width · height` grey levels each) to
/// transitions over `components` components ([`component_names`]), fitted on the
/// distinct pre- and post-images and the rows' differences (components grouped by a
/// t-test at `k` standard errors, see [`fit`]); returns them with the projection and
/// what the fit found. The rows hold each image's held-out reading (`held_out`), so
/// that what the learner fits to them (noise, symbols, boxes) is what sensing a fresh
/// image through the projection gives.
pub fn reduce(
    data: &Transitions,
    width: usize,
    height: usize,
    components: usize,
    k: f64,
) -> Result<(Transitions, Projection, IcaFit), LearnError> {
    let mut seen: HashMap<Vec<u64>, usize> = HashMap::new();
    let mut images: Vec<Vec<f64>> = Vec::new();
    let mut index = |x: &Vec<f64>| -> usize {
        let key: Vec<u64> = x.iter().map(|v| v.to_bits()).collect();
        *seen.entry(key).or_insert_with(|| {
            images.push(x.clone());
            images.len() - 1
        })
    };
    let by_row: Vec<(usize, usize, usize)> = data
        .rows
        .iter()
        .map(|r| (index(&r.pre), r.skill, index(&r.post)))
        .collect();
    let differences: Vec<Vec<f64>> = data
        .rows
        .iter()
        .map(|r| r.post.iter().zip(&r.pre).map(|(a, b)| a - b).collect())
        .collect();
    let skills: Vec<usize> = data.rows.iter().map(|r| r.skill).collect();
    check_inputs(&images, &differences, &skills, width, height, components)?;
    let diffs = Differences::new(&differences, &skills, (width, height));
    drop(differences);
    let (p, mut fit) = fit_prepared(&images, &diffs, (width, height), components, k)?;
    let (values, folds) = held_out(&images, &by_row, &p, &diffs, components, k)?;
    fit.held_out_folds = folds;
    let rows = data
        .rows
        .iter()
        .zip(&by_row)
        .map(|(r, &(pre, _, post))| Row {
            pre: values[pre].clone(),
            skill: r.skill,
            post: values[post].clone(),
            executable: r.executable.clone(),
        })
        .collect();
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
