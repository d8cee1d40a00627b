//! A minimal unrealizable subset of the candidates: QuickXplain's divide and conquer,
//! then one deletion pass.
//!
//! Both rely on monotonicity (see `lines`): keeping more system lines never turns an
//! unrealizable spec realizable. Under it QuickXplain returns a minimal set in
//! O(k log(n/k)) questions for a core of k lines among n; the deletion pass that
//! follows asks k more and drops any line whose removal keeps the spec unrealizable,
//! so the result is minimal even if some question's answer broke monotonicity.

use super::oracle::Oracle;
use super::ExplainError;

/// A minimal set of candidate indices (in increasing order) whose lines alone keep the
/// spec unrealizable, given that all `n` together do. Empty when the spec is
/// unrealizable without any candidate.
pub fn minimal_core(n: usize, oracle: &mut dyn Oracle) -> Result<Vec<usize>, ExplainError> {
    let mut keep = vec![false; n];
    if oracle.unrealizable(&keep)? {
        return Ok(Vec::new());
    }
    let all: Vec<usize> = (0..n).collect();
    let mut core = quickxplain(&mut keep, false, &all, oracle)?;
    core.sort_unstable();
    deletion_pass(n, &mut core, oracle)?;
    Ok(core)
}

/// QuickXplain (Junker 2004) for the conflict "unrealizable": with the lines `keep`
/// marks always kept, the smallest part of `lines` that must be added to conflict.
/// `added` says whether the lines `keep` marks grew since the caller's last question
/// (if not, asking again is useless). Recursion depth is log2 of the candidates.
fn quickxplain(
    keep: &mut [bool],
    added: bool,
    lines: &[usize],
    oracle: &mut dyn Oracle,
) -> Result<Vec<usize>, ExplainError> {
    if added && oracle.unrealizable(keep)? {
        return Ok(Vec::new());
    }
    if lines.len() == 1 {
        return Ok(lines.to_vec());
    }
    let (first, second) = lines.split_at(lines.len() / 2);
    set(keep, first, true);
    let from_second = quickxplain(keep, !first.is_empty(), second, oracle)?;
    set(keep, first, false);
    set(keep, &from_second, true);
    let from_first = quickxplain(keep, !from_second.is_empty(), first, oracle)?;
    set(keep, &from_second, false);
    let mut out = from_first;
    out.extend(from_second);
    Ok(out)
}

/// Drops from `core` every line without which the rest is still unrealizable.
fn deletion_pass(
    n: usize,
    core: &mut Vec<usize>,
    oracle: &mut dyn Oracle,
) -> Result<(), ExplainError> {
    let mut i = 0;
    while i < core.len() {
        let mut keep = vec![false; n];
        for (j, &c) in core.iter().enumerate() {
            keep[c] = j != i;
        }
        if oracle.unrealizable(&keep)? {
            core.remove(i);
        } else {
            i += 1;
        }
    }
    Ok(())
}

fn set(keep: &mut [bool], lines: &[usize], value: bool) {
    for &l in lines {
        keep[l] = value;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unrealizable iff one of the listed sets is kept whole: monotone.
    struct Sets(Vec<Vec<usize>>, usize);

    impl Oracle for Sets {
        fn unrealizable(&mut self, keep: &[bool]) -> Result<bool, ExplainError> {
            self.1 += 1;
            Ok(self.0.iter().any(|s| s.iter().all(|&i| keep[i])))
        }
        fn solves(&self) -> usize {
            self.1
        }
    }

    #[test]
    fn finds_a_minimal_conflict_among_many_lines() {
        for sets in [
            vec![vec![3, 17, 40]],
            vec![vec![5], vec![1, 2]],
            vec![vec![0, 63], vec![10, 11, 12, 13]],
            vec![vec![]],
        ] {
            let mut o = Sets(sets.clone(), 0);
            let core = minimal_core(64, &mut o).unwrap();
            assert!(
                sets.iter().any(|s| s.iter().all(|i| core.contains(i))),
                "{core:?} holds no set of {sets:?}"
            );
            for &drop in &core {
                let rest: Vec<usize> = core.iter().copied().filter(|&c| c != drop).collect();
                assert!(
                    !sets.iter().any(|s| s.iter().all(|i| rest.contains(i))),
                    "{core:?} is not minimal"
                );
            }
            assert!(o.1 < 64, "{} questions for 64 lines", o.1);
        }
    }
}
