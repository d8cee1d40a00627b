//! The Cinderella–Stepmother game on bounded buckets: `buckets` buckets of
//! `capacity` stand in a circle; each step the stepmother (environment) pours at most
//! `added` units in all, spread over the buckets as she likes (`x_i`), and Cinderella
//! (system) has chosen beforehand (`e`) the `emptied` adjacent buckets, cyclically
//! from position `e`, that she empties before the pour. Safety only: no bucket may
//! overflow, which the range `0..capacity` of the fill levels `y_i` enforces.

use super::{any_equal, ClassicError, Instance};
use std::fmt::Write;

/// Parameters of one Cinderella–Stepmother instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cinderella {
    /// Number of buckets in the circle (at least 1).
    pub buckets: usize,
    /// Adjacent buckets emptied per step (1 to `buckets`).
    pub emptied: usize,
    /// Capacity of each bucket (at least 1).
    pub capacity: usize,
    /// Units the stepmother pours per step in all.
    pub added: usize,
}

/// `(buckets, emptied, capacity, added)` of `benches/classic`, pairs on both sides of
/// the realizability boundary.
pub(super) const LADDER: &[(usize, usize, usize, usize)] = &[
    (3, 1, 3, 2),
    (3, 1, 4, 2),
    (3, 1, 5, 2),
    (4, 1, 6, 3),
    (4, 1, 8, 3),
    (4, 2, 5, 4),
    (4, 2, 6, 4),
    (5, 2, 6, 4),
    (5, 2, 7, 4),
    (6, 2, 13, 6),
    (6, 2, 14, 6),
    (6, 3, 10, 6),
    (6, 3, 11, 6),
    (5, 3, 12, 9),
    (5, 3, 13, 9),
    (5, 1, 9, 4),
    (7, 2, 10, 6),
];

/// The instance with parameters `p`.
pub fn cinderella(p: &Cinderella) -> Result<Instance, ClassicError> {
    let bad = |reason: &str| ClassicError::BadParameters {
        family: "cinderella",
        reason: reason.to_string(),
    };
    if p.buckets == 0 || p.buckets > 64 {
        return Err(bad("the number of buckets must be 1 to 64"));
    }
    if p.emptied == 0 || p.emptied > p.buckets {
        return Err(bad(
            "the emptied buckets must be 1 to the number of buckets",
        ));
    }
    if p.capacity == 0 || p.capacity > 1 << 16 || p.added > 1 << 16 {
        return Err(bad("capacity must be 1 to 65536, the pour at most 65536"));
    }
    let n = p.buckets;
    let mut t = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(t, "[INPUT]");
    for i in 0..n {
        let _ = writeln!(t, "x{i}:0...{}", p.added);
    }
    let _ = writeln!(t, "\n[OUTPUT]");
    for i in 0..n {
        let _ = writeln!(t, "y{i}:0...{}", p.capacity);
    }
    let _ = writeln!(t, "e:0...{}", n - 1);
    let _ = writeln!(t, "\n[ENV_INIT]");
    for i in 0..n {
        let _ = writeln!(t, "x{i} = 0");
    }
    let pour: Vec<String> = (0..n).map(|i| format!("x{i}'")).collect();
    let _ = writeln!(t, "\n[ENV_TRANS]\n{} <= {}", pour.join(" + "), p.added);
    let _ = writeln!(t, "\n[SYS_INIT]");
    for i in 0..n {
        let _ = writeln!(t, "y{i} = 0");
    }
    let _ = writeln!(t, "\n[SYS_TRANS]");
    for i in 0..n {
        // Bucket i is emptied when the window starting at e covers it: e is one of the
        // `emptied` positions at or before i, counted around the circle.
        let starts: Vec<usize> = (0..p.emptied).map(|d| (i + n - d) % n).collect();
        let covered = any_equal("e", &starts);
        let _ = writeln!(t, "({covered}) -> y{i}' = x{i}'");
        let _ = writeln!(t, "!({covered}) -> y{i}' = y{i} + x{i}'");
    }
    Ok(Instance {
        name: format!(
            "cinderella_n{}_k{}_c{}_b{}",
            p.buckets, p.emptied, p.capacity, p.added
        ),
        text: t,
    })
}
