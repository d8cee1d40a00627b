//! Criterion benchmarks of the explicit solver on conformance instances: a small and a
//! medium instance of Slugs' benchmark families and of the skill families. Each spec is
//! parsed once; only `game::solve` is timed. Specs that are missing (the conformance
//! folder lives beside the repository, in `../shared/conformance`) are skipped.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::Duration;
use taskrepair::game::{self, SolveOptions};
use taskrepair::spec::Spec;

const CONFORMANCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/conformance");

/// A small and a medium instance of each folder (the medium ones take about a second,
/// so a regression in exploration or in the fixpoint shows without minutes of runs).
const INSTANCES: [(&str, &str); 4] = [
    ("families", "moving_obstacle_8x8_0glitches.structuredslugs"),
    ("families", "moving_obstacle_8x8_1glitches.structuredslugs"),
    ("skill-families", "pickplace_3x5.structuredslugs"),
    ("skill-families", "pickplace_4x8.structuredslugs"),
];

fn solve(c: &mut Criterion) {
    let mut group = c.benchmark_group("solve");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    for (folder, file) in INSTANCES {
        let path = Path::new(CONFORMANCE).join(folder).join(file);
        if !path.is_file() {
            eprintln!("skipping {}: not found", path.display());
            continue;
        }
        let spec = match Spec::read_file(&path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("skipping {file}: {e}");
                continue;
            }
        };
        let opts = SolveOptions::default();
        let name = file.trim_end_matches(".structuredslugs");
        // Serial and on two threads: what the second core brings.
        for threads in [1, 2] {
            let Ok(pool) = rayon::ThreadPoolBuilder::new().num_threads(threads).build() else {
                eprintln!("skipping {threads} threads: no thread pool");
                continue;
            };
            group.bench_function(format!("{name}/{threads}t"), |b| {
                b.iter(|| {
                    pool.install(|| game::solve(&spec, &opts))
                        .expect("solves within the state limit")
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, solve);
criterion_main!(benches);
