//! The encoded tasks of the simulated domains (`tests/data/domains/`, exported with
//! `taskrepair encode` from `datasets/`) get Slugs' answers (`expected.tsv`) under both
//! initial-state semantics, their strategies pass the checker, and they are what a fresh
//! encoding of the bundled model and task gives.

use std::path::Path;
use taskrepair::check::check_strategy;
use taskrepair::game::{solve, InitSemantics, SolveOptions};
use taskrepair::skills::{encode::encode_with_predicates, Predicates, SkillModel};
use taskrepair::spec::{write::to_structuredslugs, Spec};

fn data() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/domains")
}

#[test]
fn domain_specs_agree_with_slugs() {
    let tsv = std::fs::read_to_string(data().join("expected.tsv")).expect("expected.tsv");
    let mut rows = 0;
    for line in tsv.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let c: Vec<&str> = line.split('\t').collect();
        let spec = Spec::read_file(&data().join(c[0])).expect("parses");
        for (semantics, want) in [
            (InitSemantics::Slugs, c[1]),
            (InitSemantics::Robotics, c[2]),
        ] {
            let opts = SolveOptions {
                semantics,
                strategy: true,
                ..SolveOptions::default()
            };
            let sol = solve(&spec, &opts).expect("solves");
            let got = if sol.realizable {
                "realizable"
            } else {
                "unrealizable"
            };
            assert_eq!(got, want, "{} ({semantics:?})", c[0]);
            if let Some(s) = &sol.strategy {
                check_strategy(&spec, s, semantics).expect("strategy checks");
            }
        }
        rows += 1;
    }
    assert_eq!(rows, 9);
}

#[test]
fn domain_specs_are_fresh_encodings_of_the_datasets() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    for (domain, task) in [
        ("blocks", "base"),
        ("blocks", "unreal1"),
        ("blocks", "unreal2"),
        ("blocks", "unreal3"),
        ("blocks", "unreal4"),
        ("plates", "base"),
        ("plates", "unreal5"),
        ("vials", "base"),
        ("vials", "unreal6"),
    ] {
        let dir = root.join(domain);
        let own = dir.join(format!("tasks/{task}.skills.json"));
        let model_file = if own.exists() {
            own
        } else {
            dir.join("ground_truth.skills.json")
        };
        let model = SkillModel::read_file(&model_file).expect("model");
        let pfile = dir.join(format!("tasks/{task}.predicates.json"));
        let preds = if pfile.exists() {
            Predicates::read_file(&pfile)
                .expect("predicates")
                .predicates
        } else {
            Vec::new()
        };
        let tpath = dir.join(format!("tasks/{task}.structuredslugs"));
        let text = std::fs::read_to_string(&tpath).expect("task");
        let spec = encode_with_predicates(&model, &preds, &text, &tpath.display().to_string())
            .expect("encodes");
        let want = std::fs::read_to_string(data().join(format!("{domain}_{task}.structuredslugs")))
            .expect("exported");
        assert!(
            to_structuredslugs(&spec.to_plain()) == want,
            "{domain}/{task}: tests/data/domains is stale; re-export with taskrepair encode"
        );
    }
}
