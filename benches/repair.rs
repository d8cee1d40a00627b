//! Criterion benchmarks of the SAT-guided repair search (without verification, which
//! `taskrepair repair` adds per suggestion): blocks spec 1 (one new skill among 507
//! candidates) and vials spec 6 (pairs among 816 candidates, some ten thousand minimal
//! repairs). Each run builds the repair game and searches to the end.

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::Duration;
use taskrepair::game::SolveOptions;
use taskrepair::repair::{repair, Method, Outcome, Problem, RepairOptions};
use taskrepair::skills::{Predicates, SkillModel};

/// The bundled tasks benchmarked: domain, task, new skills per suggestion.
const TASKS: [(&str, &str, usize); 2] = [("blocks", "unreal1", 1), ("vials", "unreal6", 2)];

fn search(c: &mut Criterion) {
    let mut group = c.benchmark_group("repair");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(20));
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    for (domain, task, n) in TASKS {
        let dir = root.join(domain);
        let model = SkillModel::read_file(&dir.join("ground_truth.skills.json")).expect("model");
        let preds = Predicates::read_file(&dir.join(format!("tasks/{task}.predicates.json")))
            .expect("predicates")
            .predicates;
        let text = std::fs::read_to_string(dir.join(format!("tasks/{task}.structuredslugs")))
            .expect("task");
        let problem = Problem {
            model: &model,
            predicates: &preds,
            task: &text,
            file: task,
        };
        let opts = RepairOptions {
            method: Method::Sat,
            max_new: n,
            not_first: false,
            solve: SolveOptions::default(),
            verify: false,
            max_suggestions: None,
            extra_skills: 2,
        };
        group.bench_function(format!("sat/{task}"), |b| {
            b.iter(|| {
                let out = repair(&problem, &opts, &mut |_| Ok(())).expect("repairs");
                assert!(matches!(out, Outcome::Searched(s) if s.complete));
            })
        });
    }
    group.finish();
}

criterion_group!(benches, search);
criterion_main!(benches);
