use super::encode::{encode, encode_skills};
use super::grounding::seeded;
use super::predicates::Unmatched;
use super::*;
use crate::check::{check_counter_strategy, check_strategy};
use crate::game::{solve, InitSemantics, SolveOptions};
use crate::spec::{spec_equal, structured, write::to_structuredslugs, Section};

/// Two factors (a 2-D one over x, z and a 1-D one over y), four symbols (one a KDE),
/// three skills, one of which (`flip_y`) may fail and leave everything as it was.
const MODEL: &str = r#"{
  "state_variables": ["x", "z", "y"],
  "factors": [
    {"name": "fx", "variables": ["x", "z"]},
    {"name": "fy", "variables": ["y"]}
  ],
  "symbols": [
    {"name": "x0", "factor": "fx",
     "grounding": {"kind": "gaussian", "mean": [0.0, 0.0],
                   "covariance": [[0.0004, 0.0002], [0.0002, 0.0004]]}},
    {"name": "x1", "factor": "fx",
     "grounding": {"kind": "gaussian", "mean": [1.0, 0.0],
                   "covariance": [[0.0004, 0.0], [0.0, 0.0004]]}},
    {"name": "y0", "factor": "fy",
     "grounding": {"kind": "gaussian", "mean": [0.0], "covariance": [[0.0025]]}},
    {"name": "y1", "factor": "fy",
     "grounding": {"kind": "kde", "samples": [[0.98], [1.0], [1.02]], "bandwidth": 0.01}}
  ],
  "skills": [
    {"name": "move_x01", "partitions": [{"precondition": [["x0"]], "outcomes": [
      {"frequency": 1.0, "true": ["x1"], "false": ["x0"], "stay": ["y0", "y1"]}]}]},
    {"name": "move_x10", "partitions": [{"precondition": [["x1"]], "outcomes": [
      {"frequency": 1.0, "true": ["x0"], "false": ["x1"], "stay": ["y0", "y1"]}]}]},
    {"name": "flip_y", "partitions": [{"precondition": [["x1", "y0"]], "outcomes": [
      {"frequency": 0.8, "true": ["y1"], "false": ["y0"], "stay": ["x0", "x1"]},
      {"frequency": 0.2, "true": [], "false": [], "stay": ["x0", "x1", "y0", "y1"]}]}]}
  ]
}"#;

const TASK: &str = "\
[INPUT]
go

[OUTPUT]
lamp

[ENV_INIT]
x0
!x1
y0
!y1

[SYS_TRANS]
lamp' <-> x1'

[ENV_LIVENESS]
go

[SYS_LIVENESS]
x1
x0
";

/// The same task asking for `y1` infinitely often: `flip_y` may fail every time.
fn unreal_task() -> String {
    TASK.replace("x1\nx0\n", "y1\n")
}

/// Eqs. 2–6 for `MODEL` + `TASK`, written out by hand in the encoder's line order.
const EXPECTED: &str = "\
[INPUT]
x0
x1
y0
y1
go

[OUTPUT]
move_x01
move_x10
flip_y
lamp

[ENV_INIT]
x0 -> !x1
y0 -> !y1
x0
!x1
y0
!y1

[SYS_INIT]
!move_x01
!move_x10
!flip_y

[ENV_TRANS]
move_x01 -> (x1' & !x0' & (y0 <-> y0') & (y1 <-> y1'))
move_x10 -> (x0' & !x1' & (y0 <-> y0') & (y1 <-> y1'))
flip_y -> ((y1' & !y0' & (x0 <-> x0') & (x1 <-> x1')) | ((x0 <-> x0') & (x1 <-> x1') & (y0 <-> y0') & (y1 <-> y1')))
(!move_x01 & !move_x10 & !flip_y) -> ((x0 <-> x0') & (x1 <-> x1') & (y0 <-> y0') & (y1 <-> y1'))

[ENV_TRANS_HARD]
x0 -> !x1
x0' -> !x1'
y0 -> !y1
y0' -> !y1'

[SYS_TRANS]
!x0' -> !move_x01'
!x1' -> !move_x10'
!(x1' & y0') -> !flip_y'

[SYS_TRANS_HARD]
move_x01 -> !(move_x10 | flip_y)
move_x10 -> !flip_y
move_x01' -> !(move_x10' | flip_y')
move_x10' -> !flip_y'
lamp' <-> x1'

[ENV_LIVENESS]
go

[SYS_LIVENESS]
x1
x0
";

fn model() -> SkillModel {
    SkillModel::from_json(MODEL).expect("the test model is valid")
}

fn kind_of(text: &str) -> ModelError {
    SkillModel::from_json(text).expect_err("malformed")
}

fn modified(f: impl FnOnce(&mut SkillModel)) -> ModelError {
    let mut m = model();
    f(&mut m);
    m.validate().expect_err("invalid")
}

#[test]
fn skills_json_round_trip() {
    let m = model();
    let text = m.to_json();
    assert_eq!(SkillModel::from_json(&text).expect("reads back"), m);
    // Stable, readable field names.
    for field in [
        "\"state_variables\"",
        "\"factors\"",
        "\"grounding\"",
        "\"kind\": \"kde\"",
        "\"covariance\"",
        "\"precondition\"",
        "\"outcomes\"",
        "\"frequency\"",
        "\"true\"",
        "\"false\"",
        "\"stay\"",
    ] {
        assert!(text.contains(field), "{field} missing in\n{text}");
    }
    // A stored box survives too.
    let mut m2 = m.clone();
    m2.symbols[0].bounds = Some(Bounds {
        low: vec![-0.1, -0.1],
        high: vec![0.1, 0.1],
    });
    assert!(m2.to_json().contains("\"box\""));
    assert_eq!(SkillModel::from_json(&m2.to_json()).expect("reads"), m2);
}

#[test]
fn skills_serde_errors_have_positions() {
    let e = kind_of("{\"state_variables\": [");
    assert!(matches!(e.kind, ModelErrorKind::Syntax(_)), "{e}");
    assert!(e.pos.is_some());

    let e = kind_of(&MODEL.replace(",\n  \"skills\"", ",\n  \"skillz\""));
    assert!(matches!(e.kind, ModelErrorKind::WrongType(_)), "{e}");

    let cut = MODEL.find(",\n  \"skills\"").expect("skills key");
    let e = kind_of(&format!("{}\n}}", &MODEL[..cut]));
    assert_eq!(e.kind, ModelErrorKind::MissingField("skills".into()), "{e}");
    assert!(e.pos.is_some());

    let e = kind_of(&MODEL.replace("\"frequency\": 0.8", "\"frequency\": \"often\""));
    assert!(matches!(e.kind, ModelErrorKind::WrongType(_)), "{e}");
    let (line, _) = e.pos.expect("position");
    let want = MODEL.lines().position(|l| l.contains("0.8")).expect("line") + 1;
    assert_eq!(line, want, "{e}");

    for bad in ["NaN", "Infinity", "-Infinity", "1e999"] {
        let e = kind_of(&MODEL.replace("\"mean\": [0.0]", &format!("\"mean\": [{bad}]")));
        assert_eq!(e.kind, ModelErrorKind::NonFinite, "{bad}: {e}");
        assert!(e.pos.is_some());
    }
    let shown = kind_of("{").to_string();
    assert!(shown.starts_with("1:"), "{shown}");
}

#[test]
fn skills_validation_errors_name_the_json_path() {
    use ModelErrorKind as K;
    let e = modified(|m| m.symbols[2].factor = "fz".into());
    assert_eq!(
        (e.path.as_str(), e.kind),
        ("symbols[2].factor", K::UnknownFactor("fz".into()))
    );
    let e = modified(|m| m.skills[2].partitions[0].precondition[0][1] = "y7".into());
    assert_eq!(e.path, "skills[2].partitions[0].precondition[0][1]");
    assert_eq!(e.kind, K::UnknownSymbol("y7".into()));
    let e = modified(|m| m.skills[0].partitions[0].outcomes[0].stay[1] = "q".into());
    assert_eq!(e.path, "skills[0].partitions[0].outcomes[0].stay[1]");
    assert_eq!(e.kind, K::UnknownSymbol("q".into()));
    let e = modified(|m| m.factors[1].variables[0] = "w".into());
    assert_eq!(
        (e.path.as_str(), e.kind),
        (
            "factors[1].variables[0]",
            K::UnknownStateVariable("w".into())
        )
    );
    let e = modified(|m| m.factors[1].variables[0] = "x".into());
    assert_eq!(e.kind, K::Duplicate("x".into()));
    let e = modified(|m| m.symbols[1].name = "x0".into());
    assert_eq!(
        (e.path.as_str(), e.kind),
        ("symbols[1].name", K::Duplicate("x0".into()))
    );
    let e = modified(|m| m.skills[1].name = "y0".into());
    assert_eq!(e.kind, K::Duplicate("y0".into()));
    let e = modified(|m| m.symbols[0].name = "bad name".into());
    assert!(matches!(e.kind, K::BadName(..)), "{e}");
    let e = modified(|m| {
        m.symbols[0].grounding = Grounding::Gaussian {
            mean: vec![0.0],
            covariance: vec![vec![1.0]],
        }
    });
    assert_eq!(e.path, "symbols[0].grounding.mean");
    assert_eq!(
        e.kind,
        K::Dimension {
            expected: 2,
            found: 1
        }
    );
    let e = modified(|m| {
        m.symbols[1].grounding = Grounding::Gaussian {
            mean: vec![0.0, f64::NAN],
            covariance: vec![vec![1.0, 0.0], vec![0.0, 1.0]],
        }
    });
    assert_eq!(
        (e.path.as_str(), e.kind),
        ("symbols[1].grounding.mean[1]", K::NonFinite)
    );
    let e = modified(|m| {
        m.symbols[1].grounding = Grounding::Gaussian {
            mean: vec![0.0, 0.0],
            covariance: vec![vec![1.0, 2.0], vec![2.0, 1.0]],
        }
    });
    assert_eq!(e.kind, K::NotPositiveDefinite);
    let e = modified(|m| {
        m.symbols[3].grounding = Grounding::Kde {
            samples: vec![vec![1.0]],
            bandwidth: f64::INFINITY,
        }
    });
    assert_eq!(
        (e.path.as_str(), e.kind),
        ("symbols[3].grounding.bandwidth", K::NonFinite)
    );
    let e = modified(|m| m.skills[0].partitions[0].outcomes[0].frequency = 1.5);
    assert!(matches!(e.kind, K::OutOfRange(_)), "{e}");
    let e =
        modified(|m| m.skills[0].partitions[0].precondition[0] = vec!["x0".into(), "x1".into()]);
    assert!(matches!(e.kind, K::Conflict(_)), "{e}");
    let e = modified(|m| m.skills[0].partitions[0].outcomes[0].stay.push("x1".into()));
    assert!(matches!(e.kind, K::Conflict(_)), "{e}");
    let e = modified(|m| m.skills[0].partitions[0].outcomes.clear());
    assert!(matches!(e.kind, K::OutOfRange(_)), "{e}");
    let e = modified(|m| {
        m.symbols[0].bounds = Some(Bounds {
            low: vec![0.0, 1.0],
            high: vec![1.0, 0.5],
        })
    });
    assert_eq!(e.path, "symbols[0].box.low[1]");
    // Through from_json the path is kept and shown.
    let text = MODEL.replace("\"factor\": \"fy\"", "\"factor\": \"nope\"");
    let e = kind_of(&text);
    assert_eq!(e.path, "symbols[2].factor");
    assert!(
        e.to_string()
            .contains("symbols[2].factor: unknown factor `nope`"),
        "{e}"
    );
}

#[test]
fn skills_grounding_queries() {
    let m = model();
    // x, z, y: at x1 (x = 1, z = 0) and y0.
    assert_eq!(m.holding(&[1.0, 0.0, 0.0]).expect("state"), vec![1, 2]);
    assert_eq!(m.holding(&[0.01, -0.01, 1.0]).expect("state"), vec![0, 3]);
    // Between the symbols: nothing holds. 5 sd of x0 along x is 0.1.
    assert_eq!(
        m.holding(&[0.5, 0.0, 0.5]).expect("state"),
        Vec::<usize>::new()
    );
    assert!(m.holds(0, &[0.099, 0.0, 0.0]).expect("state"));
    assert!(!m.holds(0, &[0.101, 0.0, 0.0]).expect("state"));
    // KDE box: mean 1, sd sqrt(var + h^2) = sqrt(0.0008/3 + 0.0001).
    let sd = (0.0008f64 / 3.0 + 0.0001).sqrt();
    let b = m.bounds(3);
    assert!((b.low[0] - (1.0 - 5.0 * sd)).abs() < 1e-12);
    assert!((b.high[0] - (1.0 + 5.0 * sd)).abs() < 1e-12);
    // A stored box wins over the derived one.
    let mut m2 = m.clone();
    m2.symbols[2].bounds = Some(Bounds {
        low: vec![-1.0],
        high: vec![1.0],
    });
    assert!(m2.holds(2, &[0.0, 0.0, 0.9]).expect("state"));
    let e = m.holding(&[0.0, 0.0]).expect_err("short state");
    assert_eq!(
        e.kind,
        ModelErrorKind::Dimension {
            expected: 3,
            found: 2
        }
    );
    let e = m.holding(&[0.0, f64::NAN, 0.0]).expect_err("NaN state");
    assert_eq!(e.kind, ModelErrorKind::NonFinite);
}

#[test]
fn skills_sampling_lands_in_the_box_and_is_deterministic() {
    let m = model();
    for s in 0..m.symbols.len() {
        let mut rng = seeded(7 + s as u64);
        let b = m.bounds(s);
        let draws: Vec<Vec<f64>> = (0..2000).map(|_| m.sample(s, &mut rng)).collect();
        assert!(draws.iter().all(|x| b.contains(x)), "symbol {s}");
        let mut again = seeded(7 + s as u64);
        assert_eq!(m.sample(s, &mut again), draws[0]);
        // The empirical mean is near the fitted one.
        let (mean, sd) = m.symbols[s].grounding.mean_sd();
        for i in 0..mean.len() {
            let avg = draws.iter().map(|x| x[i]).sum::<f64>() / draws.len() as f64;
            assert!(
                (avg - mean[i]).abs() < 0.2 * sd[i] + 1e-9,
                "symbol {s}: {avg} vs {}",
                mean[i]
            );
        }
    }
    // The correlated covariance is reproduced (Cholesky): corr(x, z) = 0.5 for x0.
    let mut rng = seeded(1);
    let d: Vec<Vec<f64>> = (0..4000).map(|_| m.sample(0, &mut rng)).collect();
    let n = d.len() as f64;
    let cov = d.iter().map(|x| x[0] * x[1]).sum::<f64>() / n;
    assert!((cov - 0.0002).abs() < 0.00004, "{cov}");
    // A full state where x1 and y1 hold, the rest taken from the base.
    let st = m
        .sample_state(&[1, 3], &[0.0, 0.0, 0.0], &mut rng)
        .expect("state");
    assert_eq!(m.holding(&st).expect("state"), vec![1, 3]);
}

#[test]
fn skills_encoding_is_eqs_2_to_6() {
    let m = model();
    let spec = encode(&m, TASK, "task.structuredslugs").expect("encodes");
    let want = structured::parse(EXPECTED, "expected").expect("parses");
    for s in Section::FORMULAS {
        let mut a = spec.clone();
        let mut b = want.clone();
        for t in Section::FORMULAS {
            if t != s {
                a.section_mut(t).clear();
                b.section_mut(t).clear();
            }
        }
        assert!(
            spec_equal(&a, &b),
            "section {}:\n{}",
            s.header(),
            to_structuredslugs(&a)
        );
    }
    assert!(spec_equal(&spec, &want));
    // Every generated line is marked so.
    assert!(spec
        .env_trans
        .iter()
        .all(|l| l.origin == crate::spec::Origin::Generated));
}

#[test]
fn skills_encoding_round_trips_through_structuredslugs() {
    let spec = encode(&model(), TASK, "task").expect("encodes");
    let text = to_structuredslugs(&spec);
    let back = structured::parse(&text, "written").expect("reads back");
    assert!(spec_equal(&spec, &back), "{text}");
    let alone = encode_skills(&model()).expect("encodes");
    // Alone, the model still fixes its start: one symbol per factor, no skill running.
    assert!(alone.env_liveness.is_empty() && alone.sys_liveness.is_empty());
    assert_eq!((alone.env_init.len(), alone.sys_init.len()), (2, 3));
    assert_eq!(alone.vocab.n_env(), 4);
    assert_eq!(alone.vocab.n_sys(), 3);
}

fn opts(semantics: InitSemantics) -> SolveOptions {
    SolveOptions {
        semantics,
        strategy: true,
        counter_strategy: true,
        ..SolveOptions::default()
    }
}

#[test]
fn skills_encoded_tasks_solve_and_check() {
    let m = model();
    let real = encode(&m, TASK, "real").expect("encodes");
    let unreal = encode(&m, &unreal_task(), "unreal").expect("encodes");
    for sem in [InitSemantics::Slugs, InitSemantics::Robotics] {
        let sol = solve(&real, &opts(sem)).expect("solves");
        assert!(sol.realizable, "{sem:?}");
        let st = sol.strategy.expect("strategy");
        check_strategy(&real, &st, sem).expect("strategy checks");
        let sol = solve(&unreal, &opts(sem)).expect("solves");
        assert!(!sol.realizable, "{sem:?}");
        let cs = sol.counter_strategy.expect("counter-strategy");
        check_counter_strategy(&unreal, &cs, sem).expect("counter-strategy checks");
        // The hard sections merged (as Slugs reads the file) give the same answers.
        for (s, want) in [(&real, true), (&unreal, false)] {
            assert_eq!(
                solve(&s.to_plain(), &opts(sem)).expect("solves").realizable,
                want
            );
        }
    }
    // Without the failing outcome, y1 is reachable and the second task realizable.
    let mut det = m.clone();
    det.skills[2].partitions[0].outcomes.truncate(1);
    let spec = encode(&det, &unreal_task(), "det").expect("encodes");
    assert!(
        solve(&spec, &opts(InitSemantics::Slugs))
            .expect("solves")
            .realizable
    );
}

#[test]
fn skills_encoding_task_errors() {
    let m = model();
    let e = encode(&m, "[OUTPUT]\nx0\n", "t").expect_err("symbol as output");
    assert!(matches!(e, EncodeError::WrongPlayer { .. }), "{e}");
    let e = encode(&m, "[INPUT]\nflip_y\n", "t").expect_err("skill as input");
    assert!(matches!(e, EncodeError::WrongPlayer { .. }), "{e}");
    // The task may declare symbols itself; an unknown name is the parser's error, with
    // the task's own line number.
    encode(&m, "[INPUT]\nx0\n[SYS_LIVENESS]\nx0\n", "t").expect("fine");
    let e = encode(&m, "[SYS_LIVENESS]\nx0\nnope\n", "t.structuredslugs").expect_err("unknown");
    assert!(e.to_string().starts_with("t.structuredslugs:3:"), "{e}");
    // Skills with several partitions become one variable each.
    let mut m2 = m.clone();
    let p = m2.skills[0].partitions[0].clone();
    m2.skills[0].partitions.push(p);
    let s = encode_skills(&m2).expect("encodes");
    assert!(s.vocab.get("move_x01_0").is_some() && s.vocab.get("move_x01_1").is_some());
}

/// The pick-and-place family of `../shared/tools/skillspec.py` as a skill model: object
/// i has a factor (its x, y), symbol `o{i}_{l}` grounds it at location l, skill
/// `m{i}_{a}_{b}` moves it from a to b when b is free, and the first `fail` skills may
/// fail and leave it at a.
fn pickplace(objects: usize, locations: usize, fail: usize) -> SkillModel {
    let sym = |i: usize, l: usize| format!("o{i}_{l}");
    let mut m = SkillModel {
        state_variables: Vec::new(),
        factors: Vec::new(),
        symbols: Vec::new(),
        skills: Vec::new(),
        projection: None,
    };
    for i in 0..objects {
        let vars = vec![format!("x{i}"), format!("y{i}")];
        m.state_variables.extend(vars.clone());
        m.factors.push(Factor {
            name: format!("object{i}"),
            variables: vars,
        });
        for l in 0..locations {
            m.symbols.push(Symbol {
                name: sym(i, l),
                factor: format!("object{i}"),
                grounding: Grounding::Gaussian {
                    mean: vec![l as f64, 0.0],
                    covariance: vec![vec![0.001, 0.0], vec![0.0, 0.001]],
                },
                bounds: None,
            });
        }
    }
    let mut n = 0;
    for i in 0..objects {
        for a in 0..locations {
            for b in (0..locations).filter(|&b| b != a) {
                // σ_pre: object i at a, every other object somewhere but b.
                let mut combos: Vec<Vec<String>> = vec![vec![sym(i, a)]];
                for j in (0..objects).filter(|&j| j != i) {
                    combos = combos
                        .into_iter()
                        .flat_map(|c| {
                            (0..locations).filter(|&l| l != b).map(move |l| {
                                let mut c = c.clone();
                                c.push(sym(j, l));
                                c
                            })
                        })
                        .collect();
                }
                let others: Vec<String> = (0..objects)
                    .filter(|&j| j != i)
                    .flat_map(|j| (0..locations).map(move |l| sym(j, l)))
                    .collect();
                // Eq. 3: the other symbols of the factor become false.
                let outcome = |to: usize, p: f64| Outcome {
                    frequency: p,
                    becomes_true: vec![sym(i, to)],
                    becomes_false: (0..locations)
                        .filter(|&l| l != to)
                        .map(|l| sym(i, l))
                        .collect(),
                    stay: others.clone(),
                };
                let mut outcomes = vec![outcome(b, 0.9)];
                if n < fail {
                    outcomes.push(outcome(a, 0.1));
                } else {
                    outcomes[0].frequency = 1.0;
                }
                m.skills.push(Skill {
                    name: format!("m{i}_{a}_{b}"),
                    partitions: vec![Partition {
                        precondition: combos,
                        outcomes,
                    }],
                });
                n += 1;
            }
        }
    }
    m
}

#[test]
fn skills_encoding_reproduces_pickplace_2x4() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/skill-families");
    let model = pickplace(2, 4, 2);
    model.validate().expect("valid");
    for (file, unreal, want) in [
        ("pickplace_2x4.structuredslugs", false, true),
        ("pickplace_2x4_unreal.structuredslugs", true, false),
    ] {
        let reference = crate::spec::Spec::read_file(&dir.join(file)).expect("reads");
        // The task part of the reference file: its init, liveness and the extra safety.
        let mut task = String::from("[INPUT]\nreact\n\n[ENV_INIT]\n");
        for i in 0..2 {
            for l in 0..4 {
                task.push_str(&format!("{}o{i}_{l}\n", if l == i { "" } else { "!" }));
            }
        }
        task.push_str("\n[SYS_INIT]\n");
        for s in model.skill_vars() {
            task.push_str(&format!("!{}\n", s.name));
        }
        task.push_str("\n[ENV_LIVENESS]\n!m0_0_1 | o0_1'\n!m0_0_2 | o0_2'\n");
        task.push_str("\n[SYS_LIVENESS]\nreact -> (o0_1 & o1_2)\n!react -> (o0_3 & o1_2)\n");
        if unreal {
            task.push_str("\n[SYS_TRANS]\n!o0_1'\n");
        }
        let ours = encode(&model, &task, "task").expect("encodes");
        for sem in [InitSemantics::Slugs, InitSemantics::Robotics] {
            let a = solve(&ours, &opts(sem)).expect("solves");
            let b = solve(&reference, &opts(sem)).expect("solves");
            assert_eq!(a.realizable, want, "{file} {sem:?}");
            assert_eq!(b.realizable, want, "{file} {sem:?}");
            // Same game: the same reachable states and winning region.
            assert_eq!(a.stats.states, b.stats.states, "{file} {sem:?}");
            assert_eq!(
                a.stats.winning_states, b.stats.winning_states,
                "{file} {sem:?}"
            );
            if want {
                check_strategy(&ours, &a.strategy.expect("strategy"), sem).expect("checks");
            } else {
                let c = a.counter_strategy.expect("counter-strategy");
                check_counter_strategy(&ours, &c, sem).expect("checks");
            }
        }
    }
}

fn pred(name: &str, vars: &[&str], examples: &[&[f64]]) -> Predicate {
    Predicate {
        name: name.into(),
        variables: vars.iter().map(|v| v.to_string()).collect(),
        examples: examples.iter().map(|e| e.to_vec()).collect(),
        unmatched: Unmatched::Error,
        images: Vec::new(),
        loaded: Vec::new(),
    }
}

#[test]
fn skills_predicates_ground_to_symbols() {
    use super::encode::encode_with_predicates;
    use super::predicates::{ground, Term::*};
    let m = model();
    // Over a whole factor, over part of one, over two factors, with two examples.
    let g = ground(&m, &pred("right", &["x", "z"], &[&[1.0, 0.01]]), "p").expect("grounds");
    assert_eq!(g.alternatives, vec![vec![OneOf(vec![1])]]);
    let g = ground(&m, &pred("left", &["x"], &[&[0.02]]), "p").expect("grounds");
    assert_eq!(g.alternatives, vec![vec![OneOf(vec![0])]]);
    let g = ground(
        &m,
        &pred("corner", &["y", "x"], &[&[1.0, 1.0], &[0.0, 0.0]]),
        "p",
    )
    .expect("grounds");
    assert_eq!(
        g.alternatives,
        vec![
            vec![OneOf(vec![1]), OneOf(vec![3])],
            vec![OneOf(vec![0]), OneOf(vec![2])]
        ]
    );
    // Errors.
    let e = ground(&m, &pred("mid", &["x"], &[&[0.5]]), "predicates[0]").expect_err("no symbol");
    assert_eq!(e.path, "predicates[0].examples[0]");
    assert!(matches!(e.kind, ModelErrorKind::Ungrounded(_)), "{e}");
    // Unless the predicate says an unmatched factor means none of its symbols.
    let mut mid = pred("mid", &["x", "z"], &[&[0.5, 0.01]]);
    mid.unmatched = Unmatched::None;
    let g = ground(&m, &mid, "p").expect("grounds");
    assert_eq!(g.alternatives, vec![vec![NoneOf(vec![0, 1])]]);
    let e = ground(&m, &pred("w", &["w"], &[&[0.5]]), "p").expect_err("unknown");
    assert_eq!(e.kind, ModelErrorKind::UnknownStateVariable("w".into()));
    let e = ground(&m, &pred("d", &["x"], &[&[0.5, 1.0]]), "p").expect_err("dimension");
    assert!(matches!(e.kind, ModelErrorKind::Dimension { .. }));
    let e = ground(&m, &pred("n", &["x"], &[&[f64::NAN]]), "p").expect_err("NaN");
    assert_eq!(e.kind, ModelErrorKind::NonFinite);
    let ps = Predicates::from_json(r#"{"predicates": [{"name": "a", "variables": ["x"]}]}"#)
        .expect_err("missing examples");
    assert_eq!(ps.kind, ModelErrorKind::MissingField("examples".into()));

    // A task over predicates encodes like the same task over the symbols they ground to.
    let preds = [
        pred("right", &["x", "z"], &[&[1.0, 0.0]]),
        pred("left", &["x"], &[&[0.0]]),
        pred("up", &["y"], &[&[1.0]]),
    ];
    let over_preds = TASK
        .replace("x1\nx0\n", "right\nleft & !up\n")
        .replace("lamp' <-> x1'", "lamp' <-> right'");
    let over_syms = TASK.replace("x1\nx0\n", "x1\nx0 & !y1\n");
    let a = encode_with_predicates(&m, &preds, &over_preds, "t").expect("encodes");
    let b = encode(&m, &over_syms, "t").expect("encodes");
    assert!(spec_equal(&a, &b), "{}", to_structuredslugs(&a));
    assert!(a.vocab.get("right").is_none());
    assert!(
        solve(&a, &opts(InitSemantics::Slugs))
            .expect("solves")
            .realizable
    );
    // Predicate names may not shadow symbols or be outputs.
    let e =
        encode_with_predicates(&m, &[pred("x0", &["x"], &[&[0.0]])], TASK, "t").expect_err("clash");
    assert!(matches!(e, EncodeError::Duplicate(_)), "{e}");
    let e = encode_with_predicates(&m, &preds, "[OUTPUT]\nright\n", "t").expect_err("output");
    assert!(matches!(e, EncodeError::WrongPlayer { .. }), "{e}");
}

/// A model that senses 2 × 1 images: one component (the first pixel), two symbols.
fn camera_model() -> SkillModel {
    let text = r#"{
 "state_variables": ["c0"],
 "factors": [{"name": "f", "variables": ["c0"]}],
 "symbols": [
  {"name": "lo", "factor": "f", "grounding": {"kind": "gaussian", "mean": [0.0], "covariance": [[0.01]]}},
  {"name": "hi", "factor": "f", "grounding": {"kind": "gaussian", "mean": [10.0], "covariance": [[0.01]]}}
 ],
 "skills": [],
 "projection": {"width": 2, "height": 1, "mean": [0.0, 0.0], "rows": [[1.0, 0.0]], "scale": [1.0]}
}"#;
    SkillModel::from_json(text).expect("the camera model is valid")
}

fn image(pixels: &[u8]) -> predicates::ExampleImage {
    predicates::ExampleImage {
        width: pixels.len(),
        height: 1,
        pixels: pixels.to_vec(),
    }
}

#[test]
fn a_projection_senses_images_and_survives_json() {
    let m = camera_model();
    assert_eq!(m.sense_image(2, 1, &[10, 200]).expect("senses"), vec![10.0]);
    assert!(m.sense_image(1, 2, &[10, 200]).is_err(), "size is checked");
    let back = SkillModel::from_json(&m.to_json()).expect("round trip");
    assert_eq!(back, m);
    // A model over measured states has no projection and says so.
    assert!(model().sense_image(2, 1, &[0, 0]).is_err());
    let mut bad = m.clone();
    if let Some(p) = bad.projection.as_mut() {
        p.scale[0] = -1.0;
    }
    let e = bad.validate().expect_err("negative scale");
    assert_eq!(e.path, "projection.scale[0]");
}

#[test]
fn image_predicates_ground_through_the_projection() {
    let m = camera_model();
    let mut p = Predicates::new(vec![Predicate {
        images: vec!["a.png".into(), "sub/b.png".into()],
        ..pred("at_hi", &["x"], &[&[1.0]])
    }]);
    let mut load = |name: &str| match name {
        "a.png" => Ok(image(&[10, 0])),
        "sub/b.png" => Ok(image(&[10, 90])),
        _ => Err("missing".to_string()),
    };
    p.load_images(&mut load).expect("loads");
    let g = predicates::ground(&m, &p.predicates[0], "predicates[0]").expect("grounds");
    // Both images project into `hi`; the alternatives are merged.
    let hi = m.symbol_index("hi").expect("hi");
    assert_eq!(
        g.alternatives,
        vec![vec![predicates::Term::OneOf(vec![hi])]]
    );
    // The value example is for models over measured states; here it is not read (the
    // variable `x` is not one of the model's).
    let mut none = p.predicates[0].clone();
    none.images.clear();
    none.loaded.clear();
    let e = predicates::ground(&m, &none, "predicates[0]").expect_err("needs images");
    assert_eq!(e.path, "predicates[0].images");
    let mut unloaded = p.predicates[0].clone();
    unloaded.loaded.clear();
    assert!(predicates::ground(&m, &unloaded, "predicates[0]").is_err());
    let mut far = p.predicates[0].clone();
    far.loaded[1] = image(&[50, 0]);
    let e = predicates::ground(&m, &far, "predicates[0]").expect_err("no symbol at 50");
    assert_eq!(e.path, "predicates[0].images[1]");
    let mut small = p.predicates[0].clone();
    small.loaded[0] = image(&[10]);
    let e = predicates::ground(&m, &small, "predicates[0]").expect_err("wrong size");
    assert_eq!(e.path, "predicates[0].images[0]");
    // Names must stay inside the folder, and a loader's failure names the image.
    for bad in ["../a.png", "/tmp/a.png", ""] {
        let mut q = Predicates::new(vec![Predicate {
            images: vec![bad.into()],
            ..pred("p", &["x"], &[&[1.0]])
        }]);
        let e = q.load_images(&mut load).expect_err(bad);
        assert_eq!(e.path, "predicates[0].images[0]", "{bad}");
    }
    let mut q = Predicates::new(vec![Predicate {
        images: vec!["c.png".into()],
        ..pred("p", &["x"], &[&[1.0]])
    }]);
    let e = q.load_images(&mut load).expect_err("missing");
    assert!(e.to_string().contains("missing"), "{e}");
    // A model over measured states cannot use a predicate given by images only.
    let only_images = Predicate {
        examples: Vec::new(),
        ..p.predicates[0].clone()
    };
    let e = predicates::ground(&model(), &only_images, "predicates[0]").expect_err("no values");
    assert_eq!(e.path, "predicates[0].examples");
}

/// A given skill split into partitions may be named in the task: the name means "one of
/// its partitions runs", now or next.
#[test]
fn skills_encoding_reads_a_partitioned_skill_name_as_any_partition() {
    let mut m = model();
    let flip = m
        .skills
        .iter_mut()
        .find(|s| s.name == "flip_y")
        .expect("flip_y");
    let again = flip.partitions[0].clone();
    flip.partitions.push(again);
    let task = "[SYS_TRANS]\nflip_y' -> x1'\n\n[SYS_LIVENESS]\n!flip_y\n";
    let spec = encode(&m, task, "task").expect("encodes");
    assert!(
        spec.vocab.get("flip_y").is_none(),
        "not a variable of its own"
    );
    let text = to_structuredslugs(&spec);
    assert!(text.contains("flip_y_0' | flip_y_1'"), "{text}");
    assert!(text.contains("!(flip_y_0 | flip_y_1)"), "{text}");
}
