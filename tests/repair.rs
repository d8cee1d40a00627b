//! Repair by search (`taskrepair::repair`) on the six unrealizable tasks of the bundled
//! domains:
//! - the repair game's sub-game for a set of candidates is the game of the model with
//!   those candidates encoded and explored from scratch (states, choice nodes, edges,
//!   answer);
//! - every expected repair of `expected_repairs.json` is among the suggestions, on the
//!   ground-truth models and on models learned from the bundled data, and it passes the
//!   independent verification;
//! - on specs 1–5 the SAT-guided search and the paper's enumeration agree on the working
//!   combinations; on specs 1–4 its repairs are exactly the single candidates that work,
//!   and on spec 5 up to three new skills (where the SAT solver proposes the tries)
//!   exactly the minimal sets of a brute force over every set of at most three;
//! - monotonicity, on which every cut rests: a set of candidates that works keeps working
//!   with more candidates (proptest, on the tasks' candidates and on small random
//!   models).

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::cell::Cell;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use taskrepair::cli::learn::{learn_dataset, read_dataset, read_dir};
use taskrepair::domains::image::load_task_images;
use taskrepair::domains::{by_name, ExpectedRepair, ModelChange};
use taskrepair::game::graph::explore;
use taskrepair::game::{solve, Graph, SolveOptions};
use taskrepair::learn::ica::PAPER_COMPONENTS;
use taskrepair::learn::{learn, LearnOptions};
use taskrepair::repair::candidates::CandidateSpace;
use taskrepair::repair::count::{list_working, Shape};
use taskrepair::repair::game::{candidate_names, RepairGame};
use taskrepair::repair::suggestion::verify;
use taskrepair::repair::{
    repair, Event, Method, Outcome, Problem, RepairError, RepairOptions, Suggestion, Summary,
};
use taskrepair::skills::compare::compare;
use taskrepair::skills::encode::encode_with_predicates;
use taskrepair::skills::predicates::{ground, Term};
use taskrepair::skills::{Predicate, Predicates, Skill, SkillModel};

/// The six unrealizable tasks: domain, task, the paper's repair size.
const TASKS: [(&str, &str, usize); 6] = [
    ("blocks", "unreal1", 1),
    ("blocks", "unreal2", 1),
    ("blocks", "unreal3", 1),
    ("blocks", "unreal4", 1),
    ("plates", "unreal5", 2),
    ("vials", "unreal6", 2),
];

fn datasets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets")
}

/// A model and a task over it.
struct Case {
    name: String,
    model: SkillModel,
    predicates: Vec<Predicate>,
    task: String,
    n: usize,
}

impl Case {
    fn problem(&self) -> Problem<'_> {
        Problem {
            model: &self.model,
            predicates: &self.predicates,
            task: &self.task,
            file: &self.name,
        }
    }
}

/// Task `task` of `domain` over its bundled model (the task's own `skills.json` where
/// the variant changes the model, else the ground truth).
fn bundled(domain: &str, task: &str, n: usize) -> Case {
    let dir = datasets().join(domain).join("tasks");
    let own = dir.join(format!("{task}.skills.json"));
    let path = if own.exists() {
        own
    } else {
        datasets().join(domain).join("ground_truth.skills.json")
    };
    let model = SkillModel::read_file(&path).expect("model reads");
    let predicates = Predicates::read_file(&dir.join(format!("{task}.predicates.json")))
        .expect("predicates read")
        .predicates;
    let task_text =
        std::fs::read_to_string(dir.join(format!("{task}.structuredslugs"))).expect("task");
    Case {
        name: task.to_string(),
        model,
        predicates,
        task: task_text,
        n,
    }
}

fn bundled_cases() -> Vec<Case> {
    TASKS.iter().map(|&(d, t, n)| bundled(d, t, n)).collect()
}

/// The skills `expected_repairs.json` of `domain` adds for `task`.
fn expected(domain: &str, task: &str) -> Vec<Skill> {
    let text = std::fs::read_to_string(datasets().join(domain).join("expected_repairs.json"))
        .expect("expected repairs");
    let all: Vec<ExpectedRepair> = serde_json::from_str(&text).expect("parse");
    all.into_iter()
        .find(|r| r.task == task)
        .unwrap_or_else(|| panic!("{domain}/{task}: no expected repair"))
        .add
}

/// Options of a search without verification (the tests verify what they pick).
fn options(method: Method, n: usize) -> RepairOptions {
    RepairOptions {
        method,
        max_new: n,
        not_first: false,
        solve: SolveOptions::default(),
        verify: false,
        max_suggestions: None,
        extra_skills: 2,
    }
}

/// Every suggestion and the summary of a complete run.
fn run(case: &Case, opts: &RepairOptions) -> (Vec<Suggestion>, Summary) {
    let mut found = Vec::new();
    let out = repair(&case.problem(), opts, &mut |e| {
        if let Event::Suggestion(s) = e {
            found.push(s.clone());
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("{}: {e}", case.name));
    match out {
        Outcome::Searched(s) => (found, *s),
        Outcome::Realizable => panic!("{}: realizable", case.name),
    }
}

// ---------------------------------------------------------------------------------
// Matching a suggestion against an expected repair.

/// The factor of each symbol of `model`, by name.
fn factor_of(model: &SkillModel) -> HashMap<&str, &str> {
    model
        .symbols
        .iter()
        .map(|s| (s.name.as_str(), s.factor.as_str()))
        .collect()
}

/// Whether some state satisfies a combination of `a` and one of `b`: no factor with
/// two different symbols.
fn overlap(a: &[Vec<String>], b: &[Vec<String>], factor: &HashMap<&str, &str>) -> bool {
    a.iter().any(|x| {
        b.iter().any(|y| {
            x.iter().all(|s| {
                y.iter()
                    .all(|t| s == t || factor.get(s.as_str()) != factor.get(t.as_str()))
            })
        })
    })
}

/// What an outcome does per factor it touches: the symbol that becomes true there, or
/// none (its symbols only become false). Mutual exclusion makes the rest of a factor's
/// symbols false with the one that becomes true, whether the outcome lists them or not.
fn effect<'a>(
    o: &'a taskrepair::skills::Outcome,
    factor: &HashMap<&str, &'a str>,
) -> BTreeMap<&'a str, Option<&'a str>> {
    let mut e = BTreeMap::new();
    for s in &o.becomes_false {
        e.insert(factor[s.as_str()], None);
    }
    for s in &o.becomes_true {
        e.insert(factor[s.as_str()], Some(s.as_str()));
    }
    e
}

/// Whether `got` (a candidate: one partition, one outcome) does what `want` does: the
/// same effect, from preconditions that overlap.
fn same_skill(got: &Skill, want: &Skill, factor: &HashMap<&str, &str>) -> bool {
    let (g, w) = (&got.partitions[0], &want.partitions[0]);
    effect(&g.outcomes[0], factor) == effect(&w.outcomes[0], factor)
        && overlap(&g.precondition, &w.precondition, factor)
}

/// Whether the suggestion's skills can be matched one to one with the expected ones.
fn contains_expected(s: &Suggestion, want: &[Skill], factor: &HashMap<&str, &str>) -> bool {
    fn assign(
        got: &[Skill],
        want: &[Skill],
        used: &mut Vec<bool>,
        f: &HashMap<&str, &str>,
    ) -> bool {
        let Some((w, rest)) = want.split_first() else {
            return true;
        };
        (0..got.len()).any(|i| {
            if used[i] || !same_skill(&got[i], w, f) {
                return false;
            }
            used[i] = true;
            let ok = assign(got, rest, used, f);
            used[i] = false;
            ok
        })
    }
    s.skills.len() == want.len()
        && assign(&s.skills, want, &mut vec![false; s.skills.len()], factor)
}

/// Renames the symbols of `skill` by `rename` (every symbol must have a new name).
fn renamed(skill: &Skill, rename: &dyn Fn(&str) -> String) -> Skill {
    let mut s = skill.clone();
    let all = |v: &mut Vec<String>| v.iter_mut().for_each(|x| *x = rename(x));
    for p in &mut s.partitions {
        p.precondition.iter_mut().for_each(all);
        for o in &mut p.outcomes {
            all(&mut o.becomes_true);
            all(&mut o.becomes_false);
            all(&mut o.stay);
        }
    }
    s
}

/// Runs the SAT search on `case` until a suggestion does what `want` does, then
/// verifies that suggestion from scratch (encode, solve, check); panics when the search
/// ends without one.
fn finds_expected(case: &Case, want: &[Skill]) -> Suggestion {
    let factor = factor_of(&case.model);
    let mut hit: Option<Suggestion> = None;
    let mut seen = 0usize;
    let out = repair(&case.problem(), &options(Method::Sat, case.n), &mut |e| {
        if let Event::Suggestion(s) = e {
            seen += 1;
            if contains_expected(s, want, &factor) {
                hit = Some(s.clone());
                return Err(RepairError::Stopped("found".into()));
            }
        }
        Ok(())
    });
    let Some(s) = hit else {
        panic!(
            "{}: the expected repair is not among {seen} suggestions ({:?})",
            case.name,
            out.map(|o| matches!(o, Outcome::Realizable))
        );
    };
    assert!(matches!(out, Err(RepairError::Stopped(_))));
    let v = verify(
        &case.model,
        &s.skills,
        &case.predicates,
        &case.task,
        &case.name,
        &SolveOptions::default(),
    )
    .unwrap_or_else(|e| panic!("{}: suggestion {} fails: {e}", case.name, s.index));
    assert!(v.strategy_nodes > 0 && v.checked_edges > 0, "{}", case.name);
    eprintln!(
        "{}: expected repair is suggestion {} of {seen} ({:?})",
        case.name, s.index, s.words
    );
    s
}

// ---------------------------------------------------------------------------------
// The sub-game is the encoded game.

/// The candidates of `case` (its own game says where factors have gaps).
fn candidate_space(case: &Case) -> CandidateSpace {
    let own = RepairGame::build(
        &case.model,
        &[],
        &[],
        &case.predicates,
        &case.task,
        &case.name,
        &SolveOptions::default(),
    )
    .expect("own game");
    CandidateSpace::new(&case.model, &own.gaps(&case.model))
}

/// The whole repair game of `case` with every candidate (no covers), and the candidate
/// skills.
fn whole_game(case: &Case) -> (RepairGame, Vec<Skill>) {
    let opts = SolveOptions::default();
    let space = candidate_space(case);
    let names = candidate_names(&case.model, &case.task, space.len());
    let skills: Vec<Skill> = (0..space.len())
        .map(|c| space.skill(&case.model, c, &names[c]))
        .collect();
    let game = RepairGame::build(
        &case.model,
        &skills,
        &[],
        &case.predicates,
        &case.task,
        &case.name,
        &opts,
    )
    .expect("repair game");
    (game, skills)
}

/// A state as the names of its true variables.
type Named = BTreeSet<String>;

/// A game as its states and its choice nodes (state, sorted targets), in names.
fn named_game(g: &Graph, names: &[String]) -> (BTreeSet<Named>, Vec<(Named, Vec<Named>)>) {
    let state = |s: u32| -> Named {
        let words = g.states.get(s);
        (0..names.len())
            .filter(|&i| words[i / 64] >> (i % 64) & 1 == 1)
            .map(|i| names[i].clone())
            .collect()
    };
    let states = (0..g.n_states() as u32).map(state).collect();
    let mut choices: Vec<(Named, Vec<Named>)> = (0..g.n_choices() as u32)
        .map(|c| {
            let mut t: Vec<Named> = g
                .edges(c)
                .map(|e| state(g.entry_target[e as usize]))
                .collect();
            t.sort();
            (state(g.choice_state[c as usize]), t)
        })
        .collect();
    choices.sort();
    (states, choices)
}

fn var_names(spec: &taskrepair::spec::Spec) -> Vec<String> {
    spec.vocab.iter().map(|(_, v)| v.name.clone()).collect()
}

#[test]
fn sub_games_are_the_games_of_the_encoded_specs() {
    for case in bundled_cases() {
        let (game, skills) = whole_game(&case);
        let m = skills.len();
        let whole_names = var_names(&game.spec);
        // A repair (the first the search finds), so that realizable sub-games are
        // compared too.
        let mut works = Vec::new();
        let _ = repair(&case.problem(), &options(Method::Sat, case.n), &mut |e| {
            if let Event::Suggestion(s) = e {
                works = s.candidates.clone();
                return Err(RepairError::Stopped("one".into()));
            }
            Ok(())
        });
        assert!(!works.is_empty(), "{}: a repair", case.name);
        let sets: Vec<Vec<usize>> = vec![
            vec![],
            vec![0],
            vec![m / 2],
            vec![m - 1],
            vec![m / 3, 2 * m / 3],
            works,
        ];
        let mut answers = BTreeSet::new();
        for on in sets {
            let sub = game.sub_game(&on);
            let mut model = case.model.clone();
            model.skills.extend(on.iter().map(|&c| skills[c].clone()));
            let spec = encode_with_predicates(&model, &case.predicates, &case.task, &case.name)
                .expect("encodes");
            let own = explore(&spec, usize::MAX, usize::MAX).expect("explores");
            let what = format!("{} with {on:?}", case.name);
            assert_eq!(
                (
                    sub.graph.n_states(),
                    sub.graph.n_choices(),
                    sub.graph.n_edges()
                ),
                (own.n_states(), own.n_choices(), own.n_edges()),
                "{what}: states, choices, edges"
            );
            // The sub-game's states hold no switched-off candidate, so its names are
            // the names of the encoded spec's true variables.
            assert_eq!(
                named_game(&sub.graph, &whole_names),
                named_game(&own, &var_names(&spec)),
                "{what}: the same states and edges"
            );
            let fresh = solve(&spec, &SolveOptions::default()).expect("solves");
            let answer = game.solve(&on).expect("sub-game solves").realizable;
            assert_eq!(answer, fresh.realizable, "{what}: the answer");
            answers.insert(answer);
        }
        assert_eq!(answers.len(), 2, "{}: both answers compared", case.name);
    }
}

// ---------------------------------------------------------------------------------
// Expected repairs.

#[test]
fn expected_repairs_are_found_on_the_ground_truth_models() {
    for (case, &(domain, task, _)) in bundled_cases().iter().zip(&TASKS) {
        let s = finds_expected(case, &expected(domain, task));
        // Told in the task's predicates, the domain's words.
        let words = s.words.join("; ");
        let place = if domain == "blocks" {
            "green_at_F"
        } else {
            "green_at_"
        };
        assert!(words.contains(place), "{task}: {words}");
    }
}

/// Learned symbols named after the ground truth's: `matched` pairs (learned, truth).
fn translation(pairs: &[(String, String)]) -> impl Fn(&str) -> String + '_ {
    move |truth: &str| {
        pairs
            .iter()
            .find(|(_, t)| t == truth)
            .map(|(l, _)| l.clone())
            .unwrap_or_else(|| panic!("no learned symbol for {truth}"))
    }
}

/// The bundled tasks of a numeric domain on the model learned from its data (each
/// variant's model change applied), and the expected repairs in the learned names.
fn learned_numeric(domain: &str) {
    let d = by_name(domain).expect("domain");
    let data = read_dir(&datasets().join(domain)).expect("dataset reads");
    let learned = learn(&data, &LearnOptions::default()).expect("learns").0;
    let truth = d.ground_truth();
    for &(dom, task, n) in TASKS.iter().filter(|t| t.0 == domain) {
        let model = match d.model_change(task) {
            ModelChange::Unchanged => learned.clone(),
            ModelChange::WithoutSkill(name) => {
                let mut m = learned.clone();
                m.skills.retain(|s| s.name != name);
                m
            }
            ModelChange::WithoutData(name) => {
                let less = data.without_skill(&name).expect("skill in the data");
                learn(&less, &LearnOptions::default()).expect("learns").0
            }
        };
        let pairs = compare(&model, &truth).matched;
        let rename = translation(&pairs);
        let want: Vec<Skill> = expected(dom, task)
            .iter()
            .map(|s| renamed(s, &rename))
            .collect();
        let mut case = bundled(dom, task, n);
        case.model = model;
        finds_expected(&case, &want);
    }
}

#[test]
fn expected_repairs_are_found_on_the_learned_blocks_models() {
    learned_numeric("blocks");
}

#[test]
fn expected_repairs_are_found_on_the_learned_vials_model() {
    learned_numeric("vials");
}

#[test]
fn expected_repair_is_found_on_the_plates_model_learned_from_images() {
    let ds = read_dataset(&datasets().join("plates")).expect("dataset reads");
    let model = learn_dataset(&ds, PAPER_COMPONENTS, &LearnOptions::default(), &|_| {})
        .expect("learns")
        .model;
    let d = by_name("plates").expect("domain");
    let t = d
        .tasks()
        .into_iter()
        .find(|t| t.name == "unreal5")
        .expect("unreal5");
    let mut p = Predicates::from_json(t.predicates.as_deref().expect("predicates")).expect("parse");
    load_task_images(&mut p, &t.images).expect("images load");
    // The learned symbol of each ground-truth symbol `<plate>_<place>`: the symbol the
    // task's predicate `<plate>_at_<place>` grounds to.
    let symbol_of = |truth: &str| -> String {
        let (plate, place) = truth.split_once('_').expect("plate_place");
        let name = format!("{plate}_at_{place}");
        let pred = p
            .predicates
            .iter()
            .find(|q| q.name == name)
            .unwrap_or_else(|| panic!("predicate {name}"));
        let g = ground(&model, pred, &name).expect("grounds");
        // Each example image shows both plates; the predicate's plate is at its place
        // in all of them, the other plate moves: the symbol common to all.
        let one_of = |alt: &Vec<Term>| -> BTreeSet<usize> {
            alt.iter()
                .flat_map(|t| match t {
                    Term::OneOf(s) => s.clone(),
                    Term::NoneOf(_) => Vec::new(),
                })
                .collect()
        };
        let syms = g
            .alternatives
            .iter()
            .map(one_of)
            .reduce(|a, b| &a & &b)
            .unwrap_or_default();
        assert_eq!(syms.len(), 1, "{name} grounds to one symbol: {syms:?}");
        model.symbols[*syms.iter().next().expect("one")]
            .name
            .clone()
    };
    let want: Vec<Skill> = expected("plates", "unreal5")
        .iter()
        .map(|s| renamed(s, &symbol_of))
        .collect();
    let case = Case {
        name: "unreal5".into(),
        model: model.clone(),
        predicates: p.predicates.clone(),
        task: t.text.clone(),
        n: 2,
    };
    let s = finds_expected(&case, &want);
    // Told in the task's predicates, though the model's symbols are numbered.
    let words = s.words.join("; ");
    assert!(
        words.contains("blue_at_dirty") && words.contains("green_at_set"),
        "{words}"
    );
}

// ---------------------------------------------------------------------------------
// SAT against enumeration.

#[test]
fn sat_and_enumeration_agree_on_the_working_combinations() {
    for case in bundled_cases().into_iter().take(5) {
        let (minimal, sat) = run(&case, &options(Method::Sat, case.n));
        let (working, enumerated) = run(&case, &options(Method::Enumerate, case.n));
        assert!(sat.complete && enumerated.complete, "{}", case.name);
        let m = sat.space.candidates;
        let minimal: Vec<Vec<usize>> = minimal.into_iter().map(|s| s.candidates).collect();
        let mut working: Vec<Vec<usize>> = working.into_iter().map(|s| s.candidates).collect();
        working.sort();
        // Every combination the enumeration found has Algorithm 1's shape and holds a
        // minimal repair, and there are as many as the count from the minimal repairs
        // alone: the same sets.
        for w in &working {
            assert_eq!(w.len(), case.n, "{}: {w:?}", case.name);
            assert!(
                minimal.iter().any(|r| r.iter().all(|c| w.contains(c))),
                "{}: {w:?} holds no minimal repair",
                case.name
            );
        }
        assert_eq!(
            sat.working_combinations,
            Some(working.len() as u64),
            "{}",
            case.name
        );
        assert_eq!(enumerated.working_combinations, Some(working.len() as u64));
        assert_eq!(enumerated.progress.tried, enumerated.space.combinations);
        // Where listing is cheap, list them.
        if case.n == 1 {
            let first: Vec<usize> = working.iter().map(|w| w[0]).collect();
            assert_eq!(
                list_working(&minimal, m, Shape::AsEnumerated(1, &first)),
                working,
                "{}",
                case.name
            );
        }
        // Each minimal repair is minimal: no proper subset is a repair found.
        for r in &minimal {
            assert!(
                !minimal
                    .iter()
                    .any(|q| q != r && q.iter().all(|c| r.contains(c))),
                "{}: {r:?}",
                case.name
            );
        }
        eprintln!(
            "{}: {} minimal, {} working of {} combinations; sat {} solves, enumerate {}",
            case.name,
            minimal.len(),
            working.len(),
            enumerated.space.combinations,
            sat.progress.game_solves,
            enumerated.progress.game_solves
        );
    }
}

// ---------------------------------------------------------------------------------
// Monotonicity.

/// Random sets S ⊆ T of candidates: a subset of T, T itself.
fn nested(m: usize, max: usize) -> impl Strategy<Value = (Vec<usize>, Vec<usize>)> {
    proptest::collection::btree_set(0..m, 1..=max).prop_flat_map(|t| {
        let t: Vec<usize> = t.into_iter().collect();
        let k = t.len();
        (proptest::collection::vec(any::<bool>(), k), Just(t)).prop_map(|(keep, t)| {
            let s = t
                .iter()
                .zip(&keep)
                .filter(|(_, &k)| k)
                .map(|(&c, _)| c)
                .collect();
            (s, t)
        })
    })
}

#[test]
fn more_candidates_never_break_a_repair_on_the_six_tasks() {
    for case in bundled_cases() {
        let (game, skills) = whole_game(&case);
        let m = skills.len();
        let mut runner = TestRunner::new(Config {
            cases: 24,
            failure_persistence: None,
            ..Config::default()
        });
        let both = [Cell::new(0usize), Cell::new(0usize)];
        runner
            .run(&nested(m, 40), |(s, t)| {
                let rs = game.solve(&s).expect("solves").realizable;
                let rt = game.solve(&t).expect("solves").realizable;
                both[rt as usize].set(both[rt as usize].get() + 1);
                prop_assert!(!rs || rt, "{}: {s:?} works, {t:?} does not", case.name);
                Ok(())
            })
            .unwrap_or_else(|e| panic!("{e}"));
        eprintln!("{}: supersets realizable {both:?}", case.name);
    }
}

/// A small random model and task: a domain's ground truth with a random handful of its
/// skills, and a task picked by `pick`: start where a kept skill may run, reach a
/// symbol another kept skill makes true again and again, and never enter a third
/// symbol while an input holds.
fn small_model(domain: &str, keep: &[bool], pick: u64) -> Case {
    let mut model =
        SkillModel::read_file(&datasets().join(domain).join("ground_truth.skills.json"))
            .expect("model reads");
    let mut i = 0;
    model.skills.retain(|_| {
        i += 1;
        i == 1 || keep[(i - 1) % keep.len()]
    });
    let part = |j: u64| {
        let skills = &model.skills;
        &skills[((pick >> (16 * j)) % skills.len() as u64) as usize].partitions[0]
    };
    let start = part(0).precondition[0].join(" & ");
    let goal = part(1).outcomes[0].becomes_true[0].clone();
    let avoid = &model.symbols[((pick >> 32) % model.symbols.len() as u64) as usize].name;
    let task = format!(
        "[INPUT]\nu\n[ENV_INIT]\n{start}\n[SYS_TRANS]\nu -> !{avoid}'\n[SYS_LIVENESS]\n{goal}\n"
    );
    Case {
        name: format!("{domain}-random"),
        model,
        predicates: Vec::new(),
        task,
        n: 1,
    }
}

#[test]
fn more_candidates_never_break_a_repair_on_small_random_models() {
    let mut runner = TestRunner::new(Config {
        cases: 32,
        failure_persistence: None,
        ..Config::default()
    });
    let realizable = [Cell::new(0usize), Cell::new(0usize)];
    runner
        .run(
            &(
                prop_oneof![Just("blocks"), Just("plates")],
                proptest::collection::vec(prop::bool::weighted(0.4), 12),
                any::<u64>(),
            ),
            |(domain, keep, pick)| {
                let case = small_model(domain, &keep, pick);
                let space = candidate_space(&case);
                let m = space.len();
                if m == 0 {
                    return Ok(());
                }
                let names = candidate_names(&case.model, &case.task, m);
                // T: the candidates (at most 48 of them, evenly spread), S: a random
                // part of T; each solved from scratch, not in a shared game.
                let t: Vec<usize> = (0..m).step_by(m.div_ceil(48)).collect();
                let s: Vec<usize> = t
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| pick >> (i % 64) & 1 == 1)
                    .map(|(_, &c)| c)
                    .collect();
                let answer = |set: &[usize]| {
                    let mut model = case.model.clone();
                    model
                        .skills
                        .extend(set.iter().map(|&c| space.skill(&case.model, c, &names[c])));
                    let spec =
                        encode_with_predicates(&model, &case.predicates, &case.task, &case.name)
                            .expect("encodes");
                    solve(&spec, &SolveOptions::default())
                        .expect("solves")
                        .realizable
                };
                let (rs, rt) = (answer(&s), answer(&t));
                realizable[rt as usize].set(realizable[rt as usize].get() + 1);
                prop_assert!(!rs || rt, "{domain} {keep:?}: {s:?} works, {t:?} does not");
                Ok(())
            },
        )
        .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("supersets realizable {realizable:?}");
}

// ---------------------------------------------------------------------------------
// The SAT search against brute force, beyond pairs (the SAT solver proposes there).

/// Every set of at most `n` of `m` candidates, smallest first.
fn all_sets(m: usize, n: usize) -> Vec<Vec<usize>> {
    let mut out: Vec<Vec<usize>> = vec![Vec::new()];
    let mut level: Vec<Vec<usize>> = vec![Vec::new()];
    for _ in 0..n {
        let mut next = Vec::new();
        for s in &level {
            for c in s.last().map_or(0, |&l| l + 1)..m {
                let mut t = s.clone();
                t.push(c);
                next.push(t);
            }
        }
        out.extend(next.iter().cloned());
        level = next;
    }
    out
}

#[test]
fn sat_finds_exactly_the_minimal_repairs_of_a_brute_force_up_to_three() {
    let mut case = bundled("plates", "unreal5", 3);
    case.n = 3;
    let (found, summary) = run(&case, &options(Method::Sat, 3));
    assert!(summary.complete);
    let (game, skills) = whole_game(&case);
    assert_eq!(skills.len(), summary.space.candidates);
    // Brute force: every set of at most three solved; the minimal ones are those with
    // no working proper subset.
    let mut working: Vec<Vec<usize>> = Vec::new();
    let mut minimal: BTreeSet<Vec<usize>> = BTreeSet::new();
    for s in all_sets(skills.len(), 3).into_iter().skip(1) {
        if game.solve(&s).expect("solves").realizable {
            if !working.iter().any(|w| w.iter().all(|c| s.contains(c))) {
                minimal.insert(s.clone());
            }
            working.push(s);
        }
    }
    let mut got: BTreeSet<Vec<usize>> = BTreeSet::new();
    for s in &found {
        let mut c = s.candidates.clone();
        c.sort_unstable();
        got.insert(c);
    }
    assert_eq!(got, minimal, "minimal repairs of at most three");
    // Spec 5's minimal repairs are pairs, so the triples the SAT solver proposes must
    // all be refuted or blocked as supersets: the search ends by UNSAT, not by a bound.
    assert_eq!(summary.working_up_to_n, Some(working.len() as u64));
    assert!(
        summary.progress.sat_calls > 1,
        "the SAT solver proposed: {summary:?}"
    );
}

#[test]
fn sat_finds_exactly_the_single_repairs_of_a_brute_force_on_the_blocks_tasks() {
    for case in bundled_cases().into_iter().take(4) {
        let (found, summary) = run(&case, &options(Method::Sat, 1));
        assert!(summary.complete, "{}", case.name);
        let (game, skills) = whole_game(&case);
        let singles: Vec<Vec<usize>> = (0..skills.len())
            .filter(|&c| game.solve(&[c]).expect("solves").realizable)
            .map(|c| vec![c])
            .collect();
        let mut got: Vec<Vec<usize>> = found.into_iter().map(|s| s.candidates).collect();
        got.sort();
        assert_eq!(got, singles, "{}", case.name);
    }
}
