//! The classic benchmark families of `benches/classic` (Cinderella–Stepmother, AMBA
//! AHB, GenBuf; written by `taskrepair classic`): the files are exactly what the
//! generators write, and the small instances get Slugs' answers (`expected.tsv`) from
//! both backends under both initial-state semantics, the explicit solver's
//! certificates passing the independent checker.
//!
//! The larger rungs of each ladder take the BDD backend seconds to minutes: they are
//! checked by the ignored test `bdd_whole_ladder_agrees_with_slugs`
//! (`cargo test --release --test classic -- --ignored`) and measured by
//! `taskrepair compare benches/classic` (see `benches/classic/README.md`).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use taskrepair::bdd;
use taskrepair::check::{check_counter_strategy, check_strategy};
use taskrepair::classic;
use taskrepair::game::{self, InitSemantics, SolveOptions};
use taskrepair::spec::Spec;

/// Instances whose reachable game graph is small enough for the explicit solver in
/// well under a second per semantics (a few thousand states at most).
const EXPLICIT: &[&str] = &[
    "cinderella_n3_k1_c3_b2",
    "cinderella_n3_k1_c4_b2",
    "cinderella_n3_k1_c5_b2",
    "genbuf_2",
    "genbuf_3",
];

/// Instances the BDD backend solves in about a second or less per semantics.
const BDD: &[&str] = &[
    "cinderella_n3_k1_c3_b2",
    "cinderella_n3_k1_c4_b2",
    "cinderella_n3_k1_c5_b2",
    "cinderella_n4_k1_c6_b3",
    "amba_2",
    "genbuf_2",
    "genbuf_3",
    "genbuf_4",
];

/// State budget of the explicit runs: the instances of [`EXPLICIT`] stay far below.
const MAX_STATES: usize = 200_000;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/classic")
}

/// One row of `expected.tsv`: the instance's file stem and Slugs' answers.
struct Row {
    name: String,
    slugs: bool,
    robotics: bool,
}

fn realizable(answer: &str, row: &str) -> bool {
    match answer {
        "realizable" => true,
        "unrealizable" => false,
        other => panic!("{row}: unknown Slugs answer `{other}`"),
    }
}

fn rows() -> Vec<Row> {
    let text = std::fs::read_to_string(dir().join("expected.tsv")).expect("expected.tsv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split('\t').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("expected.tsv has no column {name}"))
    };
    let (file, slugs, robotics) = (col("file"), col("slugs"), col("slugs_robotics"));
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let c: Vec<&str> = l.split('\t').collect();
            Row {
                name: c[file]
                    .strip_suffix(".structuredslugs")
                    .unwrap_or_else(|| panic!("{l}: not a .structuredslugs file"))
                    .to_string(),
                slugs: realizable(c[slugs], l),
                robotics: realizable(c[robotics], l),
            }
        })
        .collect()
}

fn row(name: &str) -> Row {
    rows()
        .into_iter()
        .find(|r| r.name == name)
        .unwrap_or_else(|| panic!("{name} has no row in expected.tsv"))
}

fn spec(name: &str) -> Spec {
    Spec::read_file(&dir().join(format!("{name}.structuredslugs")))
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn semantics(r: &Row) -> [(InitSemantics, bool); 2] {
    [
        (InitSemantics::Slugs, r.slugs),
        (InitSemantics::Robotics, r.robotics),
    ]
}

#[test]
fn files_are_the_generators_output() {
    let mut on_disk = BTreeSet::new();
    for entry in std::fs::read_dir(dir()).expect("benches/classic") {
        let path = entry.expect("entry").path();
        let Some(stem) = path
            .file_name()
            .and_then(|n| n.to_str())
            .and_then(|n| n.strip_suffix(".structuredslugs"))
        else {
            continue;
        };
        let text = std::fs::read_to_string(&path).expect("readable");
        let fresh = classic::by_name(stem).unwrap_or_else(|e| panic!("{stem}: {e}"));
        assert!(
            text == fresh.text,
            "{stem} differs from the generator: rerun `taskrepair classic --out benches/classic`"
        );
        on_disk.insert(stem.to_string());
    }
    let mut ladders = BTreeSet::new();
    for family in classic::FAMILIES {
        for inst in classic::ladder(family).expect("ladder") {
            ladders.insert(inst.name);
        }
    }
    assert_eq!(
        on_disk, ladders,
        "benches/classic holds exactly the ladders"
    );
    let in_tsv: BTreeSet<String> = rows().into_iter().map(|r| r.name).collect();
    assert_eq!(in_tsv, ladders, "expected.tsv has one row per instance");
}

/// Every instance reads, and has between 10 and 80 boolean variables (the issue's
/// held-back family has 20 to 50).
#[test]
fn every_instance_reads_with_a_benchmark_size() {
    for r in rows() {
        let bits = spec(&r.name).vocab.len();
        assert!((10..=80).contains(&bits), "{}: {bits} bits", r.name);
    }
}

#[test]
fn small_instances_agree_with_slugs_explicit() {
    let mut failures = Vec::new();
    for name in EXPLICIT {
        let (r, s) = (row(name), spec(name));
        for (sem, expected) in semantics(&r) {
            let opts = SolveOptions {
                semantics: sem,
                max_states: MAX_STATES,
                strategy: true,
                counter_strategy: true,
                ..SolveOptions::default()
            };
            let sol = match game::solve(&s, &opts) {
                Ok(sol) => sol,
                Err(e) => {
                    failures.push(format!("{name} ({sem:?}): {e}"));
                    continue;
                }
            };
            if sol.realizable != expected {
                failures.push(format!(
                    "{name} ({sem:?}): explicit says {}",
                    sol.realizable
                ));
            }
            let checked = match (&sol.strategy, &sol.counter_strategy) {
                (Some(st), _) => check_strategy(&s, st, sem).map_err(|e| e.to_string()),
                (None, Some(cs)) => check_counter_strategy(&s, cs, sem).map_err(|e| e.to_string()),
                (None, None) => Err("no certificate".into()),
            };
            if let Err(e) = checked {
                failures.push(format!("{name} ({sem:?}): {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The BDD backend on `names`, both semantics; fails listing every disagreement.
fn bdd_agrees(names: &[String]) {
    let mut failures = Vec::new();
    for name in names {
        let (r, s) = (row(name), spec(name));
        let started = std::time::Instant::now();
        for (sem, expected) in semantics(&r) {
            let opts = SolveOptions {
                semantics: sem,
                ..SolveOptions::default()
            };
            match bdd::solve(&s, &opts) {
                Ok(sol) if sol.realizable == expected => {}
                Ok(sol) => failures.push(format!("{name} ({sem:?}): bdd says {}", sol.realizable)),
                Err(e) => failures.push(format!("{name} ({sem:?}): bdd: {e}")),
            }
        }
        eprintln!("{name}: bdd {:.2} s", started.elapsed().as_secs_f64());
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn small_instances_agree_with_slugs_bdd() {
    let names: Vec<String> = BDD.iter().map(|n| n.to_string()).collect();
    bdd_agrees(&names);
}

#[test]
fn both_answers_occur_among_the_small_instances() {
    let answers: BTreeSet<bool> = BDD.iter().map(|n| row(n).slugs).collect();
    assert_eq!(
        answers.len(),
        2,
        "the small set must hold realizable and unrealizable"
    );
}

#[test]
#[ignore = "minutes of CPU: run locally"]
fn bdd_whole_ladder_agrees_with_slugs() {
    let names: Vec<String> = rows()
        .into_iter()
        .map(|r| r.name)
        .filter(|n| !BDD.contains(&n.as_str()))
        .collect();
    bdd_agrees(&names);
}
