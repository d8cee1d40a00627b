//! The paper's Algorithm 1 as a baseline: every combination of one candidate built from
//! A_n.o.t. and n − 1 further candidates is solved, and every one that works is a
//! suggestion. No cut, no shrinking, no shortcut: the measure every speed-up of the
//! SAT-guided search is taken against. Combinations are tried as distinct sets (a set
//! that two orders of picking would give is solved once), in the order the algorithm
//! picks them: by first candidate, then the rest lexicographically.

use super::count::binomial;
use super::game::RepairGame;
use super::RepairError;
use crate::game::GameError;

/// What the enumeration did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct EnumCounts {
    /// Combinations solved.
    pub tried: u128,
    /// Combinations there are.
    pub total: u128,
    /// Combinations that work.
    pub working: u128,
}

/// What the enumeration tells its caller as it goes.
pub enum EnumEvent<'a> {
    /// A combination that works (sorted candidate indices).
    Found(&'a [usize]),
    /// A combination is done; the counts so far.
    Tried(&'a EnumCounts),
}

/// How an enumeration ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EnumEnd {
    /// Every combination was tried.
    Complete,
    /// A solve ran out of time (the error says where).
    Stopped(GameError),
}

/// The number of distinct combinations: sets of `n` of `m` candidates with at least
/// one of the `first.len()` first-candidates.
pub fn combinations(m: usize, n: usize, first: usize) -> u128 {
    if n == 0 {
        return 0;
    }
    binomial(m as u128, n as u128) - binomial((m - first) as u128, n as u128)
}

/// Enumerates the combinations of `n` of `m` candidates with at least one of `first`
/// (sorted), solving each in `game`; tells `on` every working combination and the
/// counts after every try (an error from `on` stops the enumeration).
pub fn run(
    game: &RepairGame,
    m: usize,
    n: usize,
    first: &[usize],
    on: &mut dyn FnMut(EnumEvent<'_>) -> Result<(), RepairError>,
) -> Result<(EnumEnd, EnumCounts), RepairError> {
    let mut counts = EnumCounts {
        total: combinations(m, n, first.len()),
        ..EnumCounts::default()
    };
    if n == 0 {
        return Ok((EnumEnd::Complete, counts));
    }
    for (fi, &f) in first.iter().enumerate() {
        // The rest: n − 1 candidates other than f; a rest holding an earlier first
        // candidate gives a set already tried from that one.
        let earlier = &first[..fi];
        let others: Vec<usize> = (0..m).filter(|&c| c != f).collect();
        let mut rest: Vec<usize> = (0..n - 1).collect();
        if n - 1 > others.len() {
            continue;
        }
        loop {
            let picked: Vec<usize> = rest.iter().map(|&i| others[i]).collect();
            if !picked.iter().any(|c| earlier.binary_search(c).is_ok()) {
                let mut set = picked;
                set.push(f);
                set.sort_unstable();
                counts.tried += 1;
                let a = match game.solve(&set) {
                    Ok(a) => a,
                    Err(e) => return Ok((EnumEnd::Stopped(e), counts)),
                };
                if a.realizable {
                    counts.working += 1;
                    on(EnumEvent::Found(&set))?;
                }
                on(EnumEvent::Tried(&counts))?;
            }
            if !next_subset(&mut rest, others.len()) {
                break;
            }
        }
    }
    Ok((EnumEnd::Complete, counts))
}

/// Advances `idx` (a strictly increasing list of indices below `len`) to the next one
/// in lexicographic order; false after the last.
fn next_subset(idx: &mut [usize], len: usize) -> bool {
    let k = idx.len();
    for i in (0..k).rev() {
        if idx[i] < len - (k - i) {
            idx[i] += 1;
            for j in i + 1..k {
                idx[j] = idx[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsets_in_order() {
        let mut idx = vec![0, 1];
        let mut all = vec![idx.clone()];
        while next_subset(&mut idx, 4) {
            all.push(idx.clone());
        }
        assert_eq!(all.len(), 6);
        assert_eq!(all.last(), Some(&vec![2, 3]));
        let mut none: Vec<usize> = vec![];
        assert!(!next_subset(&mut none, 3));
    }

    #[test]
    fn combination_counts() {
        // Pairs of 5 with one of {0, 1}: 10 − C(3, 2) = 7.
        assert_eq!(combinations(5, 2, 2), 7);
        assert_eq!(combinations(5, 1, 5), 5);
        assert_eq!(combinations(5, 0, 5), 0);
    }
}
