//! Learning from the bundled datasets of the numeric domains (blocks, vials): the
//! learned preconditions agree with the simulator's oracle on fresh random states
//! (issue 6's target: precision and recall at least 0.99 for every skill), and the
//! structure matches the ground truth; with the learned models every task of the domain
//! has its answer (the variants' model changes applied to the learned model: a skill
//! removed, or its data removed before learning) and the base task runs in closed loop.

use std::path::Path;
use taskrepair::check::{check_counter_strategy, check_strategy};
use taskrepair::cli::learn::read_dir;
use taskrepair::domains::{by_name, simulate, Domain, ModelChange, TaskFile};
use taskrepair::game::{solve, InitSemantics, SolveOptions};
use taskrepair::learn::evaluate::agreement;
use taskrepair::learn::{learn, LearnOptions, Transitions};
use taskrepair::skills::compare::compare;
use taskrepair::skills::encode::encode_with_predicates;
use taskrepair::skills::grounding::seeded;
use taskrepair::skills::predicates::{ground, Unmatched};
use taskrepair::skills::{Predicate, Predicates, SkillModel};
use taskrepair::spec::Spec;

/// Fresh states per domain (the issue asks for 10,000; the test's figure is the same).
const FRESH: usize = 10_000;

#[test]
fn learned_blocks_model_matches_the_oracle_and_answers_every_task() {
    check_domain("blocks");
}

#[test]
fn learned_vials_model_matches_the_oracle_and_answers_every_task() {
    check_domain("vials");
}

/// Learns `name` from its bundled dataset and checks structure and preconditions.
fn check_domain(name: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    {
        let d = by_name(name).expect("domain");
        let data = read_dir(&root.join(name)).expect("dataset reads");
        let (model, report) = learn(&data, &LearnOptions::default()).expect("learns");
        let truth = d.ground_truth();
        assert_eq!(
            (report.partitions, model.symbols.len(), model.factors.len()),
            (
                truth.skill_vars().len(),
                truth.symbols.len(),
                truth.factors.len()
            ),
            "{name}: partitions, symbols, factors"
        );
        let mut rng = seeded(99);
        let states: Vec<(Vec<f64>, Vec<bool>)> = (0..FRESH)
            .map(|_| {
                let w = d.random_world(&mut rng);
                (d.observe(&w, &mut rng), d.executable(&w))
            })
            .collect();
        let agree = agreement(&model, &data.skills, &states).expect("evaluates");
        let low_p = agree.iter().map(|a| a.precision()).fold(1.0, f64::min);
        let low_r = agree.iter().map(|a| a.recall()).fold(1.0, f64::min);
        eprintln!(
            "{name}: {FRESH} fresh states, lowest precision {low_p:.4}, lowest recall {low_r:.4}"
        );
        for a in &agree {
            assert!(a.precision() >= 0.99 && a.recall() >= 0.99, "{name}/{a}");
        }
        // Every symbol grounds one object: its factor's variables are one object's axes
        // (for blocks, red's and blue's x and y always change together, so they form one
        // factor; green's axes change apart and each is a factor of its own).
        for sym in &model.symbols {
            let f = model.factor_index(&sym.factor).expect("factor");
            let objects: std::collections::BTreeSet<&str> = model.factors[f]
                .variables
                .iter()
                .map(|v| v.rsplit_once('_').map_or(v.as_str(), |(o, _)| o))
                .collect();
            assert_eq!(objects.len(), 1, "{name}: {} over {objects:?}", sym.name);
        }
        // Every learned symbol is one of the ground truth's (by grounding), and back.
        let c = compare(&model, &truth);
        assert_eq!(
            (c.matched.len(), c.model_only.len(), c.reference_only.len()),
            (truth.symbols.len(), 0, 0),
            "{name}: {c:?}"
        );
        assert!(c.missing_skills.is_empty(), "{name}: {c:?}");
        let changed = tasks_on_the_learned_model(d.as_ref(), &data, &model);
        // Blocks' specs 3 and 4 change the model; vials' tasks do not.
        assert_eq!(changed, if name == "blocks" { 2 } else { 0 }, "{name}");
        simulate_on_the_learned_model(d.as_ref(), &model);
    }
}

/// The model task `t` is posed over, made from the learned `model` (or learned anew from
/// `data` without a skill's transitions).
fn variant(d: &dyn Domain, t: &TaskFile, data: &Transitions, model: &SkillModel) -> SkillModel {
    match d.model_change(&t.name) {
        ModelChange::Unchanged => model.clone(),
        ModelChange::WithoutSkill(name) => {
            let mut m = model.clone();
            let before = m.skills.len();
            m.skills.retain(|s| s.name != name);
            assert_eq!(m.skills.len() + 1, before, "{}: skill {name}", t.name);
            m
        }
        ModelChange::WithoutData(name) => {
            let less = data.without_skill(&name).expect("the skill is in the data");
            learn(&less, &LearnOptions::default()).expect("learns").0
        }
    }
}

fn predicates(t: &TaskFile) -> Vec<Predicate> {
    t.predicates
        .as_deref()
        .map(|p| {
            Predicates::from_json(p)
                .expect("predicates parse")
                .predicates
        })
        .unwrap_or_default()
}

fn encode(model: &SkillModel, t: &TaskFile) -> Spec {
    encode_with_predicates(model, &predicates(t), &t.text, &t.name)
        .unwrap_or_else(|e| panic!("{}: {e}", t.name))
}

/// Every task's answer, under both semantics, on the learned model; strategies and
/// counter-strategies pass the checker.
/// Returns how many tasks changed the model.
fn tasks_on_the_learned_model(d: &dyn Domain, data: &Transitions, model: &SkillModel) -> usize {
    let tasks = d.tasks();
    assert!(tasks.len() >= 2);
    let mut changed = 0;
    for t in &tasks {
        let m = variant(d, t, data, model);
        if d.model_change(&t.name) != ModelChange::Unchanged {
            changed += 1;
        }
        if d.model_change(&t.name) == ModelChange::WithoutData("c_to_b".into()) {
            // Spec 4's model: no symbol for green at B (the base task's predicate for
            // it does not ground, even where unmatched factors may be empty).
            let base = d
                .tasks()
                .into_iter()
                .find(|t| t.name == "base")
                .expect("base");
            let at_b: Predicate = predicates(&base)
                .into_iter()
                .find(|p| p.name == "green_at_B")
                .expect("green_at_B");
            ground(
                &m,
                &Predicate {
                    unmatched: Unmatched::Error,
                    ..at_b
                },
                "green_at_B",
            )
            .expect_err("no symbol for green at B");
            // Exactly the two symbols only c_to_b's effect creates are missing: green's
            // y at B and green's height on the table.
            let c = compare(&m, &d.ground_truth());
            assert_eq!(c.reference_only, ["green_y_B", "green_z_F_G_B"], "{c:?}");
            assert!(c.model_only.is_empty(), "{c:?}");
        }
        let what = format!("{}/{} on the learned model", d.name(), t.name);
        has_answer(&encode(&m, t), t.realizable, &what);
    }
    changed
}

/// `spec` is `realizable` or not under both semantics; its strategy or counter-strategy
/// passes the checker.
fn has_answer(spec: &Spec, realizable: bool, what: &str) {
    for semantics in [InitSemantics::Slugs, InitSemantics::Robotics] {
        let opts = SolveOptions {
            semantics,
            strategy: true,
            counter_strategy: true,
            ..SolveOptions::default()
        };
        let sol = solve(spec, &opts).expect("solves");
        assert_eq!(sol.realizable, realizable, "{what} ({semantics:?})");
        if let Some(s) = &sol.strategy {
            check_strategy(spec, s, semantics).expect("strategy checks");
        }
        if let Some(c) = &sol.counter_strategy {
            check_counter_strategy(spec, c, semantics).expect("counter-strategy checks");
        }
    }
}

/// The base task in closed loop with the learned model sensing the simulator: every goal
/// reached in every run, nothing violated, every sensed state one abstract state.
fn simulate_on_the_learned_model(d: &dyn Domain, model: &SkillModel) {
    let t = d
        .tasks()
        .into_iter()
        .find(|t| t.name == "base")
        .expect("base");
    closed_loop(d, model, &encode(model, &t), 20, 100);
}

/// `runs` runs of `steps` steps of `spec`'s strategy with `model` sensing `d`: every goal
/// reached in every run, no violation, no sensing step matching no symbol or several.
fn closed_loop(d: &dyn Domain, model: &SkillModel, spec: &Spec, runs: usize, steps: usize) {
    let opts = SolveOptions {
        strategy: true,
        ..SolveOptions::default()
    };
    let strategy = solve(spec, &opts)
        .expect("solves")
        .strategy
        .expect("realizable");
    let sim = simulate::SimOptions {
        runs,
        steps,
        seed: 11,
        ..simulate::SimOptions::default()
    };
    let r = simulate::simulate(d, model, spec, &strategy, &sim).expect("runs");
    let tot = &r.total;
    assert_eq!(r.runs_all_goals, runs, "{}: {tot:?}", d.name());
    assert_eq!(
        (
            tot.safety_violations,
            tot.no_symbol_steps,
            tot.ambiguous_steps,
            tot.refused_skills
        ),
        (0, 0, 0, 0),
        "{}",
        d.name()
    );
}

/// Fresh plates states for the camera test; `PLATES_FRESH` overrides (the report's
/// figure is for 10,000).
fn plates_fresh() -> usize {
    std::env::var("PLATES_FRESH")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2_000)
}

/// Plates from the bundled camera images only: the learned model, sensing freshly
/// rendered images through its own projection, agrees with the oracle.
#[test]
fn learned_plates_preconditions_match_the_oracle_on_fresh_images() {
    use taskrepair::cli::learn::{learn_dataset, read_dataset};
    use taskrepair::learn::ica::PAPER_COMPONENTS;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    let ds = read_dataset(&root.join("plates")).expect("dataset reads");
    let learned =
        learn_dataset(&ds, PAPER_COMPONENTS, &LearnOptions::default(), &|_| {}).expect("learns");
    let (model, report) = (&learned.model, &learned.report);
    eprintln!(
        "plates: {} partitions, {} symbols, {} factors",
        report.partitions,
        model.symbols.len(),
        model.factors.len()
    );
    // One partition per given skill; both clean -> set skills have the "nothing moves"
    // outcome (they fail with p 0.15), the others one outcome; one factor per plate with
    // a symbol per region (the ground truth's structure, over image components).
    assert_eq!(report.partitions, ds.data.skills.len());
    for s in &model.skills {
        assert_eq!(s.partitions.len(), 1, "{}", s.name);
        let outcomes = &s.partitions[0].outcomes;
        let nothing: Vec<f64> = outcomes
            .iter()
            .filter(|o| o.becomes_true.is_empty() && o.becomes_false.is_empty())
            .map(|o| o.frequency)
            .collect();
        if s.name.ends_with("clean_to_set") {
            assert_eq!((outcomes.len(), nothing.len()), (2, 1), "{}", s.name);
            assert!(
                nothing[0] > 0.0 && nothing[0] < 0.5,
                "{}: {nothing:?}",
                s.name
            );
        } else {
            assert_eq!((outcomes.len(), nothing.len()), (1, 0), "{}", s.name);
        }
    }
    assert_eq!((model.symbols.len(), model.factors.len()), (6, 2));
    for f in 0..model.factors.len() {
        assert_eq!(model.symbols_of(f).len(), 3, "factor {f}");
    }
    // The target is 5 s on an idle 2-core machine; machines of this kind differ up to
    // 3x in speed and CI may share its cores, so the test allows three times that.
    assert!(
        report.times.total.as_secs_f64() < 15.0,
        "{:?}",
        report.times
    );
    let d = by_name("plates").expect("domain");
    let mut rng = seeded(99);
    let n = plates_fresh();
    let states: Vec<(Vec<f64>, Vec<bool>)> = (0..n)
        .map(|_| {
            let w = d.random_world(&mut rng);
            let latent = d.observe(&w, &mut rng);
            let im = d.render(&latent, &mut rng).expect("renders");
            let x = model
                .sense_image(im.width, im.height, &im.pixels)
                .expect("projects");
            (x, d.executable(&w))
        })
        .collect();
    let agree = agreement(model, &ds.data.skills, &states).expect("evaluates");
    let low_p = agree.iter().map(|a| a.precision()).fold(1.0, f64::min);
    let low_r = agree.iter().map(|a| a.recall()).fold(1.0, f64::min);
    eprintln!("plates: {n} fresh images, lowest precision {low_p:.4}, lowest recall {low_r:.4}");
    for a in &agree {
        eprintln!("  {a}");
    }
    for a in &agree {
        assert!(a.precision() >= 0.99 && a.recall() >= 0.99, "plates/{a}");
    }
}

/// With the model learned from the plates images, the tasks (over location predicates
/// grounded by example images) keep their answers in both semantics, and the base task
/// runs in closed loop, the model sensing rendered images through its projection.
#[test]
fn learned_plates_model_answers_the_tasks_and_runs_in_closed_loop() {
    use taskrepair::cli::learn::{learn_dataset, read_dataset};
    use taskrepair::domains::image::load_task_images;
    use taskrepair::learn::ica::PAPER_COMPONENTS;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets");
    let ds = read_dataset(&root.join("plates")).expect("dataset reads");
    let model = learn_dataset(&ds, PAPER_COMPONENTS, &LearnOptions::default(), &|_| {})
        .expect("learns")
        .model;
    let d = by_name("plates").expect("domain");
    let encode_plates = |t: &TaskFile| -> Spec {
        let mut p =
            Predicates::from_json(t.predicates.as_deref().expect("predicates")).expect("parse");
        load_task_images(&mut p, &t.images).expect("images load");
        encode_with_predicates(&model, &p.predicates, &t.text, &t.name)
            .unwrap_or_else(|e| panic!("{}: {e}", t.name))
    };
    let tasks = d.tasks();
    assert_eq!(tasks.len(), 2);
    for t in &tasks {
        has_answer(
            &encode_plates(t),
            t.realizable,
            &format!("plates/{}", t.name),
        );
    }
    let base = tasks.iter().find(|t| t.name == "base").expect("base");
    closed_loop(d.as_ref(), &model, &encode_plates(base), 10, 60);
}
