use super::model::{ground_truth, symbol};
use super::tasks::{
    expected_repair, predicates_loaded, synthesis_suggestion, task_text, task_text_with_starts,
    tasks, Variant,
};
use super::*;
use crate::check::{check_counter_strategy, check_strategy};
use crate::game::{solve, InitSemantics, Solution, SolveOptions};
use crate::skills::encode::{encode_skills, encode_with_predicates};
use crate::skills::grounding::seeded;
use crate::skills::Outcome;
use crate::spec::Spec;

const BOTH: [InitSemantics; 2] = [InitSemantics::Slugs, InitSemantics::Robotics];

/// Solves `spec` in `sem` with a certificate and checks the certificate independently.
fn solve_checked(spec: &Spec, sem: InitSemantics) -> Solution {
    let opts = SolveOptions {
        semantics: sem,
        strategy: true,
        counter_strategy: true,
        ..SolveOptions::default()
    };
    let sol = solve(spec, &opts).expect("solves");
    if let Some(st) = &sol.strategy {
        check_strategy(spec, st, sem).expect("strategy passes the checker");
    } else if let Some(cs) = &sol.counter_strategy {
        check_counter_strategy(spec, cs, sem).expect("counter-strategy passes the checker");
    } else {
        panic!("no certificate");
    }
    sol
}

/// Encodes a plates task over the location predicates.
fn encode(model: &SkillModel, text: &str, name: &str) -> Result<Spec, crate::skills::EncodeError> {
    encode_with_predicates(model, &predicates_loaded(), text, name)
}

fn spec_for(model: &SkillModel, v: Variant) -> Spec {
    encode(model, &task_text(v), v.name()).expect("encodes")
}

#[test]
fn ground_truth_is_valid_and_round_trips() {
    let m = ground_truth();
    m.validate().expect("valid");
    assert_eq!(SkillModel::from_json(&m.to_json()).expect("reads"), m);
    assert_eq!(m.state_variables, Plates.state_variables());
    let names: Vec<String> = m.skills.iter().map(|s| s.name.clone()).collect();
    assert_eq!(names, Plates.skills());
}

/// Table 1's figures for our model: 6 given skills, 6 partitions, 6 symbols and 31
/// lines in φ_skills (the paper: 6, 7, 9, 35; see `model`'s comment for why).
#[test]
fn table_one_figures() {
    let m = ground_truth();
    let spec = encode_skills(&m).expect("encodes");
    let lines = spec.env_trans.len()
        + spec.sys_trans.len()
        + spec.env_trans_hard.len()
        + spec.sys_trans_hard.len();
    let partitions: usize = m.skills.iter().map(|s| s.partitions.len()).sum();
    assert_eq!(
        (
            m.skills.len(),
            partitions,
            m.symbols.len(),
            m.factors.len(),
            lines
        ),
        (6, 6, 6, 2, 31)
    );
    // Besides the start (at most one symbol per factor, no skill running), no other
    // section is generated.
    let exclusions: usize = (0..m.factors.len())
        .map(|f| m.symbols_of(f).len().saturating_sub(1))
        .sum();
    assert_eq!(
        (spec.env_init.len(), spec.sys_init.len()),
        (exclusions, partitions)
    );
    assert!(spec.env_liveness.is_empty() && spec.sys_liveness.is_empty());
}

#[test]
fn base_is_realizable_and_spec_5_is_not() {
    let m = ground_truth();
    for t in tasks() {
        let v = if t.name == "base" {
            Variant::Base
        } else {
            Variant::Unreal5
        };
        assert_eq!(t.text, task_text(v));
        let spec = encode(&m, &t.text, &t.name).expect("encodes");
        for sem in BOTH {
            let sol = solve_checked(&spec, sem);
            assert_eq!(sol.realizable, t.realizable, "{} in {sem:?}", t.name);
        }
    }
}

/// From every configuration (not only the initial setup) the base task is realizable,
/// spec 5 is not, and spec 5 with the expected repair is.
#[test]
fn answers_hold_from_every_start() {
    let given = ground_truth();
    let repaired = expected_repair().apply(&given);
    for (m, v, expected) in [
        (&given, Variant::Base, true),
        (&given, Variant::Unreal5, false),
        (&repaired, Variant::Unreal5, true),
    ] {
        let spec = encode(m, &task_text_with_starts(v, &worlds()), v.name()).expect("encodes");
        for sem in BOTH {
            assert_eq!(
                solve_checked(&spec, sem).realizable,
                expected,
                "{v:?} {sem:?}"
            );
        }
    }
}

#[test]
fn expected_repair_realizes_spec_5() {
    let base = ground_truth();
    let repaired = expected_repair().apply(&base);
    assert_eq!(repaired.skills.len(), 8);
    repaired.validate().expect("valid");
    let spec = spec_for(&repaired, Variant::Unreal5);
    for sem in BOTH {
        assert!(solve_checked(&spec, sem).realizable, "{sem:?}");
    }
    // Each of the two skills alone is not enough (the paper searched two-skill
    // suggestions for a reason).
    for keep in 0..2 {
        let mut one = expected_repair();
        one.add.remove(1 - keep);
        let spec = spec_for(&one.apply(&base), Variant::Unreal5);
        assert!(
            !solve_checked(&spec, InitSemantics::Slugs).realizable,
            "{keep}"
        );
    }
}

/// The synthesis-based suggestion "realizes" spec 5 only by letting the robot falsify
/// the fairness assumption: with the fairness assumption on green clean → set removed,
/// it no longer does; and from every start (some with blue set) it does not either.
#[test]
fn synthesis_suggestion_is_degenerate() {
    let s = synthesis_suggestion();
    assert!(!s.wanted && s.add.is_empty());
    let m = s.apply(&ground_truth());
    assert_eq!(m.skills.len(), 6);
    let text = task_text(Variant::Unreal5);
    let spec = encode(&m, &text, "unreal5").expect("encodes");
    assert!(solve_checked(&spec, InitSemantics::Slugs).realizable);
    let fairness = "!green_clean_to_set | green_at_set'\n";
    assert!(text.contains(fairness));
    let without = text.replace(fairness, "");
    let spec = encode(&m, &without, "unreal5").expect("encodes");
    assert!(!solve_checked(&spec, InitSemantics::Slugs).realizable);
    let all = task_text_with_starts(Variant::Unreal5, &worlds());
    let spec = encode(&m, &all, "unreal5").expect("encodes");
    assert!(!solve_checked(&spec, InitSemantics::Slugs).realizable);
}

/// The fairness assumptions are needed: without them the clean → set skills may fail
/// forever.
#[test]
fn base_needs_fairness() {
    let m = ground_truth();
    let text = task_text(Variant::Base);
    let start = text.find("[ENV_LIVENESS]").expect("has fairness");
    let end = start + text[start..].find("\n\n").expect("section ends");
    let without = format!("{}{}", &text[..start], &text[end..]);
    let spec = encode(&m, &without, "base").expect("encodes");
    assert!(!solve_checked(&spec, InitSemantics::Slugs).realizable);
}

/// Whether some outcome of a partition allows the symbol sets `pre` → `post`.
fn allowed(outcomes: &[Outcome], m: &SkillModel, pre: &[usize], post: &[usize]) -> bool {
    let idx = |n: &String| m.symbol_index(n).expect("known symbol");
    outcomes.iter().any(|o| {
        o.becomes_true.iter().all(|n| post.contains(&idx(n)))
            && o.becomes_false.iter().all(|n| !post.contains(&idx(n)))
            && o.stay
                .iter()
                .all(|n| pre.contains(&idx(n)) == post.contains(&idx(n)))
    })
}

/// The oracle, the simulator and the model agree: in random worlds the sensed symbols
/// are exactly the world's (one per plate), the model's preconditions allow exactly the
/// oracle's skills, and every execution's sensed outcome is one the model allows.
#[test]
fn simulator_agrees_with_the_model() {
    let m = ground_truth();
    let mut rng = seeded(5);
    let (mut clean_to_set, mut failed) = (0usize, 0usize);
    for _ in 0..2000 {
        let w = Plates.random_world(&mut rng);
        let pre = m.holding(&Plates.observe(&w, &mut rng)).expect("senses");
        let truth: Vec<usize> = (0..2)
            .map(|p| m.symbol_index(&symbol(p, w.at[p])).expect("symbol"))
            .collect();
        assert_eq!(pre, truth, "{w:?}");
        let oracle = Plates.executable(&w);
        for (i, s) in m.skills.iter().enumerate() {
            let part = &s.partitions[0];
            let by_model = part.precondition.iter().any(|c| {
                c.iter()
                    .all(|n| pre.contains(&m.symbol_index(n).expect("symbol")))
            });
            assert_eq!(by_model, oracle[i], "{} in {w:?}", s.name);
        }
        let runnable: Vec<usize> = (0..6).filter(|&i| oracle[i]).collect();
        assert!(!runnable.is_empty(), "some skill runs in {w:?}");
        let k = runnable[rng.gen_range(0..runnable.len())];
        let after = Plates.execute(&w, k, &mut rng);
        assert!(valid(&after));
        let post = m
            .holding(&Plates.observe(&after, &mut rng))
            .expect("senses");
        assert_eq!(post.len(), 2);
        assert!(
            allowed(&m.skills[k].partitions[0].outcomes, &m, &pre, &post),
            "{} from {w:?} to {after:?}",
            SKILLS[k]
        );
        if k.is_multiple_of(3) {
            clean_to_set += 1;
            failed += usize::from(after == w);
        }
    }
    // About 0.15 of the clean → set executions fail (a few hundred of them).
    let rate = failed as f64 / clean_to_set as f64;
    assert!(clean_to_set > 300 && (0.10..0.20).contains(&rate), "{rate}");
}

#[test]
fn oracle_follows_the_paper() {
    let w = |b: u8, g: u8| World { at: vec![b, g] };
    // Green clean → set not while blue is set.
    assert!(executable(&w(CLEAN, CLEAN), 3) && !executable(&w(SET, CLEAN), 3));
    // Green dirty → clean only while blue is set.
    assert!(executable(&w(SET, DIRTY), 5));
    assert!(!executable(&w(CLEAN, DIRTY), 5) && !executable(&w(DIRTY, DIRTY), 5));
    // Blue set → dirty not while green is set.
    assert!(executable(&w(SET, DIRTY), 1) && !executable(&w(SET, SET), 1));
    // Invalid worlds and skills: nothing runs, nothing panics.
    assert!(!executable(&w(CLEAN, CLEAN), 6));
    for bad in [
        World { at: vec![] },
        World { at: vec![3, 0] },
        World { at: vec![0; 3] },
    ] {
        assert!(Plates.executable(&bad).iter().all(|f| !f));
        let mut rng = seeded(1);
        assert_eq!(Plates.execute(&bad, 0, &mut rng), bad);
        assert!(m_holds_nothing(&Plates.observe(&bad, &mut rng)));
    }
}

fn m_holds_nothing(state: &[f64]) -> bool {
    ground_truth().holding(state).expect("senses").is_empty()
}

#[test]
fn runs_are_reproducible() {
    let run = |seed| {
        let mut rng = seeded(seed);
        let w = Plates.random_world(&mut rng);
        let s = Plates.observe(&w, &mut rng);
        let img = Plates.render(&s, &mut rng).expect("renders");
        (w, s, img.to_png())
    };
    assert_eq!(run(11), run(11));
    assert_ne!(run(11).2, run(12).2);
}

#[test]
fn render_has_the_stated_noise_and_shape() {
    let state = Plates.observe(
        &World {
            at: vec![CLEAN, SET],
        },
        &mut seeded(2),
    );
    let mut rng = seeded(3);
    let a = Plates.render(&state, &mut rng).expect("renders");
    let b = Plates.render(&state, &mut rng).expect("renders");
    assert_eq!((a.width, a.height, a.pixels.len()), (120, 72, 120 * 72));
    // Differences of two renders of one state: noise of sd 3·√2 plus a brightness
    // change of at most 12 levels in all.
    let d: Vec<f64> = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .map(|(&x, &y)| f64::from(x) - f64::from(y))
        .collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    let sd = (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / d.len() as f64).sqrt();
    assert!(mean.abs() <= 2.0 * render::BRIGHTNESS, "{mean}");
    assert!((3.9..4.6).contains(&sd), "{sd}");
    // The plates are drawn at their grey levels: the pixel at each centre.
    let at =
        |img: &GrayImage, x: f64, y: f64| f64::from(img.pixels[y as usize * WIDTH + x as usize]);
    let tol = render::BRIGHTNESS + 4.0 * 3.5 * render::NOISE_SD / 3.0;
    assert!((at(&a, state[0], state[1]) - render::BLUE_GREY).abs() < tol);
    assert!((at(&a, state[2], state[3]) - render::GREEN_GREY).abs() < tol);
    assert!(Plates.render(&state[..3], &mut rng).is_none());
    assert!(Plates
        .render(&[f64::NAN, 0.0, 0.0, 0.0], &mut rng)
        .is_none());
    // Plates off the image are simply not drawn.
    assert!(Plates.render(&[-1e9, 1e9, 500.0, -3.0], &mut rng).is_some());
}

/// The images carry each plate's region: class means of 90 training renders per
/// (plate, region) classify 200 fresh renders without an error.
#[test]
fn nearest_mean_recovers_regions_from_pixels() {
    let mut rng = seeded(7);
    let draw = |rng: &mut ChaCha| {
        let w = Plates.random_world(rng);
        let s = Plates.observe(&w, rng);
        (w, Plates.render(&s, rng).expect("renders"))
    };
    let n = WIDTH * HEIGHT;
    let mut sums = vec![vec![vec![0.0f64; n]; 3]; 2];
    let mut counts = [[0usize; 3]; 2];
    for _ in 0..90 {
        let (w, img) = draw(&mut rng);
        for p in 0..2 {
            let r = w.at[p] as usize;
            counts[p][r] += 1;
            for (acc, &v) in sums[p][r].iter_mut().zip(&img.pixels) {
                *acc += f64::from(v);
            }
        }
    }
    for p in 0..2 {
        for r in 0..3 {
            assert!(counts[p][r] > 0);
            let c = counts[p][r] as f64;
            sums[p][r].iter_mut().for_each(|v| *v /= c);
        }
    }
    let mut errors = 0;
    for _ in 0..200 {
        let (w, img) = draw(&mut rng);
        for (p, means) in sums.iter().enumerate() {
            let dist = |r: usize| -> f64 {
                means[r]
                    .iter()
                    .zip(&img.pixels)
                    .map(|(m, &v)| (m - f64::from(v)).powi(2))
                    .sum()
            };
            let best = (0..3)
                .min_by(|&a, &b| dist(a).total_cmp(&dist(b)))
                .expect("three regions");
            errors += usize::from(best != w.at[p] as usize);
        }
    }
    assert_eq!(errors, 0);
}
