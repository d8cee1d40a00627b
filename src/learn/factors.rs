//! Step 3: factors. State variables that are changed by exactly the same (partition,
//! outcome) pairs always change together and form one factor; a variable no outcome
//! changes belongs to no factor (no symbol could ever be about it).

use super::partition::LearnedPartition;

/// The factors as lists of variable indices, ordered by their first variable.
pub fn factors(n_vars: usize, partitions: &[LearnedPartition]) -> Vec<Vec<usize>> {
    let signature = |i: usize| -> Vec<(usize, usize)> {
        let mut s = Vec::new();
        for (p, part) in partitions.iter().enumerate() {
            for (o, out) in part.outcomes.iter().enumerate() {
                if out.mask[i] {
                    s.push((p, o));
                }
            }
        }
        s
    };
    // (signature, variables) per factor.
    type Group = (Vec<(usize, usize)>, Vec<usize>);
    let mut groups: Vec<Group> = Vec::new();
    for i in 0..n_vars {
        let sig = signature(i);
        if sig.is_empty() {
            continue;
        }
        match groups.iter_mut().find(|(s, _)| *s == sig) {
            Some((_, vars)) => vars.push(i),
            None => groups.push((sig, vec![i])),
        }
    }
    groups.into_iter().map(|(_, vars)| vars).collect()
}

/// A name per factor: its variables' names joined by `_` (spec-safe characters, so
/// symbol names can be built from it).
pub fn names(state_variables: &[String], factors: &[Vec<usize>]) -> Vec<String> {
    factors
        .iter()
        .map(|vars| {
            let joined: Vec<&str> = vars.iter().map(|&v| state_variables[v].as_str()).collect();
            super::spec_name(&joined.join("_"))
        })
        .collect()
}

/// The factor containing each variable, if any.
pub fn factor_of_var(n_vars: usize, factors: &[Vec<usize>]) -> Vec<Option<usize>> {
    let mut out = vec![None; n_vars];
    for (f, vars) in factors.iter().enumerate() {
        for &v in vars {
            out[v] = Some(f);
        }
    }
    out
}
