//! A static variable order for the BDD solver, by the FORCE heuristic (Aloul, Markov,
//! Sakallah): variables that occur in the same spec lines are pulled together.
//!
//! The vocabulary order (environment first) can be exponentially bad: in the factory
//! family every environment line `p_k' <-> ... arm1 = k ...` reads the system's arm
//! positions, which sit at the bottom, so the conjunction of these lines has to
//! remember every `p_k` above them. Slugs escapes by dynamic reordering (sifting); a
//! cheap static order from the lines' supports does the same here. Current and next
//! copies stay adjacent (interleaved); only the order of spec variables changes.

use crate::spec::{Section, Spec};

/// FORCE iterations; the order converges in a few dozen on spec-sized inputs.
const ROUNDS: usize = 50;

/// Position of each spec variable in the order.
pub fn force_order(spec: &Spec) -> Vec<usize> {
    let n = spec.vocab.len();
    let mut edges: Vec<Vec<usize>> = Vec::new();
    for sec in Section::FORMULAS {
        for line in spec.section(sec) {
            // Each top-level conjunct is its own constraint.
            let mut vars: Vec<usize> = spec
                .arena
                .support(line.formula)
                .into_iter()
                .map(|(v, _)| v.index())
                .collect();
            vars.sort_unstable();
            vars.dedup();
            if vars.len() > 1 {
                edges.push(vars);
            }
        }
    }
    let mut pos: Vec<f64> = (0..n).map(|v| v as f64).collect();
    let mut order: Vec<usize> = (0..n).collect();
    for _ in 0..ROUNDS {
        let cog: Vec<f64> = edges
            .iter()
            .map(|e| e.iter().map(|&v| pos[v]).sum::<f64>() / e.len() as f64)
            .collect();
        let mut sum = vec![0f64; n];
        let mut cnt = vec![0usize; n];
        for (e, c) in edges.iter().zip(&cog) {
            for &v in e {
                sum[v] += c;
                cnt[v] += 1;
            }
        }
        let target: Vec<f64> = (0..n)
            .map(|v| {
                if cnt[v] == 0 {
                    pos[v]
                } else {
                    sum[v] / cnt[v] as f64
                }
            })
            .collect();
        let mut next = order.clone();
        // Stable on ties: bits of one integer keep their relative order.
        next.sort_by(|&a, &b| {
            target[a]
                .total_cmp(&target[b])
                .then(pos[a].total_cmp(&pos[b]))
        });
        let changed = next != order;
        order = next;
        for (k, &v) in order.iter().enumerate() {
            pos[v] = k as f64;
        }
        if !changed {
            break;
        }
    }
    let mut out = vec![0usize; n];
    for (k, &v) in order.iter().enumerate() {
        out[v] = k;
    }
    out
}

/// Position of each spec variable with the system's variables first, each player's in
/// declaration order. In the factory family every environment line `p_k' <-> ... arm1
/// = k ...` reads the arms (system variables): with them on top each line is a small
/// chain under every arm valuation, and the environment's relation of 9x3 has 45,000
/// nodes against FORCE's 917,000.
pub fn sys_first_order(spec: &Spec) -> Vec<usize> {
    let (n, n_env) = (spec.vocab.len(), spec.vocab.n_env());
    (0..n)
        .map(|v| {
            if v >= n_env {
                v - n_env
            } else {
                v + (n - n_env)
            }
        })
        .collect()
}
