//! Step 4: symbols. One candidate per (partition, outcome, factor of the outcome's
//! mask): the post-states of the outcome's rows projected on the factor, with a
//! Gaussian or KDE density and its 5-sd grounding box. Candidates of one factor merge
//! when their data agree (two-sample Kolmogorov–Smirnov test from statrs in 1-D; similar
//! mean and sd per component in more dimensions), and also when their boxes still
//! overlap afterwards: the encoding's mutual exclusion assumes disjoint symbols of a
//! factor (the paper notes its examples never had overlapping unmerged symbols).

use super::partition::LearnedPartition;
use super::{DensityKind, LearnError, LearnOptions, Transitions};
use crate::skills::grounding::SD_SPAN;
use crate::skills::{Bounds, Grounding, Symbol};
use statrs::stats_tests::ks_test::{ks_twosample, KSTwoSampleAlternativeMethod};
use statrs::stats_tests::NaNPolicy;

/// A learned symbol over one factor.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnedSymbol {
    /// Index of its factor.
    pub factor: usize,
    /// Its position among its factor's symbols (by the mean's first component).
    pub index: usize,
    /// The (partition, outcome) pairs whose data it holds.
    pub sources: Vec<(usize, usize)>,
    /// Its data: post-states projected on the factor.
    pub data: Vec<Vec<f64>>,
    /// The fitted density.
    pub grounding: Grounding,
    /// Its grounding box (5 sd around the mean).
    pub bounds: Bounds,
}

impl LearnedSymbol {
    /// The spec name: the factor's name and the symbol's index.
    pub fn name(&self, factor_names: &[String]) -> String {
        format!("{}_{}", factor_names[self.factor], self.index)
    }

    /// As a model symbol (with its box stored).
    pub fn to_symbol(&self, factor_names: &[String]) -> Symbol {
        Symbol {
            name: self.name(factor_names),
            factor: factor_names[self.factor].clone(),
            grounding: self.grounding.clone(),
            bounds: Some(self.bounds.clone()),
        }
    }
}

/// The symbols and which symbol each outcome makes true on each factor.
#[derive(Clone, Debug, PartialEq)]
pub struct Symbols {
    /// All symbols, by factor and then index.
    pub symbols: Vec<LearnedSymbol>,
    /// Per partition, per outcome: the symbols (indices into `symbols`) it makes true,
    /// one per factor of its mask.
    pub assignment: Vec<Vec<Vec<usize>>>,
    /// Candidates before merging.
    pub before_merging: usize,
    /// Merges made only because boxes overlapped.
    pub overlap_merges: usize,
}

/// Learns and merges the symbols.
pub fn symbols(
    data: &Transitions,
    partitions: &[LearnedPartition],
    factors: &[Vec<usize>],
    opts: &LearnOptions,
) -> Result<Symbols, LearnError> {
    let floor = sd_floor(data, factors);
    let mut out = Symbols {
        symbols: Vec::new(),
        assignment: partitions
            .iter()
            .map(|p| vec![Vec::new(); p.outcomes.len()])
            .collect(),
        before_merging: 0,
        overlap_merges: 0,
    };
    for (f, vars) in factors.iter().enumerate() {
        // Candidates in (partition, outcome) order.
        let mut groups: Vec<Group> = Vec::new();
        for (p, part) in partitions.iter().enumerate() {
            for (o, out_) in part.outcomes.iter().enumerate() {
                if vars.iter().all(|&v| out_.mask[v]) {
                    let pts = out_
                        .rows
                        .iter()
                        .map(|&r| vars.iter().map(|&v| data.rows[r].post[v]).collect())
                        .collect();
                    groups.push(Group::new(vec![(p, o)], pts, &floor[f], opts.density));
                }
            }
        }
        out.before_merging += groups.len();
        merge(&mut groups, &floor[f], opts, &mut out.overlap_merges);
        // Index by the mean's first component so names read in spatial order.
        groups.sort_by(|a, b| a.mean[0].total_cmp(&b.mean[0]));
        widen_boxes(&mut groups, &readings(data, vars));
        for (k, g) in groups.into_iter().enumerate() {
            let id = out.symbols.len();
            for &(p, o) in &g.sources {
                out.assignment[p][o].push(id);
            }
            out.symbols.push(LearnedSymbol {
                factor: f,
                index: k,
                sources: g.sources,
                data: g.data,
                grounding: g.grounding,
                bounds: g.bounds,
            });
        }
    }
    Ok(out)
}

/// A candidate or merged symbol during merging.
struct Group {
    sources: Vec<(usize, usize)>,
    data: Vec<Vec<f64>>,
    mean: Vec<f64>,
    sd: Vec<f64>,
    grounding: Grounding,
    bounds: Bounds,
}

impl Group {
    fn new(
        sources: Vec<(usize, usize)>,
        data: Vec<Vec<f64>>,
        floor: &[f64],
        kind: DensityKind,
    ) -> Group {
        let grounding = fit(&data, floor, kind);
        let (mean, sd) = grounding.mean_sd();
        let bounds = grounding.five_sd_box();
        Group {
            sources,
            data,
            mean,
            sd,
            grounding,
            bounds,
        }
    }
}

/// The smallest sd per component of each factor: a thousandth of the variable's spread
/// over all states, so that noise-free data still gives a valid, non-empty box.
fn sd_floor(data: &Transitions, factors: &[Vec<usize>]) -> Vec<Vec<f64>> {
    factors
        .iter()
        .map(|vars| {
            vars.iter()
                .map(|&v| {
                    let (lo, hi) = data
                        .rows
                        .iter()
                        .flat_map(|r| [r.pre[v], r.post[v]])
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                            (lo.min(x), hi.max(x))
                        });
                    let spread = (hi - lo).max(lo.abs().max(hi.abs()) * 1e-6).max(1e-12);
                    spread * 1e-3
                })
                .collect()
        })
        .collect()
}

fn mean_of(data: &[Vec<f64>]) -> Vec<f64> {
    let n = data.len().max(1) as f64;
    let d = data.first().map_or(0, Vec::len);
    (0..d)
        .map(|i| data.iter().map(|x| x[i]).sum::<f64>() / n)
        .collect()
}

/// Fits the density: a Gaussian (sample covariance, diagonal raised to at least the
/// floor's variance) or a KDE with a cross-validated bandwidth.
fn fit(data: &[Vec<f64>], floor: &[f64], kind: DensityKind) -> Grounding {
    let d = floor.len();
    let mean = mean_of(data);
    let n = data.len();
    let denom = n.saturating_sub(1).max(1) as f64;
    let mut cov = vec![vec![0.0; d]; d];
    for i in 0..d {
        for j in 0..=i {
            let c = data
                .iter()
                .map(|x| (x[i] - mean[i]) * (x[j] - mean[j]))
                .sum::<f64>()
                / denom;
            cov[i][j] = c;
            cov[j][i] = c;
        }
    }
    for i in 0..d {
        cov[i][i] += floor[i] * floor[i];
    }
    match kind {
        DensityKind::Gaussian => {
            // Shrink the off-diagonal a little so the matrix is safely positive definite
            // even when n ≤ d (e.g. two points in 2-D).
            for (i, row) in cov.iter_mut().enumerate() {
                for (j, c) in row.iter_mut().enumerate() {
                    if i != j {
                        *c *= 0.99;
                    }
                }
            }
            Grounding::Gaussian {
                mean,
                covariance: cov,
            }
        }
        DensityKind::Kde => {
            let sd: f64 = (0..d).map(|i| cov[i][i].sqrt()).sum::<f64>() / d.max(1) as f64;
            let floor_min = floor
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
                .max(1e-300);
            let silverman = (1.06 * sd * (n.max(1) as f64).powf(-0.2)).max(floor_min);
            Grounding::Kde {
                samples: data.to_vec(),
                bandwidth: kde_bandwidth(data, silverman),
            }
        }
    }
}

/// The bandwidth among multiples of Silverman's rule with the best 3-fold
/// cross-validated log-likelihood (the paper's 7.3 for the plates); Silverman's alone
/// below 6 points.
fn kde_bandwidth(data: &[Vec<f64>], silverman: f64) -> f64 {
    if data.len() < 6 {
        return silverman;
    }
    let mut best = (f64::NEG_INFINITY, silverman);
    for mult in [0.25, 0.5, 1.0, 2.0] {
        let h = silverman * mult;
        let mut ll = 0.0;
        for fold in 0..3 {
            let train: Vec<&Vec<f64>> = data
                .iter()
                .enumerate()
                .filter(|(i, _)| i % 3 != fold)
                .map(|(_, x)| x)
                .collect();
            for x in data.iter().enumerate().filter(|(i, _)| i % 3 == fold) {
                ll += log_kde(&train, x.1, h);
            }
        }
        if ll > best.0 {
            best = (ll, h);
        }
    }
    best.1
}

/// log of the KDE density at x (up to the constant −d/2 log 2π), computed stably.
fn log_kde(train: &[&Vec<f64>], x: &[f64], h: f64) -> f64 {
    let d = x.len() as f64;
    let e: Vec<f64> = train
        .iter()
        .map(|t| -t.iter().zip(x).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / (2.0 * h * h))
        .collect();
    let m = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let s: f64 = e.iter().map(|v| (v - m).exp()).sum();
    m + (s / train.len().max(1) as f64).ln() - d * h.ln()
}

/// Whether two groups' data look like one distribution.
fn same_distribution(a: &Group, b: &Group, opts: &LearnOptions) -> bool {
    if a.mean.len() == 1 {
        let x: Vec<f64> = a.data.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = b.data.iter().map(|p| p[0]).collect();
        if x.len() < 2 || y.len() < 2 {
            return false;
        }
        let method = if x.len() * y.len() <= 10_000 {
            KSTwoSampleAlternativeMethod::TwoSidedExact
        } else {
            KSTwoSampleAlternativeMethod::TwoSidedAsymptotic
        };
        match ks_twosample(x, y, method, NaNPolicy::Error) {
            Ok((_, p)) => p > opts.ks_alpha,
            Err(_) => false,
        }
    } else {
        // Means within two pooled sds and sds within a factor of two, per component.
        (0..a.mean.len()).all(|i| {
            let pooled = ((a.sd[i].powi(2) + b.sd[i].powi(2)) / 2.0).sqrt();
            let ratio = a.sd[i].max(b.sd[i]) / a.sd[i].min(b.sd[i]).max(1e-300);
            (a.mean[i] - b.mean[i]).abs() < 2.0 * pooled && ratio < 2.0
        })
    }
}

/// How much wider than the sample sd the grounding box is drawn: the one-sided 95%
/// upper confidence bound of an sd estimated from `n` points, sqrt((n − 1) / χ²_0.05(n − 1)).
/// A sample sd from a few dozen points is often 20–30% low, and a box of 5 such sds
/// then misses real readings at its edges (seen in closed loop: one vial reading in
/// 180,000, plate images in 2 of 6,000 steps); the bound makes that rare without
/// changing the symbol's density.
fn sd_upper_factor(n: usize) -> f64 {
    if n < 3 {
        return 3.0;
    }
    let k = (n - 1) as f64;
    (k / chi2_lower_quantile(k)).sqrt().clamp(1.0, 3.0)
}

/// The 5% quantile of χ² with `dof` degrees of freedom (Wilson–Hilferty's
/// approximation), for one-sided 95% upper confidence bounds of scale estimates.
fn chi2_lower_quantile(dof: f64) -> f64 {
    let z = -1.644_853_6;
    dof * (1.0 - 2.0 / (9.0 * dof) + z * (2.0 / (9.0 * dof)).sqrt()).powi(3)
}

/// The share of readings a box side may leave out: a Gaussian's mass beyond 5 sd on
/// one side, so that a box covers every reading distribution as the paper's 5-sd box
/// covers a Gaussian one.
const SIDE_MISS: f64 = 2.866_515_7e-7;

/// The share of a sample taken as its tail ([`tail_quantile`]): the top 10%, the
/// usual threshold of a peaks-over-threshold fit.
const TAIL_SHARE: f64 = 0.1;

/// The fewest tail points [`tail_quantile`] fits a scale to.
const TAIL_MIN: usize = 10;

/// The value `values` exceed with probability `miss`: the largest tenth is fitted
/// with an exponential tail over the threshold (peaks over threshold; its scale at
/// its 95% upper confidence bound) and extrapolated to that share. An exponential
/// tail reaches beyond a Gaussian's or a bounded one's, and it is what a reading
/// quadratic in a Gaussian jitter has (an image component reading a jittered plate:
/// a shift either way lowers it). `None` with too few values.
fn tail_quantile(values: &mut [f64], miss: f64) -> Option<f64> {
    let k = ((values.len() as f64 * TAIL_SHARE).ceil() as usize).max(TAIL_MIN);
    if values.len() <= k {
        return None;
    }
    values.sort_by(|a, b| b.total_cmp(a));
    let threshold = values[k];
    let excess: f64 = values[..k].iter().map(|v| v - threshold).sum();
    // The sum of k exponential excesses is Gamma(k, β), and 2·sum/β is χ² with 2k
    // degrees of freedom.
    let scale = 2.0 * excess / chi2_lower_quantile(2.0 * k as f64);
    Some(threshold + scale * (k as f64 / (values.len() as f64 * miss)).ln())
}

/// The readings near one symbol ([`near_readings`]) and the upper-bound factor of
/// their sd ([`sd_upper_factor`]).
struct Near {
    centre: Vec<f64>,
    sd: Vec<f64>,
    points: Vec<Vec<f64>>,
    upper: f64,
}

impl Near {
    /// The distances from the centre of the points on one side of component `i`.
    fn side(&self, i: usize, above: bool) -> Vec<f64> {
        self.points
            .iter()
            .map(|x| {
                if above {
                    x[i] - self.centre[i]
                } else {
                    self.centre[i] - x[i]
                }
            })
            .filter(|v| *v > 0.0)
            .collect()
    }

    /// How far one side of component `i`'s box reaches from the centre: 5
    /// upper-bound semi-deviations of that side (at least the sd), and at least
    /// `reach` upper-bound sds.
    fn side_reach(&self, i: usize, above: bool, reach: Option<f64>) -> f64 {
        let dev = self.side(i, above);
        let spread = if dev.len() < 2 {
            self.sd[i]
        } else {
            let semi = (dev.iter().map(|v| v * v).sum::<f64>() / dev.len() as f64).sqrt();
            semi.max(self.sd[i])
        };
        let boxed = SD_SPAN * self.upper * spread;
        reach.map_or(boxed, |q| boxed.max(q * self.upper * self.sd[i]))
    }
}

/// The reach, in sds, that leaves out at most [`SIDE_MISS`] of a factor's readings on
/// each side, from the readings of all its symbols pooled: each point's distance from
/// its symbol's centre in that symbol's sds, on every component ([`tail_quantile`]).
/// One sensor's readings of one object have one noise shape, each symbol scaling it,
/// and a symbol's own few dozen readings cannot show a tail one reading in 10,000
/// reaches (on the plates, 5 semi-deviations missed that often).
fn pooled_reach(near: &[Near]) -> Option<f64> {
    let mut z: Vec<f64> = near
        .iter()
        .flat_map(|n| {
            n.points
                .iter()
                .flat_map(move |x| (0..x.len()).map(move |i| (x[i] - n.centre[i]).abs() / n.sd[i]))
        })
        .filter(|v| v.is_finite())
        .collect();
    tail_quantile(&mut z, 2.0 * SIDE_MISS)
}

/// Every distinct reading of the data (pre- and post-states of all rows) projected on
/// a factor's variables.
fn readings(data: &Transitions, vars: &[usize]) -> Vec<Vec<f64>> {
    let mut seen = hashbrown::HashSet::new();
    let mut out = Vec::new();
    for r in &data.rows {
        for x in [&r.pre, &r.post] {
            let v: Vec<f64> = vars.iter().map(|&i| x[i]).collect();
            if seen.insert(v.iter().map(|a| a.to_bits()).collect::<Vec<u64>>()) {
                out.push(v);
            }
        }
    }
    out
}

/// How far around a symbol's centre, in multiples of a 5-sd box, readings count as its
/// own when its box is drawn: twice the box (10 sds, where a Gaussian leaves out
/// 1.5e-23 of its readings), well inside the distance to another symbol, whose box
/// would otherwise overlap.
const READING_REACH: f64 = 2.0;

/// The centre, sd and points of the readings near a symbol with centre `centre` and
/// density sd `sd` (fitted on `own` points): those within [`READING_REACH`] boxes of
/// 5 sds on every component, the sd taken from them and the reach widened with it
/// until the set settles (a symbol whose own few points spread little would otherwise
/// cut its readings short). The sd is never below `sd`. With fewer readings than its
/// own points (readings are deduplicated), the symbol's own figures and no points.
fn near_readings(
    readings: &[Vec<f64>],
    centre: &[f64],
    sd: &[f64],
    own: usize,
) -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
    let d = centre.len();
    let mut cur = (centre.to_vec(), sd.to_vec(), Vec::new());
    let mut last = usize::MAX;
    for _ in 0..20 {
        let near: Vec<&Vec<f64>> = readings
            .iter()
            .filter(|x| {
                (0..d).all(|i| (x[i] - centre[i]).abs() < READING_REACH * SD_SPAN * cur.1[i])
            })
            .collect();
        if near.len() < own.max(2) || near.len() == last {
            break;
        }
        last = near.len();
        let m = near.len() as f64;
        let mu: Vec<f64> = (0..d)
            .map(|i| near.iter().map(|x| x[i]).sum::<f64>() / m)
            .collect();
        let s: Vec<f64> = (0..d)
            .map(|i| {
                let v = near.iter().map(|x| (x[i] - mu[i]).powi(2)).sum::<f64>();
                (v / (m - 1.0)).sqrt().max(sd[i])
            })
            .collect();
        cur = (mu, s, near.into_iter().cloned().collect());
    }
    cur
}

/// The readings each symbol may count as its own: every reading goes to the symbol
/// nearest to it in units of that symbol's plain box (the largest distance over the
/// components, as a box measures), so that a symbol whose readings spread widens its
/// reach only over its own (on blocks, the box of a block stacked 12 sds above the
/// table otherwise grew over the table's readings until it held them all).
fn owned_readings(
    groups: &[Group],
    centres: &[Vec<f64>],
    readings: &[Vec<f64>],
) -> Vec<Vec<Vec<f64>>> {
    let mut owned = vec![Vec::new(); groups.len()];
    for x in readings {
        let distance = |g: usize| -> f64 {
            (0..x.len())
                .map(|i| (x[i] - centres[g][i]).abs() / (SD_SPAN * groups[g].sd[i]))
                .fold(0.0, f64::max)
        };
        let nearest = (0..groups.len())
            .map(|g| (g, distance(g)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((g, _)) = nearest {
            owned[g].push(x.clone());
        }
    }
    owned
}

/// Widens each symbol's box to 5 upper-bound sds (see [`sd_upper_factor`]), the sd and
/// centre taken from every reading of the factor near the symbol (within
/// [`READING_REACH`] plain boxes), not only from the post-states of the outcomes that
/// make it true: the states the data saw it in before a skill ran are readings of it
/// too, not used to fit it (on the plates, a symbol's 9 post-states spread a third as
/// much as fresh images of it, while with its pre-states it had 40 readings). Each
/// side of the box takes the semi-deviation of the readings on that side, and reaches
/// at least as far as that side's tail says ([`pooled_reach`]): an image component
/// reading a jittered plate is skewed (a shift either way lowers it), and symmetric
/// boxes missed fresh images on the long side (1 to 6 steps in 30,000). The sd is
/// never below the density's own. Where two widened boxes of the factor would
/// overlap, both keep the plain box (sensing must stay unambiguous).
fn widen_boxes(groups: &mut [Group], readings: &[Vec<f64>]) {
    let centres: Vec<Vec<f64>> = groups
        .iter()
        .map(|g| {
            (0..g.bounds.low.len())
                .map(|i| (g.bounds.high[i] + g.bounds.low[i]) / 2.0)
                .collect()
        })
        .collect();
    let owned = owned_readings(groups, &centres, readings);
    let near: Vec<Near> = groups
        .iter()
        .zip(centres.iter().zip(&owned))
        .map(|(g, (centre, mine))| {
            let (centre, sd, points) = near_readings(mine, centre, &g.sd, g.data.len());
            let upper = sd_upper_factor(points.len().max(g.data.len()));
            Near {
                centre,
                sd,
                points,
                upper,
            }
        })
        .collect();
    let reach = pooled_reach(&near);
    let mut wide: Vec<Bounds> = near
        .iter()
        .map(|n| {
            let d = n.centre.len();
            Bounds {
                low: (0..d)
                    .map(|i| n.centre[i] - n.side_reach(i, false, reach))
                    .collect(),
                high: (0..d)
                    .map(|i| n.centre[i] + n.side_reach(i, true, reach))
                    .collect(),
            }
        })
        .collect();
    for i in 0..groups.len() {
        for j in i + 1..groups.len() {
            if boxes_overlap(&wide[i], &wide[j]) {
                let (a, b) = (&near[i].centre, &near[j].centre);
                let (plain_a, plain_b) = (&groups[i].bounds, &groups[j].bounds);
                let (left, right) = wide.split_at_mut(j);
                if !separate(&mut left[i], &mut right[0], (a, b), (plain_a, plain_b)) {
                    // Centres that no component tells apart: the plain boxes, which
                    // the merge left apart.
                    left[i] = plain_a.clone();
                    right[0] = plain_b.clone();
                }
            }
        }
    }
    for (g, w) in groups.iter_mut().zip(wide) {
        g.bounds = w;
    }
}

/// Makes two overlapping widened boxes `a` and `b` (of symbols centred at `centres`)
/// meet instead: on the component where the centres lie furthest apart for the
/// reach of their facing sides, both facing sides end at the point that splits the
/// gap in proportion to those reaches (kept between the plain boxes `plain`, which
/// do not overlap), so each symbol keeps the same share of its reach. Readings
/// between two symbols belong to the nearer in its own spread, not to neither (on
/// blocks, a block's z on the table and on another block are 12 sds apart, and both
/// boxes going back to their plain 5 sds left one reading in 7,000 unsensed).
/// Returns false when no component separates the centres.
fn separate(
    a: &mut Bounds,
    b: &mut Bounds,
    centres: (&[f64], &[f64]),
    plain: (&Bounds, &Bounds),
) -> bool {
    let (ca, cb) = centres;
    let reach = |bx: &Bounds, c: &[f64], k: usize, up: bool| {
        if up {
            bx.high[k] - c[k]
        } else {
            c[k] - bx.low[k]
        }
    };
    let best = (0..ca.len())
        .filter(|&k| ca[k] != cb[k])
        .map(|k| {
            let up = ca[k] < cb[k];
            let (ra, rb) = (reach(a, ca, k, up), reach(b, cb, k, !up));
            (k, (cb[k] - ca[k]).abs() / (ra + rb), ra / (ra + rb))
        })
        .max_by(|x, y| x.1.total_cmp(&y.1));
    let Some((k, _, share)) = best else {
        return false;
    };
    let split = ca[k] + (cb[k] - ca[k]) * share;
    if ca[k] < cb[k] {
        let split = split.clamp(plain.0.high[k], plain.1.low[k].max(plain.0.high[k]));
        a.high[k] = a.high[k].min(split);
        b.low[k] = b.low[k].max(split);
    } else {
        let split = split.clamp(plain.1.high[k], plain.0.low[k].max(plain.1.high[k]));
        a.low[k] = a.low[k].max(split);
        b.high[k] = b.high[k].min(split);
    }
    !boxes_overlap(a, b)
}

/// Whether two open boxes intersect.
fn boxes_overlap(a: &Bounds, b: &Bounds) -> bool {
    (0..a.low.len()).all(|i| a.low[i] < b.high[i] && b.low[i] < a.high[i])
}

/// Merges pairs until no two groups agree or overlap; a merged group is refitted on the
/// pooled data. Statistical agreement is tried before overlap so the report counts
/// overlap merges only where the tests said "different".
fn merge(groups: &mut Vec<Group>, floor: &[f64], opts: &LearnOptions, overlap_merges: &mut usize) {
    loop {
        let mut found = None;
        'stat: for i in 0..groups.len() {
            for j in i + 1..groups.len() {
                if same_distribution(&groups[i], &groups[j], opts) {
                    found = Some((i, j, false));
                    break 'stat;
                }
            }
        }
        if found.is_none() {
            'ov: for i in 0..groups.len() {
                for j in i + 1..groups.len() {
                    if boxes_overlap(&groups[i].bounds, &groups[j].bounds) {
                        found = Some((i, j, true));
                        break 'ov;
                    }
                }
            }
        }
        let Some((i, j, by_overlap)) = found else {
            return;
        };
        if by_overlap {
            *overlap_merges += 1;
        }
        let b = groups.remove(j);
        let a = &groups[i];
        let mut sources = a.sources.clone();
        sources.extend(b.sources);
        sources.sort_unstable();
        let mut data = a.data.clone();
        data.extend(b.data);
        groups[i] = Group::new(sources, data, floor, opts.density);
    }
}
