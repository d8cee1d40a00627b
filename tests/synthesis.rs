//! Synthesis-based repair (`--method synthesis`, paper section 6.2) end to end:
//! - on specs 1–4 a suggestion contains the expected repair (the expected new skill's
//!   transition is one its new skills make); on spec 6 each of the two expected skills'
//!   transitions is in some suggestion (one strategy uses one route, so no single
//!   suggestion holds both); every suggestion reported passes the verification again
//!   here, applied to the model from its JSON form;
//! - spec 5 gives the paper's contrast: its one suggestion is the degenerate one
//!   (green clean-to-set loses its "set" outcome, which breaks the fairness
//!   assumption), while the SAT-guided search finds a repair with two new skills;
//! - the two plain specs of the repair tool of Pacheck et al. (nine_squares, stretch)
//!   get verified suggestions that start where that tool's start and end where they
//!   end, written as spec lines and as a repaired spec that solves realizable.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use taskrepair::domains::ExpectedRepair;
use taskrepair::game::{solve, SolveOptions};
use taskrepair::repair::suggestion::verify_model;
use taskrepair::repair::synthesis::{repair_spec, PlainSpec, SynthesisOptions};
use taskrepair::repair::{
    repair, Event, Method, Outcome, Problem, RepairError, RepairOptions, Suggestion,
};
use taskrepair::skills::{Predicate, Predicates, Skill, SkillModel};
use taskrepair::spec::Spec;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

/// A bundled task: its model (the task's own where it has one), predicates and text.
struct Case {
    name: String,
    model: SkillModel,
    predicates: Vec<Predicate>,
    task: String,
}

fn bundled(domain: &str, task: &str) -> Case {
    let dir = root().join("datasets").join(domain);
    let own = dir.join("tasks").join(format!("{task}.skills.json"));
    let path = if own.exists() {
        own
    } else {
        dir.join("ground_truth.skills.json")
    };
    Case {
        name: task.to_string(),
        model: SkillModel::read_file(&path).expect("model"),
        predicates: Predicates::read_file(&dir.join(format!("tasks/{task}.predicates.json")))
            .expect("predicates")
            .predicates,
        task: std::fs::read_to_string(dir.join(format!("tasks/{task}.structuredslugs")))
            .expect("task"),
    }
}

fn expected(domain: &str, task: &str) -> Vec<Skill> {
    let text = std::fs::read_to_string(
        root()
            .join("datasets")
            .join(domain)
            .join("expected_repairs.json"),
    )
    .expect("expected repairs");
    let all: Vec<ExpectedRepair> = serde_json::from_str(&text).expect("parse");
    all.into_iter()
        .find(|r| r.task == task)
        .expect("expected repair")
        .add
}

fn options(method: Method, max_suggestions: Option<usize>) -> RepairOptions {
    RepairOptions {
        method,
        max_new: 2,
        not_first: false,
        solve: SolveOptions::default(),
        verify: true,
        max_suggestions,
        extra_skills: 2,
    }
}

/// The suggestions of a run until `stop` says so (or the run ends).
fn suggestions(
    case: &Case,
    opts: &RepairOptions,
    stop: &dyn Fn(&Suggestion) -> bool,
) -> Vec<Suggestion> {
    let problem = Problem {
        model: &case.model,
        predicates: &case.predicates,
        task: &case.task,
        file: &case.name,
    };
    let mut found = Vec::new();
    let out = repair(&problem, opts, &mut |e| {
        if let Event::Suggestion(s) = e {
            found.push(s.clone());
            if stop(s) {
                return Err(RepairError::Stopped("found".into()));
            }
        }
        Ok(())
    });
    match out {
        Ok(Outcome::Searched(_)) | Err(RepairError::Stopped(_)) => found,
        Ok(Outcome::Realizable) => panic!("{}: realizable", case.name),
        Err(e) => panic!("{}: {e}", case.name),
    }
}

/// Every (state, next state) a skill's partitions make, as sets of holding symbols: from
/// a precondition combination, an outcome's true symbols added and false ones removed.
fn transitions(skill: &Skill) -> Vec<(BTreeSet<String>, BTreeSet<String>)> {
    let mut out = Vec::new();
    for p in &skill.partitions {
        for combo in &p.precondition {
            let from: BTreeSet<String> = combo.iter().cloned().collect();
            for o in &p.outcomes {
                let mut to = from.clone();
                for n in &o.becomes_false {
                    to.remove(n);
                }
                to.extend(o.becomes_true.iter().cloned());
                out.push((from.clone(), to));
            }
        }
    }
    out
}

/// Whether each skill of `want` has a transition that a new skill of `s` makes from a
/// state where the wanted precondition holds, to the same next state.
fn contains_expected(s: &Suggestion, want: &[Skill]) -> bool {
    let got: Vec<_> = s.skills.iter().flat_map(transitions).collect();
    want.iter().all(|w| {
        w.partitions.iter().any(|p| {
            got.iter().any(|(from, to)| {
                p.precondition
                    .iter()
                    .any(|c| c.iter().all(|n| from.contains(n)))
                    && p.outcomes.iter().any(|o| {
                        let mut next = from.clone();
                        for n in &o.becomes_false {
                            next.remove(n);
                        }
                        next.extend(o.becomes_true.iter().cloned());
                        &next == to
                    })
            })
        })
    })
}

/// Applies `s` to the model from its JSON form and verifies it from scratch.
fn reverified(case: &Case, s: &Suggestion) {
    let json = serde_json::to_string(s).expect("serialize");
    let back: Suggestion = serde_json::from_str(&json).expect("deserialize");
    let model = back.apply_to(&case.model).expect("applies");
    let v = verify_model(
        &model,
        &case.predicates,
        &case.task,
        &case.name,
        &SolveOptions::default(),
        "the suggestion",
    )
    .unwrap_or_else(|e| panic!("{}: suggestion {}: {e}", case.name, s.index));
    assert!(v.strategy_nodes > 0 && v.checked_edges > 0);
}

/// Spec 6: each expected skill's transition is made by some of the first suggestions.
#[test]
fn spec6_expected_skills_among_the_suggestions() {
    let case = bundled("vials", "unreal6");
    let want = expected("vials", "unreal6");
    let found = suggestions(&case, &options(Method::Synthesis, Some(12)), &|_| false);
    for w in &want {
        let hit = found
            .iter()
            .find(|s| contains_expected(s, std::slice::from_ref(w)));
        assert!(
            hit.is_some(),
            "{}: not among {} suggestions",
            w.name,
            found.len()
        );
    }
    for s in &found {
        reverified(&case, s);
    }
}

/// Specs 1–4: among the first few suggestions one contains the expected repair.
#[test]
fn expected_repair_among_the_suggestions() {
    for (domain, task) in [
        ("blocks", "unreal1"),
        ("blocks", "unreal2"),
        ("blocks", "unreal3"),
        ("blocks", "unreal4"),
    ] {
        let case = bundled(domain, task);
        let want = expected(domain, task);
        let found = suggestions(&case, &options(Method::Synthesis, Some(12)), &|s| {
            contains_expected(s, &want)
        });
        let hit = found.iter().find(|s| contains_expected(s, &want));
        let Some(hit) = hit else {
            panic!(
                "{task}: the expected repair is not among {} suggestions",
                found.len()
            );
        };
        assert_eq!(hit.method, "synthesis");
        for s in &found {
            reverified(&case, s);
        }
        eprintln!("{task}: expected repair in suggestion {}", hit.index);
    }
}

/// Spec 5: synthesis only offers the degenerate repair; the search finds two new skills.
#[test]
fn spec5_only_the_degenerate_suggestion() {
    let case = bundled("plates", "unreal5");
    let found = suggestions(&case, &options(Method::Synthesis, None), &|_| false);
    assert_eq!(found.len(), 1, "the paper's one suggestion: {found:?}");
    for s in &found {
        reverified(&case, s);
        let degenerate = s.outcomes_removed.iter().any(|r| {
            r.skill.ends_with("_clean_to_set")
                && r.outcomes
                    .iter()
                    .any(|o| o.becomes_true.iter().any(|n| n.ends_with("_set")))
        });
        assert!(
            degenerate,
            "suggestion {} is not degenerate: {:?}",
            s.index, s.words
        );
    }
    assert_eq!(found[0].outcomes_removed[0].skill, "green_clean_to_set");
    assert!(found[0].skills.is_empty());
    let want = expected("plates", "unreal5");
    assert!(found.iter().all(|s| !contains_expected(s, &want)));
    let sat = suggestions(&case, &options(Method::Sat, Some(1)), &|_| false);
    assert_eq!(sat.len(), 1);
    assert_eq!(sat[0].skills.len(), 2, "{:?}", sat[0].words);
}

/// The plain specs: verified suggestions from the reference tool's start to its end.
#[test]
fn plain_specs_repaired() {
    let dir = root().join("../shared/conformance/repair-specs");
    let cases = [
        (
            "nine_squares/nine_squares_a.structuredslugs",
            "x0 & !x1 & !x2 & y0 & !y1 & !y2",
            "!x0' & !x1' & x2' & !y0' & !y1' & y2'",
        ),
        (
            "stretch/stretch.structuredslugs",
            "!a & !b & !c & d & !aee & !bee & !cee & dee",
            "a' & !b' & !c' & !d' & aee' & !bee' & !cee' & !dee'",
        ),
    ];
    for (file, start, end) in cases {
        let path = dir.join(file);
        if !path.exists() {
            eprintln!("{}: not here, skipped", path.display());
            continue;
        }
        let spec = Spec::read_file(&path).expect("reads");
        assert!(
            !solve(&spec, &SolveOptions::default())
                .expect("solves")
                .realizable
        );
        let opts = SynthesisOptions {
            extra_skills: 2,
            max_suggestions: None,
            solve: SolveOptions::default(),
            verify: true,
        };
        let mut found: Vec<Suggestion> = Vec::new();
        let out = repair_spec(&PlainSpec::new(spec), &opts, &mut |e| {
            if let Event::Suggestion(s) = e {
                found.push(s.clone());
            }
            Ok(())
        })
        .expect("repairs");
        assert!(matches!(out, Outcome::Searched(s) if s.complete));
        assert!(!found.is_empty(), "{file}");
        let reaches = found.iter().any(|s| {
            s.spec_lines
                .iter()
                .any(|l| l.contains(&format!("& {start} ->")))
                && s.spec_lines.iter().any(|l| l.contains(&format!("({end})")))
        });
        assert!(reaches, "{file}: no suggestion from {start} to {end}");
        for s in &found {
            let text = s.repaired_spec.as_deref().expect("repaired spec");
            let repaired = taskrepair::spec::structured::parse(text, file).expect("parses");
            let solved = solve(&repaired, &SolveOptions::default()).expect("solves");
            assert!(solved.realizable, "{file}: suggestion {}", s.index);
        }
    }
}
