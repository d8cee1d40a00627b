use super::*;
use crate::check::check_strategy;
use crate::game::{solve, InitSemantics, SolveOptions};
use crate::skills::encode::{encode_skills, encode_with_predicates};
use crate::skills::grounding::seeded;
use crate::skills::{self as skills, Predicates};
use crate::spec::Spec;

fn domains() -> Vec<Box<dyn Domain>> {
    ["blocks", "plates", "vials"]
        .iter()
        .map(|n| by_name(n).expect("known domain"))
        .collect()
}

fn encode_task(model: &SkillModel, t: &TaskFile) -> Spec {
    let preds = match &t.predicates {
        Some(p) => {
            Predicates::from_json(p)
                .expect("predicates parse")
                .predicates
        }
        None => Vec::new(),
    };
    encode_with_predicates(model, &preds, &t.text, &t.name)
        .unwrap_or_else(|e| panic!("{}: {e}\n{}", t.name, t.text))
}

/// Solves under both semantics; when realizable, the strategy passes the checker.
fn answers(spec: &Spec, what: &str) -> [bool; 2] {
    [InitSemantics::Slugs, InitSemantics::Robotics].map(|semantics| {
        let opts = SolveOptions {
            semantics,
            strategy: true,
            ..SolveOptions::default()
        };
        let sol = solve(spec, &opts).unwrap_or_else(|e| panic!("{what}: {e}"));
        if let Some(s) = &sol.strategy {
            check_strategy(spec, s, semantics)
                .unwrap_or_else(|e| panic!("{what} ({semantics:?}): strategy fails: {e}"));
        }
        sol.realizable
    })
}

#[test]
fn domains_ground_truth_shapes() {
    // (domain, given skills, partitions, factors, symbols)
    for (d, want) in domains()
        .iter()
        .zip([(8, 20, 7, 17), (6, 6, 2, 6), (48, 48, 3, 18)])
    {
        let m = d.ground_truth();
        m.validate().expect("valid model");
        let parts = m.skill_vars().len();
        let got = (m.skills.len(), parts, m.factors.len(), m.symbols.len());
        assert_eq!(got, want, "{}", d.name());
        assert_eq!(m.state_variables, d.state_variables());
        let given: Vec<String> = m.skills.iter().map(|s| s.name.clone()).collect();
        assert_eq!(given, d.skills());
        // Every symbol's 5-sd box is disjoint from the others of its factor.
        for f in 0..m.factors.len() {
            let syms = m.symbols_of(f);
            for &a in &syms {
                for &b in &syms {
                    let (ba, bb) = (m.bounds(a), m.bounds(b));
                    let overlap =
                        (0..ba.low.len()).all(|i| ba.low[i] < bb.high[i] && bb.low[i] < ba.high[i]);
                    assert!(
                        a == b || !overlap,
                        "{} overlaps {}",
                        m.symbols[a].name,
                        m.symbols[b].name
                    );
                }
            }
        }
        let spec = encode_skills(&m).expect("encodes");
        let formulas = spec.env_trans.len()
            + spec.sys_trans.len()
            + spec.env_trans_hard.len()
            + spec.sys_trans_hard.len();
        assert_eq!(
            formulas,
            2 * parts + 1 + spec.env_trans_hard.len() + 2 * (parts - 1)
        );
    }
}

#[test]
fn domains_blocks_model_structure() {
    let b = blocks::Blocks::new();
    let m = b.ground_truth();
    let factors: Vec<&str> = m.factors.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        factors,
        ["red_xy", "red_z", "blue_xy", "blue_z", "green_x", "green_y", "green_z"]
    );
    let skill = |n: &str| m.skills.iter().find(|s| s.name == n).expect("skill");
    // The paper's eq. 7: c_to_b needs only green's y at C.
    assert_eq!(
        skill("c_to_b").partitions[0].precondition,
        vec![vec!["green_y_C".to_string()]]
    );
    // Eq. 9: f_to_c slips (only x changes) or lands at C (x, y, z change).
    let f = &skill("f_to_c").partitions[0].outcomes;
    assert_eq!(f.len(), 2);
    assert_eq!(
        f[0].becomes_true,
        ["green_x_G_C_B", "green_y_C", "green_z_C"]
    );
    assert_eq!(f[1].becomes_true, ["green_x_G_C_B"]);
    assert_eq!(f[1].becomes_false, ["green_x_F"]);
    // g_to_c may leave everything as it was.
    let g = &skill("g_to_c").partitions[0].outcomes;
    assert!(g[1].becomes_true.is_empty() && g[1].becomes_false.is_empty());
    for s in ["d_to_a", "e_to_a", "a_to_d", "a_to_e"] {
        assert_eq!(skill(s).partitions.len(), 4, "{s}");
    }
    // Without c_to_b's data: no symbol for green's y at B or green's z on the table,
    // and b_to_f (from B) cannot run.
    let m4 = b.model_without_c_to_b_data();
    m4.validate().expect("valid");
    assert_eq!(m4.symbols.len(), 15);
    assert!(m4.symbol_index("green_y_B").is_none());
    assert!(m4.symbol_index("green_z_F_G_B").is_none());
    let bf = m4
        .skills
        .iter()
        .find(|s| s.name == "b_to_f")
        .expect("b_to_f");
    assert!(bf.partitions[0].precondition.is_empty());
    assert_eq!(b.model_without_c_to_b().skills.len(), 7);
}

#[test]
fn domains_tasks_have_their_answers_and_repairs_fix_them() {
    for d in domains() {
        let repairs = d.expected_repairs();
        for t in d.tasks() {
            let model = d.task_model(&t.name);
            let what = format!("{}/{}", d.name(), t.name);
            let spec = encode_task(&model, &t);
            assert_eq!(answers(&spec, &what), [t.realizable; 2], "{what}");
            if t.realizable {
                continue;
            }
            let r = repairs
                .iter()
                .find(|r| r.task == t.name)
                .unwrap_or_else(|| panic!("{what}: no expected repair"));
            let mut fixed = model.clone();
            fixed.skills.extend(r.add.iter().cloned());
            fixed.validate().expect("repaired model is valid");
            // The repaired skills do not run at the start either.
            let task = t.text.replacen(
                "[SYS_INIT]\n",
                &format!(
                    "[SYS_INIT]\n{}\n",
                    r.add
                        .iter()
                        .map(|s| format!("!{}", s.name))
                        .collect::<Vec<_>>()
                        .join("\n")
                ),
                1,
            );
            let t2 = TaskFile {
                text: task,
                ..t.clone()
            };
            let spec = encode_task(&fixed, &t2);
            assert_eq!(answers(&spec, &what), [true; 2], "{what} repaired");
        }
        assert_eq!(
            repairs.len(),
            d.tasks().iter().filter(|t| !t.realizable).count()
        );
    }
}

#[test]
fn domains_blocks_spec4_task_also_encodes_on_the_full_model() {
    let b = blocks::Blocks::new();
    let t = b
        .tasks()
        .into_iter()
        .find(|t| t.name == "unreal4")
        .expect("task");
    let spec = encode_task(&b.ground_truth(), &t);
    // With c_to_b (and B) back, the same task is realizable.
    assert_eq!(answers(&spec, "unreal4 on the full model"), [true; 2]);
}

/// Sensing after executing an executable skill gives symbols that the model's outcome
/// sets allow, and before it symbols that satisfy the partition's precondition.
#[test]
fn domains_simulators_agree_with_their_models() {
    for d in domains() {
        let m = d.ground_truth();
        let vars = m.skill_vars();
        let mut rng = seeded(11);
        let mut checked = 0;
        for _ in 0..400 {
            let w = d.random_world(&mut rng);
            let pre = m.holding(&d.observe(&w, &mut rng)).expect("state");
            let pn: Vec<&str> = pre.iter().map(|&i| m.symbols[i].name.as_str()).collect();
            for (s, ok) in d.executable(&w).into_iter().enumerate() {
                if !ok {
                    continue;
                }
                let post_w = d.execute(&w, s, &mut rng);
                let post = m.holding(&d.observe(&post_w, &mut rng)).expect("state");
                let names = |ix: &[usize]| -> Vec<&str> {
                    ix.iter().map(|&i| m.symbols[i].name.as_str()).collect()
                };
                let qn = names(&post);
                // Exactly one partition of skill s may run here.
                let runnable: Vec<&skills::SkillVar> = vars
                    .iter()
                    .filter(|v| v.skill == s)
                    .filter(|v| {
                        m.skills[s].partitions[v.partition]
                            .precondition
                            .iter()
                            .any(|c| c.iter().all(|n| pn.contains(&n.as_str())))
                    })
                    .collect();
                assert_eq!(
                    runnable.len(),
                    1,
                    "{} {} in {pn:?}",
                    d.name(),
                    m.skills[s].name
                );
                let part = &m.skills[s].partitions[runnable[0].partition];
                let allowed = part.outcomes.iter().any(|o| {
                    m.symbols.iter().all(|sym| {
                        let n = sym.name.as_str();
                        let now = pn.contains(&n);
                        let next = qn.contains(&n);
                        if o.becomes_true.iter().any(|x| x == n) {
                            next
                        } else if o.becomes_false.iter().any(|x| x == n) {
                            !next
                        } else {
                            now == next
                        }
                    })
                });
                assert!(
                    allowed,
                    "{} {}: {pn:?} -> {qn:?}",
                    d.name(),
                    m.skills[s].name
                );
                checked += 1;
            }
            // And a skill the oracle refuses has no partition whose precondition holds.
            for (s, ok) in d.executable(&w).into_iter().enumerate() {
                if ok {
                    continue;
                }
                let runs = m.skills[s].partitions.iter().any(|p| {
                    p.precondition
                        .iter()
                        .any(|c| c.iter().all(|n| pn.contains(&n.as_str())))
                });
                assert!(!runs, "{} {} runs in {pn:?}", d.name(), m.skills[s].name);
            }
        }
        assert!(checked > 400, "{checked}");
    }
}

#[test]
fn domains_registry() {
    assert!(by_name("nope").is_none());
    for n in names() {
        if let Some(d) = by_name(n) {
            assert_eq!(d.name(), n);
        }
    }
    assert!(names().contains(&"plates"));
}

/// The base tasks in closed loop: every goal reached in every run, no violation, no
/// sensing step matching no symbol or several (the note reports 1,000 runs).
#[test]
fn domains_simulate_base_tasks() {
    for d in domains() {
        let t = d
            .tasks()
            .into_iter()
            .find(|t| t.name == "base")
            .expect("base task");
        let model = d.task_model(&t.name);
        let spec = encode_task(&model, &t);
        for semantics in [InitSemantics::Slugs, InitSemantics::Robotics] {
            let opts = SolveOptions {
                semantics,
                strategy: true,
                ..SolveOptions::default()
            };
            let strategy = solve(&spec, &opts)
                .expect("solves")
                .strategy
                .expect("realizable");
            let sim = simulate::SimOptions {
                runs: 50,
                steps: 100,
                seed: 7,
                trace: true,
                ..simulate::SimOptions::default()
            };
            let r = simulate::simulate(d.as_ref(), &model, &spec, &strategy, &sim).expect("runs");
            assert_eq!(r.runs.len(), 50);
            assert_eq!(r.runs_all_goals, 50, "{}: {:?}", d.name(), r.total);
            let t = &r.total;
            assert_eq!(
                (
                    t.safety_violations,
                    t.no_symbol_steps,
                    t.ambiguous_steps,
                    t.refused_skills
                ),
                (0, 0, 0, 0),
                "{}",
                d.name()
            );
            assert_eq!(t.steps, 50 * 100);
            // The robot really moved: most steps ran a skill, and the user changed its
            // inputs within runs.
            let run = &r.runs[0];
            assert!(run.skills.iter().filter(|s| *s != "-").count() > 20);
            assert!(run.inputs.windows(2).any(|w| w[0] != w[1]));
            let png = draw::run_png(d.as_ref(), run).expect("draws");
            assert!(png.starts_with(b"\x89PNG"));
        }
    }
}

/// A model whose grounding boxes (±1.5 sd) are too narrow for the sensor: sensing matches no
/// symbol, the loop reports it (the counters can fail) and each such run stops there, so
/// no skill runs on a state the model cannot name.
#[test]
fn domains_simulate_reports_bad_sensing() {
    let d = by_name("vials").expect("vials");
    let t = d
        .tasks()
        .into_iter()
        .find(|t| t.name == "base")
        .expect("base");
    let mut model = d.ground_truth();
    for s in &mut model.symbols {
        let (mean, _) = s.grounding.mean_sd();
        s.bounds = Some(crate::skills::Bounds {
            low: mean.iter().map(|m| m - 0.006).collect(),
            high: mean.iter().map(|m| m + 0.006).collect(),
        });
    }
    let spec = encode_task(&model, &t);
    let opts = SolveOptions {
        strategy: true,
        ..SolveOptions::default()
    };
    let strategy = solve(&spec, &opts)
        .expect("solves")
        .strategy
        .expect("realizable");
    let sim = simulate::SimOptions {
        runs: 5,
        steps: 20,
        ..simulate::SimOptions::default()
    };
    let r = simulate::simulate(d.as_ref(), &model, &spec, &strategy, &sim).expect("runs");
    assert!(
        r.total.no_symbol_steps > 0 && r.total.stopped_unknown > 0,
        "{:?}",
        r.total
    );
    for run in &r.runs {
        // A run stops at its first state the model cannot name: one such step each.
        assert_eq!(run.stopped_unknown, run.no_symbol_steps.min(1), "{run:?}");
        assert!(run.no_symbol_steps + run.ambiguous_steps <= 2, "{run:?}");
    }
}

/// A repaired model's new skill, which the simulator was never given, runs as a
/// scripted move: blocks' spec 1 with the expected repair (green from C to F) reaches
/// every goal in closed loop, through scripted moves whose outcomes are all reached,
/// and the trace names the new skill on a step where green moved.
#[test]
fn domains_simulate_runs_suggested_skills_as_scripted_moves() {
    let d = by_name("blocks").expect("blocks");
    let t = d
        .tasks()
        .into_iter()
        .find(|t| t.name == "unreal1")
        .expect("unreal1");
    let repair = d
        .expected_repairs()
        .into_iter()
        .find(|r| r.task == "unreal1")
        .expect("expected repair");
    let mut model = d.task_model("unreal1");
    assert!(repair.add.iter().all(|s| !d.skills().contains(&s.name)));
    model.skills.extend(repair.add.clone());
    let spec = encode_task(&model, &t);
    let opts = SolveOptions {
        strategy: true,
        ..SolveOptions::default()
    };
    let strategy = solve(&spec, &opts)
        .expect("solves")
        .strategy
        .expect("the repaired task is realizable");
    let sim = simulate::SimOptions {
        runs: 10,
        steps: 60,
        trace: true,
        ..simulate::SimOptions::default()
    };
    let r = simulate::simulate(d.as_ref(), &model, &spec, &strategy, &sim).expect("runs");
    assert_eq!(r.runs_all_goals, 10, "{:?}", r.total);
    assert!(r.total.scripted_moves > 0, "{:?}", r.total);
    assert_eq!(r.total.unreachable_moves, 0, "{:?}", r.total);
    assert_eq!(r.total.refused_skills + r.total.safety_violations, 0);
    // The scripted skill is named in the trace, and it moved green.
    let name = &repair.add[0].name;
    let run = r
        .runs
        .iter()
        .find(|run| run.skills.contains(name))
        .expect("a run used the new skill");
    let k = run.skills.iter().position(|s| s == name).expect("step");
    assert_ne!(run.worlds[k].at[2], run.worlds[k + 1].at[2], "green moved");
}
