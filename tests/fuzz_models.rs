//! Fuzzing of the skill-model and predicate readers (`skills.json`, `predicates.json`)
//! and of what runs on whatever they accept (validation, encoding to a spec, the JSON
//! writer, grounding queries and sampling): random bytes, JSON token soup and mutations
//! of the bundled models and of the malformed corpus (`tests/malformed-skills/`).
//! Nothing may panic; every error must name a line and column inside the input;
//! accepted models must round-trip through `to_json` and encode.
//!
//! The CI-sized run takes a few seconds; the long run is ignored by default:
//! `FUZZ_CASES=200000 cargo test --release --test fuzz_models -- --ignored`.

mod common;

use common::fuzz::{long_run_cases, no_panic, runner, seed_files};
use common::mutate::{apply, mutation};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;
use std::time::Instant;

/// Inputs accepted as models so far: the fuzzer must reach the code behind the reader.
static ACCEPTED: AtomicU64 = AtomicU64::new(0);
use taskrepair::skills::encode::{encode_skills, encode_with_predicates};
use taskrepair::skills::{grounding::seeded, ModelError, Predicates, SkillModel};

/// JSON fragments the soup and the token insertions draw from.
const TOKENS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "\"name\"",
    "\"factor\"",
    "\"factors\"",
    "\"symbols\"",
    "\"skills\"",
    "\"state_variables\"",
    "\"variables\"",
    "\"grounding\"",
    "\"kind\"",
    "\"gaussian\"",
    "\"kde\"",
    "\"mean\"",
    "\"covariance\"",
    "\"samples\"",
    "\"bandwidth\"",
    "\"box\"",
    "\"low\"",
    "\"high\"",
    "\"partitions\"",
    "\"precondition\"",
    "\"outcomes\"",
    "\"frequency\"",
    "\"true\"",
    "\"false\"",
    "\"stay\"",
    "\"predicates\"",
    "\"examples\"",
    "\"x\"",
    "\"y\"",
    "\"fx\"",
    "\"x0\"",
    "0",
    "1",
    "-1",
    "0.5",
    "1e308",
    "1e400",
    "-0",
    "NaN",
    "Infinity",
    "null",
    "true",
    "false",
    "\"\\u0000\"",
    "\"\\ud800\"",
    "\n",
    " ",
    "\r\n",
    "\u{feff}",
    "é",
];

/// The contents of some files.
type Files = Vec<Vec<u8>>;

/// Valid models and predicates bundled in `datasets/`, and the malformed corpus.
fn seeds() -> &'static (Files, Files) {
    static SEEDS: OnceLock<(Files, Files)> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let read = |dir: &str| {
            let mut v = Vec::new();
            seed_files(&root.join(dir), &["json"], 64 << 10, &mut v);
            v.iter()
                .map(|p| std::fs::read(p).expect("read seed"))
                .collect::<Vec<_>>()
        };
        (read("datasets"), read("tests/malformed-skills"))
    })
}

/// Checks that an error names a line and column inside `text`, and a short message.
fn check_error(e: &ModelError, text: &str) -> Result<(), TestCaseError> {
    let shown = e.to_string();
    prop_assert!(shown.len() < 2000, "message of {} bytes", shown.len());
    let Some((line, col)) = e.pos else {
        return Err(TestCaseError::fail(format!("no position: {shown}")));
    };
    let lines = text.split('\n').count();
    prop_assert!(
        line >= 1 && line <= lines,
        "line {} of {}: {}",
        line,
        lines,
        shown
    );
    prop_assert!(col >= 1, "{}", shown);
    Ok(())
}

/// A small task over the toy model's names, so that predicates have a task to enter.
const TASK: &str = "[INPUT]\ngo\n\n[OUTPUT]\nlamp\n\n[SYS_LIVENESS]\nlamp\n";

/// Reads `bytes` as a model and as predicates; exercises whatever is accepted.
fn exercise(bytes: &[u8]) -> Result<(), TestCaseError> {
    no_panic(bytes, || -> Result<(), TestCaseError> {
        let Ok(text) = std::str::from_utf8(bytes) else {
            return Ok(());
        };
        match SkillModel::from_json(text) {
            Err(e) => check_error(&e, text)?,
            Ok(model) => {
                ACCEPTED.fetch_add(1, Ordering::Relaxed);
                let again = SkillModel::from_json(&model.to_json());
                prop_assert_eq!(again.as_ref().ok(), Some(&model), "round trip");
                // Encoding a validated model cannot fail on the model; it may only
                // reject names the spec reserves.
                let _ = encode_skills(&model);
                let mut rng = seeded(1);
                let state: Vec<f64> = vec![0.0; model.state_variables.len()];
                let _ = model.holding(&state);
                for s in 0..model.symbols.len().min(8) {
                    let x = model.sample_state(&[s], &state, &mut rng);
                    if let Ok(x) = x {
                        prop_assert!(
                            model.holds(s, &x).unwrap_or(false),
                            "a sample of symbol {} is outside its grounding",
                            s
                        );
                    }
                }
            }
        }
        match Predicates::from_json(text) {
            Err(e) => check_error(&e, text)?,
            Ok(p) => {
                let toy = toy_model();
                let _ = encode_with_predicates(toy, &p.predicates, TASK, "task");
            }
        }
        Ok(())
    })
}

fn toy_model() -> &'static SkillModel {
    static TOY: OnceLock<SkillModel> = OnceLock::new();
    TOY.get_or_init(|| {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        SkillModel::read_file(&root.join("datasets/examples/skills_toy/skills.json"))
            .expect("the toy model is valid")
    })
}

fn token_soup() -> impl Strategy<Value = Vec<u8>> {
    proptest::collection::vec(0..TOKENS.len(), 0..150).prop_map(|ix| {
        ix.iter()
            .map(|&i| TOKENS[i])
            .collect::<String>()
            .into_bytes()
    })
}

fn mutated(list: &'static [Vec<u8>]) -> impl Strategy<Value = Vec<u8>> {
    (
        0..list.len(),
        proptest::collection::vec(mutation(TOKENS.len()), 1..6),
    )
        .prop_map(move |(i, ms)| ms.iter().fold(list[i].clone(), |b, m| apply(b, m, TOKENS)))
}

/// An edit of a parsed JSON document: node `at` (in pre-order) is replaced, removed from
/// its parent, or duplicated within it. Keeps the text valid JSON, so the edits reach
/// validation, encoding and sampling rather than the syntax checks.
#[derive(Clone, Debug)]
enum ValueEdit {
    Number(usize, f64),
    Text(usize, usize),
    Remove(usize),
    Duplicate(usize),
}

fn value_edit() -> impl Strategy<Value = ValueEdit> {
    let numbers = prop_oneof![
        Just(0.0),
        Just(-1.0),
        Just(1e-300),
        Just(1e300),
        Just(0.5),
        Just(2.0),
        -10.0..10.0f64
    ];
    prop_oneof![
        (any::<usize>(), numbers).prop_map(|(a, x)| ValueEdit::Number(a, x)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| ValueEdit::Text(a, b)),
        any::<usize>().prop_map(ValueEdit::Remove),
        any::<usize>().prop_map(ValueEdit::Duplicate),
    ]
}

/// Pre-order count of the nodes of `v`.
fn nodes(v: &serde_json::Value) -> usize {
    1 + match v {
        serde_json::Value::Array(a) => a.iter().map(nodes).sum(),
        serde_json::Value::Object(o) => o.values().map(nodes).sum(),
        _ => 0,
    }
}

/// Every string in `v`, in pre-order.
fn strings(v: &serde_json::Value, out: &mut Vec<String>) {
    match v {
        serde_json::Value::String(s) => out.push(s.clone()),
        serde_json::Value::Array(a) => a.iter().for_each(|x| strings(x, out)),
        serde_json::Value::Object(o) => o.values().for_each(|x| strings(x, out)),
        _ => {}
    }
}

/// Applies `e` to node `*k` of `v` (counting down in pre-order); returns true when done.
fn edit_at(v: &mut serde_json::Value, k: &mut usize, e: &ValueEdit, texts: &[String]) -> bool {
    use serde_json::Value;
    // Removal and duplication act on a child of a container, so look one level down.
    let children = match v {
        Value::Array(a) => a.len(),
        Value::Object(o) => o.len(),
        _ => 0,
    };
    for c in 0..children {
        *k = k.saturating_sub(1);
        let hit = *k == 0;
        if hit && matches!(e, ValueEdit::Remove(_) | ValueEdit::Duplicate(_)) {
            match v {
                Value::Array(a) => {
                    if matches!(e, ValueEdit::Remove(_)) {
                        a.remove(c);
                    } else {
                        let x = a[c].clone();
                        a.insert(c, x);
                    }
                }
                Value::Object(o) => {
                    if matches!(e, ValueEdit::Remove(_)) {
                        let key = o.keys().nth(c).cloned().unwrap_or_default();
                        o.remove(&key);
                    }
                }
                _ => {}
            }
            return true;
        }
        let child = match v {
            Value::Array(a) => &mut a[c],
            Value::Object(o) => match o.values_mut().nth(c) {
                Some(x) => x,
                None => return true,
            },
            _ => return true,
        };
        if hit {
            match (e, &mut *child) {
                (ValueEdit::Number(_, x), Value::Number(_) | Value::Null | Value::Bool(_)) => {
                    if let Some(n) = serde_json::Number::from_f64(*x) {
                        *child = Value::Number(n);
                    }
                }
                (ValueEdit::Text(_, t), Value::String(s)) if !texts.is_empty() => {
                    *s = texts[t % texts.len()].clone();
                }
                _ => {}
            }
            return true;
        }
        if edit_at(child, k, e, texts) {
            return true;
        }
    }
    false
}

/// A bundled model or predicates file with value-level edits.
fn value_mutated(list: &'static [Vec<u8>]) -> impl Strategy<Value = Vec<u8>> {
    (0..list.len(), proptest::collection::vec(value_edit(), 1..4)).prop_map(move |(i, es)| {
        let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(&list[i]) else {
            return list[i].clone();
        };
        let mut texts = Vec::new();
        strings(&v, &mut texts);
        for e in &es {
            let n = nodes(&v);
            let at = match e {
                ValueEdit::Number(a, _) | ValueEdit::Text(a, _) => *a,
                ValueEdit::Remove(a) | ValueEdit::Duplicate(a) => *a,
            };
            let mut k = at % n.max(1) + 1;
            edit_at(&mut v, &mut k, e, &texts);
        }
        serde_json::to_vec_pretty(&v).unwrap_or_default()
    })
}

/// Runs the fuzzers with `cases` cases each; returns the total.
fn fuzz(cases: u32) -> u64 {
    let (valid, bad) = seeds();
    assert!(
        valid.len() >= 2 && bad.len() >= 40,
        "{} and {} seeds",
        valid.len(),
        bad.len()
    );
    runner(cases)
        .run(&proptest::collection::vec(any::<u8>(), 0..400), |b| {
            exercise(&b)
        })
        .unwrap_or_else(|e| panic!("random bytes: {e}"));
    runner(cases)
        .run(&token_soup(), |b| exercise(&b))
        .unwrap_or_else(|e| panic!("token soup: {e}"));
    runner(cases)
        .run(
            &prop_oneof![2 => mutated(valid), 1 => mutated(bad), 3 => value_mutated(valid)],
            |b| exercise(&b),
        )
        .unwrap_or_else(|e| panic!("mutated seeds: {e}"));
    3 * cases as u64
}

#[test]
fn fuzz_models_ci() {
    let t = Instant::now();
    let n = fuzz(1500);
    let accepted = ACCEPTED.load(Ordering::Relaxed);
    eprintln!(
        "fuzz_models_ci: {n} cases in {:.1} s, {accepted} accepted as models",
        t.elapsed().as_secs_f64()
    );
    assert!(
        accepted >= 50,
        "only {accepted} mutated inputs were valid models"
    );
}

#[test]
#[ignore = "long run: FUZZ_CASES=N cargo test --release --test fuzz_models -- --ignored"]
fn fuzz_models_long() {
    let cases = long_run_cases();
    let t = Instant::now();
    let n = fuzz(cases);
    eprintln!(
        "fuzz_models_long: {n} cases in {:.1} s",
        t.elapsed().as_secs_f64()
    );
}
