//! Step 2: partitions and outcomes. The rows of one skill are grouped by effect mask,
//! each group's post-states are clustered with DBSCAN (linfa-clustering) into effect
//! clusters, and effect clusters whose start states mix (the same starts lead to
//! either) become the outcomes of one partition; clusters whose starts are apart
//! (different starts give different effects) stay separate partitions.

use super::masks::Noise;
use super::{LearnError, LearnOptions, Transitions};
use linfa::traits::Transformer;
use linfa::ParamGuard;
use linfa_clustering::Dbscan;
use ndarray::Array2;

/// Rows that make "nothing moves" an outcome of a skill (see [`partition`]): one. A
/// row whose every variable stayed within the noise is an observed effect that needs
/// no density; leaving it out makes a model whose skill never fails, and a strategy
/// on it meets the failure as a safety violation (plates, other seeds: the green
/// clean → set skill failed once in 10 rows, 239 violations in 300 runs).
pub const MIN_NOTHING_MOVES: usize = 1;

/// One outcome j of a partition.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnedOutcome {
    /// Its effect mask (which variables change).
    pub mask: Vec<bool>,
    /// The rows that ended in it.
    pub rows: Vec<usize>,
    /// Its share of the partition's rows.
    pub frequency: f64,
}

/// One partition of a skill.
#[derive(Clone, Debug, PartialEq)]
pub struct LearnedPartition {
    /// The skill (index into [`Transitions::skills`]).
    pub skill: usize,
    /// Its outcomes, by first row.
    pub outcomes: Vec<LearnedOutcome>,
}

impl LearnedPartition {
    /// All rows of the partition, ascending.
    pub fn rows(&self) -> Vec<usize> {
        let mut r: Vec<usize> = self
            .outcomes
            .iter()
            .flat_map(|o| o.rows.iter().copied())
            .collect();
        r.sort_unstable();
        r
    }
}

/// The partitions of all skills, in skill order and, within a skill, by first row.
#[derive(Clone, Debug, PartialEq)]
pub struct Partitions {
    /// The partitions.
    pub partitions: Vec<LearnedPartition>,
    /// Rows left out as noise (in DBSCAN noise or in a mask group too small to cluster).
    pub noise_rows: usize,
}

/// An effect cluster: rows of one skill with one mask and nearby post-states.
struct Cluster {
    mask: Vec<bool>,
    rows: Vec<usize>,
}

/// Partitions every skill's rows.
pub fn partition(
    data: &Transitions,
    masks: &[Vec<bool>],
    noise: &Noise,
    opts: &LearnOptions,
) -> Result<Partitions, LearnError> {
    let mut out = Partitions {
        partitions: Vec::new(),
        noise_rows: 0,
    };
    for a in 0..data.skills.len() {
        // Mask groups in order of first appearance, so the result does not depend on
        // hashing.
        let mut groups: Vec<(Vec<bool>, Vec<usize>)> = Vec::new();
        for (i, r) in data.rows.iter().enumerate() {
            if r.skill != a {
                continue;
            }
            match groups.iter_mut().find(|(m, _)| *m == masks[i]) {
                Some((_, rows)) => rows.push(i),
                None => groups.push((masks[i].clone(), vec![i])),
            }
        }
        let mut clusters = Vec::new();
        for (mask, rows) in groups {
            // A group that changes nothing has no post-states to cluster (its effect is
            // "nothing moves"), so DBSCAN's density rule does not apply to it: one row
            // makes it an outcome.
            let needed = if mask.iter().any(|&m| m) {
                opts.dbscan_min_points
            } else {
                opts.dbscan_min_points.min(MIN_NOTHING_MOVES)
            };
            if rows.len() < needed {
                out.noise_rows += rows.len();
                continue;
            }
            let (found, noisy) = effect_clusters(data, &mask, &rows, noise, opts)?;
            out.noise_rows += noisy;
            clusters.extend(found);
        }
        out.partitions
            .extend(group_by_start(data, a, clusters, noise, opts));
    }
    Ok(out)
}

/// DBSCAN over the post-states of one mask group, on the changed variables, in units of
/// their noise sd. A group that changes nothing is one cluster.
fn effect_clusters(
    data: &Transitions,
    mask: &[bool],
    rows: &[usize],
    noise: &Noise,
    opts: &LearnOptions,
) -> Result<(Vec<Cluster>, usize), LearnError> {
    let vars: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
    if vars.is_empty() {
        return Ok((
            vec![Cluster {
                mask: mask.to_vec(),
                rows: rows.to_vec(),
            }],
            0,
        ));
    }
    let x = Array2::from_shape_fn((rows.len(), vars.len()), |(r, c)| {
        data.rows[rows[r]].post[vars[c]] / noise.obs_sd[vars[c]]
    });
    let params = Dbscan::params(opts.dbscan_min_points.max(2))
        .tolerance(opts.dbscan_eps)
        .check()
        .map_err(|e| LearnError::Input(format!("DBSCAN parameters: {e}")))?;
    let labels = params.transform(&x);
    let mut by_label: Vec<(usize, Vec<usize>)> = Vec::new();
    let mut noisy = 0;
    for (k, l) in labels.iter().enumerate() {
        match l {
            None => noisy += 1,
            Some(c) => match by_label.iter_mut().find(|(lab, _)| lab == c) {
                Some((_, v)) => v.push(rows[k]),
                None => by_label.push((*c, vec![rows[k]])),
            },
        }
    }
    Ok((
        by_label
            .into_iter()
            .map(|(_, rows)| Cluster {
                mask: mask.to_vec(),
                rows,
            })
            .collect(),
        noisy,
    ))
}

/// Squared distance of two states in noise units.
fn dist2(a: &[f64], b: &[f64], sd: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(sd)
        .map(|((x, y), s)| ((x - y) / s).powi(2))
        .sum()
}

/// For two clusters: the share of the smaller one's start states that some start state
/// of the other one equals up to noise (no variable apart by more than its effect-mask
/// tolerance: the two readings could be of one state). Near 1 when the same starts
/// lead to either effect; near 0 when different starts give different effects. Whether
/// the nearest start is in the cluster's own would say "apart" for a skill that failed
/// and was run again from the same state (the retries are each other's nearest starts:
/// blocks' g → c, which fails with p 0.4, became two partitions with no precondition).
fn shared_start_share(data: &Transitions, a: &[usize], b: &[usize], tol: &[f64]) -> f64 {
    let (small, other) = if a.len() <= b.len() { (a, b) } else { (b, a) };
    let same = |x: &[f64], y: &[f64]| {
        x.iter()
            .zip(y)
            .zip(tol)
            .all(|((p, q), t)| (p - q).abs() <= *t)
    };
    let shared = small
        .iter()
        .filter(|&&r| {
            other
                .iter()
                .any(|&o| same(&data.rows[r].pre, &data.rows[o].pre))
        })
        .count();
    shared as f64 / small.len().max(1) as f64
}

/// Mean over the starts of `a` of the squared distance to the nearest start of `b`.
fn start_distance(data: &Transitions, a: &[usize], b: &[usize], sd: &[f64]) -> f64 {
    let total: f64 = a
        .iter()
        .map(|&ra| {
            b.iter()
                .map(|&rb| dist2(&data.rows[ra].pre, &data.rows[rb].pre, sd))
                .fold(f64::INFINITY, f64::min)
        })
        .sum();
    total / a.len().max(1) as f64
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

/// Joins effect clusters whose starts mix into partitions (union–find), and orders
/// partitions and outcomes by their first row.
fn group_by_start(
    data: &Transitions,
    skill: usize,
    mut clusters: Vec<Cluster>,
    noise: &Noise,
    opts: &LearnOptions,
) -> Vec<LearnedPartition> {
    clusters.sort_by_key(|c| c.rows.first().copied().unwrap_or(usize::MAX));
    let n = clusters.len();
    // A "nothing moves" cluster below DBSCAN's density cannot show whether its starts
    // mix with another cluster's (two failures from one configuration are each other's
    // nearest starts); it is a failure of the skill where it ran, so it joins the
    // cluster whose starts are nearest to its own.
    let small_nothing =
        |c: &Cluster| c.mask.iter().all(|&m| !m) && c.rows.len() < opts.dbscan_min_points;
    let mut parent: Vec<usize> = (0..n).collect();
    for i in 0..n {
        for j in i + 1..n {
            if small_nothing(&clusters[i]) || small_nothing(&clusters[j]) {
                continue;
            }
            let share =
                shared_start_share(data, &clusters[i].rows, &clusters[j].rows, &noise.tolerance);
            if share >= opts.start_separation {
                let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    for i in 0..n {
        if !small_nothing(&clusters[i]) {
            continue;
        }
        let nearest = (0..n)
            .filter(|&j| j != i && !small_nothing(&clusters[j]))
            .map(|j| {
                (
                    start_distance(data, &clusters[i].rows, &clusters[j].rows, &noise.obs_sd),
                    j,
                )
            })
            .min_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, j)) = nearest {
            let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
            parent[ri.max(rj)] = ri.min(rj);
        }
    }
    let mut out: Vec<(usize, LearnedPartition)> = Vec::new();
    for (i, c) in clusters.into_iter().enumerate() {
        let root = find(&mut parent, i);
        let outcome = LearnedOutcome {
            mask: c.mask,
            rows: c.rows,
            frequency: 0.0,
        };
        match out.iter_mut().find(|(r, _)| *r == root) {
            Some((_, p)) => p.outcomes.push(outcome),
            None => out.push((
                root,
                LearnedPartition {
                    skill,
                    outcomes: vec![outcome],
                },
            )),
        }
    }
    out.into_iter()
        .map(|(_, mut p)| {
            let total: usize = p.outcomes.iter().map(|o| o.rows.len()).sum();
            for o in &mut p.outcomes {
                o.frequency = o.rows.len() as f64 / total.max(1) as f64;
            }
            p
        })
        .collect()
}
