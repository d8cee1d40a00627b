//! Criterion benchmarks of synthesis-based repair, one repair call each (the field
//! built, rounds until the first suggestion, no verification): plates spec 5 over its
//! skill model, and the plain spec `stretch` of the repair tool of Pacheck et al.
//! (`../shared/conformance/repair-specs`, skipped where it is not present).

use criterion::{criterion_group, criterion_main, Criterion};
use std::path::Path;
use std::time::Duration;
use taskrepair::game::SolveOptions;
use taskrepair::repair::synthesis::{repair_spec, PlainSpec, SynthesisOptions};
use taskrepair::repair::{repair, Method, Outcome, Problem, RepairOptions};
use taskrepair::skills::{Predicates, SkillModel};
use taskrepair::spec::Spec;

fn one_call(c: &mut Criterion) {
    let mut group = c.benchmark_group("synthesis");
    group
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(5));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("datasets/plates");
    let model = SkillModel::read_file(&dir.join("ground_truth.skills.json")).expect("model");
    let preds = Predicates::read_file(&dir.join("tasks/unreal5.predicates.json"))
        .expect("predicates")
        .predicates;
    let text = std::fs::read_to_string(dir.join("tasks/unreal5.structuredslugs")).expect("task");
    let problem = Problem {
        model: &model,
        predicates: &preds,
        task: &text,
        file: "unreal5",
    };
    let opts = RepairOptions {
        method: Method::Synthesis,
        max_new: 0,
        not_first: false,
        solve: SolveOptions::default(),
        verify: false,
        max_suggestions: Some(1),
        extra_skills: 2,
    };
    group.bench_function("unreal5", |b| {
        b.iter(|| {
            let out = repair(&problem, &opts, &mut |_| Ok(())).expect("repairs");
            assert!(matches!(out, Outcome::Searched(s) if s.suggestions == 1));
        })
    });
    let stretch = root.join("../shared/conformance/repair-specs/stretch/stretch.structuredslugs");
    if stretch.exists() {
        let plain = PlainSpec::new(Spec::read_file(&stretch).expect("spec"));
        let sopts = SynthesisOptions {
            extra_skills: 2,
            max_suggestions: Some(1),
            solve: SolveOptions::default(),
            verify: false,
        };
        group.bench_function("stretch", |b| {
            b.iter(|| {
                let out = repair_spec(&plain, &sopts, &mut |_| Ok(())).expect("repairs");
                assert!(matches!(out, Outcome::Searched(s) if s.suggestions == 1));
            })
        });
    }
    group.finish();
}

criterion_group!(benches, one_call);
criterion_main!(benches);
