//! Counting the combinations of candidates that work, from the minimal repairs alone.
//!
//! New skills only add choices for the system, so a set of candidates works exactly
//! when it contains a minimal repair (every working set contains a minimal working
//! subset, and every superset of a working set works). Once every minimal repair of
//! size at most n is known, the working sets of size at most n are their supersets:
//! they can be counted without solving a single game.
//!
//! Let E be the candidates that occur in some minimal repair. A set R works iff
//! R ∩ E contains a minimal repair; the rest of R is free among the other candidates.
//! So the count is a sum over the subsets Q of E with |Q| ≤ n that contain a minimal
//! repair, of the number of ways to fill Q up with candidates outside E.

/// Which combinations to count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape<'a> {
    /// Every set of 1 to n candidates.
    UpTo(usize),
    /// The combinations Algorithm 1 tries: sets of exactly n candidates with at least
    /// one of `first` (the candidates built from A_n.o.t., sorted).
    AsEnumerated(usize, &'a [usize]),
}

/// Subsets of E beyond this many are not walked: the count is then unknown.
pub const MAX_SUBSETS: u128 = 20_000_000;

/// The binomial coefficient C(n, k), saturating.
pub fn binomial(n: u128, k: u128) -> u128 {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    let mut r: u128 = 1;
    for i in 0..k {
        // r · (n − i) / (i + 1) is exact at every step (a binomial coefficient).
        r = match r.checked_mul(n - i) {
            Some(v) => v / (i + 1),
            None => return u128::MAX,
        };
    }
    r
}

/// The number of sets of `shape` among `m` candidates that contain one of `minimal`
/// (each a sorted list of candidate indices below `m`); `None` when E has too many
/// small subsets to walk.
pub fn working(minimal: &[Vec<usize>], m: usize, shape: Shape<'_>) -> Option<u128> {
    let n = match shape {
        Shape::UpTo(n) | Shape::AsEnumerated(n, _) => n,
    };
    let mut e: Vec<usize> = minimal.iter().flatten().copied().collect();
    e.sort_unstable();
    e.dedup();
    let walk: u128 = (0..=n.min(e.len()))
        .map(|k| binomial(e.len() as u128, k as u128))
        .fold(0u128, u128::saturating_add);
    if walk > MAX_SUBSETS {
        return None;
    }
    let others = (m - e.len()) as u128;
    // Candidates of `first` outside E, for the "at least one of first" condition.
    let first_others = match shape {
        Shape::AsEnumerated(_, first) => {
            first.iter().filter(|c| e.binary_search(c).is_err()).count()
        }
        Shape::UpTo(_) => 0,
    } as u128;
    let holds = Holds::new(minimal);
    let mut total: u128 = 0;
    let mut q: Vec<usize> = Vec::new();
    subsets(&e, n, 0, &mut q, &mut |q| {
        if q.is_empty() || !holds.test(q) {
            return;
        }
        let k = q.len() as u128;
        let add = match shape {
            Shape::UpTo(n) => (k..=n as u128)
                .map(|size| binomial(others, size - k))
                .fold(0u128, u128::saturating_add),
            Shape::AsEnumerated(n, first) => {
                let n = n as u128;
                if k > n {
                    0
                } else if q.iter().any(|c| first.binary_search(c).is_ok()) {
                    binomial(others, n - k)
                } else {
                    // Fill-ups that avoid `first` entirely do not count.
                    binomial(others, n - k) - binomial(others - first_others, n - k)
                }
            }
        };
        total = total.saturating_add(add);
    });
    Some(total)
}

/// Whether a sorted set holds one of the minimal repairs: by looking its subsets up
/// when it is small (2^|q| lookups), else by testing each repair.
struct Holds<'m> {
    minimal: &'m [Vec<usize>],
    /// The repairs, each sorted.
    sets: hashbrown::HashSet<Vec<usize>>,
}

/// Sets up to this size are tested by their subsets.
const LOOKUP_UP_TO: usize = 12;

impl<'m> Holds<'m> {
    fn new(minimal: &'m [Vec<usize>]) -> Holds<'m> {
        Holds {
            minimal,
            sets: minimal
                .iter()
                .map(|mr| {
                    let mut v = mr.clone();
                    v.sort_unstable();
                    v
                })
                .collect(),
        }
    }

    /// Whether sorted `q` contains one of the minimal repairs.
    fn test(&self, q: &[usize]) -> bool {
        if q.len() > LOOKUP_UP_TO || (1usize << q.len()) > self.minimal.len() {
            return self
                .minimal
                .iter()
                .any(|mr| mr.iter().all(|c| q.contains(c)));
        }
        let mut sub = Vec::with_capacity(q.len());
        (1u32..1 << q.len()).any(|mask| {
            sub.clear();
            sub.extend((0..q.len()).filter(|i| mask >> i & 1 == 1).map(|i| q[i]));
            self.sets.contains(sub.as_slice())
        })
    }
}

/// Calls `f` with every subset of `items[from..]` of at most `left` more elements,
/// extending `q` (items are sorted, so each subset comes sorted).
fn subsets(
    items: &[usize],
    left: usize,
    from: usize,
    q: &mut Vec<usize>,
    f: &mut dyn FnMut(&[usize]),
) {
    f(q);
    if left == 0 {
        return;
    }
    for i in from..items.len() {
        q.push(items[i]);
        subsets(items, left - 1, i + 1, q, f);
        q.pop();
    }
}

/// The working sets of `shape` themselves, sorted (for tests and small searches):
/// every set of the shape among `m` candidates that contains one of `minimal`. Walks
/// every set of the shape, so only for small `m` and `n`.
pub fn list_working(minimal: &[Vec<usize>], m: usize, shape: Shape<'_>) -> Vec<Vec<usize>> {
    let (sizes, first): (Vec<usize>, Option<&[usize]>) = match shape {
        Shape::UpTo(n) => ((1..=n).collect(), None),
        Shape::AsEnumerated(n, first) => (vec![n], Some(first)),
    };
    let all: Vec<usize> = (0..m).collect();
    let holds = Holds::new(minimal);
    let mut out = Vec::new();
    let mut q = Vec::new();
    let max = sizes.iter().copied().max().unwrap_or(0);
    subsets(&all, max, 0, &mut q, &mut |r| {
        let sized = sizes.contains(&r.len());
        let meets = first.is_none_or(|f| r.iter().any(|c| f.binary_search(c).is_ok()));
        if sized && meets && holds.test(r) {
            out.push(r.to_vec());
        }
    });
    out.sort();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn binomials() {
        assert_eq!(binomial(5, 2), 10);
        assert_eq!(binomial(816, 2), 332_520);
        assert_eq!(binomial(3, 4), 0);
        assert_eq!(binomial(0, 0), 1);
    }

    #[test]
    fn singles_and_pairs() {
        // Minimal repairs {0} and {1, 2} among 4 candidates, up to 2.
        let minimal = vec![vec![0], vec![1, 2]];
        // {0}, {0,1}, {0,2}, {0,3}, {1,2}.
        assert_eq!(working(&minimal, 4, Shape::UpTo(2)), Some(5));
        // Pairs with one of {2, 3}: {0,2}, {0,3}, {1,2}.
        assert_eq!(
            working(&minimal, 4, Shape::AsEnumerated(2, &[2, 3])),
            Some(3)
        );
    }

    proptest! {
        /// The count from the minimal repairs equals the listed sets, for random
        /// families (not necessarily antichains) and both shapes.
        #[test]
        fn counts_equal_listing(
            m in 1usize..9,
            n in 1usize..4,
            raw in proptest::collection::vec(proptest::collection::btree_set(0usize..9, 1..4), 0..4),
            first_raw in proptest::collection::btree_set(0usize..9, 0..5),
        ) {
            let minimal: Vec<Vec<usize>> = raw
                .into_iter()
                .map(|s| s.into_iter().filter(|&c| c < m).collect::<Vec<_>>())
                .filter(|s: &Vec<usize>| !s.is_empty())
                .collect();
            let first: Vec<usize> = first_raw.into_iter().filter(|&c| c < m).collect();
            for shape in [Shape::UpTo(n), Shape::AsEnumerated(n, &first)] {
                let listed = list_working(&minimal, m, shape).len() as u128;
                prop_assert_eq!(working(&minimal, m, shape), Some(listed));
            }
        }
    }
}
