//! The learner on a synthetic two-block world whose true abstraction is known.
//!
//! Block r moves between P (0, 0), Q (0.2, 0) and R (0.2, 0.2); block g between U
//! (0.5, 0) and V (0.5, 0.2). Skills: `r-p-to-q` (P→Q, changes x only), `r-q-to-r` (Q→R,
//! changes y only, and only while g is at U), `r-back` (R→P, changes x and y, but fails
//! with probability 0.3 and leaves everything as it was) and `g-toggle` (always
//! executable: U→V from U and V→U from V, the same skill with an effect that depends on
//! the start, so it must split into two partitions). Observations carry Gaussian noise
//! of sd 0.004. The true model has 5 partitions, 3 factors ({r_x}, {r_y}, {g_y}; g_x
//! never changes) and 6 symbols (r_x ∈ {0, 0.2}, r_y ∈ {0, 0.2}, g_y ∈ {0, 0.2}).

use super::*;
use crate::game::{solve, InitSemantics, SolveOptions};
use crate::skills::encode::{encode, encode_skills};
use crate::skills::grounding::seeded;
use crate::skills::ChaCha;
use rand::Rng;

const R_AT: [[f64; 2]; 3] = [[0.0, 0.0], [0.2, 0.0], [0.2, 0.2]];
const G_AT: [[f64; 2]; 2] = [[0.5, 0.0], [0.5, 0.2]];
const NOISE: f64 = 0.004;
const SKILLS: [&str; 4] = ["r-p-to-q", "r-q-to-r", "r-back", "g-toggle"];

/// A configuration: (r's location 0..3, g's location 0..2).
type World = (usize, usize);

/// The oracle: which skills are executable.
fn executable(w: World) -> Vec<bool> {
    vec![w.0 == 0, w.0 == 1 && w.1 == 0, w.0 == 2, true]
}

fn execute(w: World, skill: usize, rng: &mut ChaCha) -> World {
    match skill {
        0 => (1, w.1),
        1 => (2, w.1),
        2 if rng.gen::<f64>() < 0.7 => (0, w.1),
        2 => w,
        _ => (w.0, 1 - w.1),
    }
}

fn normal(rng: &mut ChaCha) -> f64 {
    let u: f64 = 1.0 - rng.gen::<f64>();
    let v: f64 = rng.gen::<f64>();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

fn observe(w: World, rng: &mut ChaCha) -> Vec<f64> {
    let exact = [R_AT[w.0][0], R_AT[w.0][1], G_AT[w.1][0], G_AT[w.1][1]];
    exact.iter().map(|x| x + NOISE * normal(rng)).collect()
}

fn random_world(rng: &mut ChaCha) -> World {
    (rng.gen_range(0..3), rng.gen_range(0..2))
}

/// Data collection as in the paper's 7.3: from a random start, repeatedly pick one
/// executable skill uniformly; restart every 20 steps.
fn collect(episodes: usize, seed: u64) -> Transitions {
    let mut rng = seeded(seed);
    let mut rows = Vec::new();
    for _ in 0..episodes {
        let mut w = random_world(&mut rng);
        for _ in 0..20 {
            let ex = executable(w);
            let choices: Vec<usize> = (0..SKILLS.len()).filter(|&a| ex[a]).collect();
            let skill = choices[rng.gen_range(0..choices.len())];
            let pre = observe(w, &mut rng);
            let next = execute(w, skill, &mut rng);
            rows.push(Row {
                pre,
                skill,
                post: observe(next, &mut rng),
                executable: ex,
            });
            w = next;
        }
    }
    Transitions {
        state_variables: ["r_x", "r_y", "g_x", "g_y"].map(String::from).to_vec(),
        skills: SKILLS.map(String::from).to_vec(),
        rows,
    }
}

fn learned() -> (SkillModel, LearnReport) {
    learn(&collect(15, 7), &LearnOptions::default()).expect("learns")
}

/// Whether the learned model lets skill `name` (any partition) run in `state`.
fn model_allows(m: &SkillModel, skill: usize, state: &[f64]) -> bool {
    let holding: Vec<String> = m
        .holding(state)
        .expect("state fits")
        .into_iter()
        .map(|s| m.symbols[s].name.clone())
        .collect();
    m.skills[skill].partitions.iter().any(|p| {
        p.precondition
            .iter()
            .any(|c| c.iter().all(|s| holding.contains(s)))
    })
}

#[test]
fn learn_recovers_the_toy_abstraction() {
    let (m, report) = learned();
    assert_eq!(report.transitions, 300);
    assert_eq!(report.given_skills, 4);
    assert_eq!(report.factors, 3, "{:?}", m.factors);
    assert_eq!(report.symbols, 6, "{:#?}", m.symbols);
    assert_eq!(report.partitions, 5, "{}", m.to_json());
    let factor_vars: Vec<Vec<String>> = m.factors.iter().map(|f| f.variables.clone()).collect();
    assert_eq!(
        factor_vars,
        vec![
            vec!["r_x".to_string()],
            vec!["r_y".into()],
            vec!["g_y".into()]
        ]
    );
    // Every symbol grounds one true location value on its axis, each value once.
    let mut found: Vec<(String, i64)> = m
        .symbols
        .iter()
        .map(|s| {
            let (mean, _) = s.grounding.mean_sd();
            (s.factor.clone(), (mean[0] * 10.0).round() as i64)
        })
        .collect();
    found.sort();
    let want: Vec<(String, i64)> = [
        ("g_y", 0),
        ("g_y", 2),
        ("r_x", 0),
        ("r_x", 2),
        ("r_y", 0),
        ("r_y", 2),
    ]
    .iter()
    .map(|(f, v)| (f.to_string(), *v))
    .collect();
    assert_eq!(found, want);
    // Spec-safe names: `-` became `_`; g-toggle split by its start.
    let names: Vec<String> = m.skill_vars().into_iter().map(|v| v.name).collect();
    assert_eq!(
        names,
        ["r_p_to_q", "r_q_to_r", "r_back", "g_toggle_0", "g_toggle_1"].map(String::from)
    );
    // r-back: one partition, two outcomes (moved / nothing moved) with frequencies near
    // 0.7 and 0.3; the failure keeps every symbol.
    let back = &m.skills[2].partitions;
    assert_eq!(back.len(), 1);
    let outs = &back[0].outcomes;
    assert_eq!(outs.len(), 2, "{outs:?}");
    let moved = outs
        .iter()
        .find(|o| !o.becomes_true.is_empty())
        .expect("move");
    let failed = outs
        .iter()
        .find(|o| o.becomes_true.is_empty())
        .expect("failure");
    assert!((moved.frequency - 0.7).abs() < 0.15, "{}", moved.frequency);
    assert!((moved.frequency + failed.frequency - 1.0).abs() < 1e-9);
    assert_eq!(moved.becomes_true.len(), 2);
    assert_eq!(moved.becomes_false.len(), 2);
    assert_eq!(moved.stay.len(), 2);
    assert_eq!(failed.stay.len(), 6);
    // The two g-toggle partitions make different g_y symbols true, each from the other.
    let g = &m.skills[3].partitions;
    assert_eq!(g.len(), 2);
    assert_ne!(g[0].outcomes[0].becomes_true, g[1].outcomes[0].becomes_true);
    assert_eq!(
        g[0].precondition,
        vec![g[1].outcomes[0].becomes_true.clone()]
    );
    assert_eq!(
        g[1].precondition,
        vec![g[0].outcomes[0].becomes_true.clone()]
    );
    // r-q-to-r needs g at U: its mask spans both blocks.
    let pre = &m.skills[1].partitions[0].precondition;
    assert!(
        pre.iter().all(|c| c.iter().any(|s| s.starts_with("g_y"))),
        "{pre:?}"
    );
    assert!(report.times.total.as_secs_f64() < 30.0);
}

#[test]
fn learn_preconditions_match_the_oracle_on_fresh_states() {
    let (m, _) = learned();
    let mut rng = seeded(12345);
    let (mut tp, mut fp, mut fneg) = ([0usize; 4], [0usize; 4], [0usize; 4]);
    for _ in 0..2000 {
        let w = random_world(&mut rng);
        let x = observe(w, &mut rng);
        let truth = executable(w);
        for a in 0..4 {
            match (truth[a], model_allows(&m, a, &x)) {
                (true, true) => tp[a] += 1,
                (false, true) => fp[a] += 1,
                (true, false) => fneg[a] += 1,
                (false, false) => {}
            }
        }
    }
    for a in 0..4 {
        let precision = tp[a] as f64 / (tp[a] + fp[a]).max(1) as f64;
        let recall = tp[a] as f64 / (tp[a] + fneg[a]).max(1) as f64;
        assert!(
            precision >= 0.99 && recall >= 0.99,
            "{}: precision {precision}, recall {recall}",
            SKILLS[a]
        );
    }
}

#[test]
fn learn_is_deterministic_given_a_seed() {
    let data = collect(6, 3);
    let a = learn(&data, &LearnOptions::default()).expect("learns").0;
    let b = learn(&data, &LearnOptions::default()).expect("learns").0;
    assert_eq!(a.to_json(), b.to_json());
}

/// The symbols that hold in the true world `w`, as an `[ENV_INIT]` block.
fn env_init(m: &SkillModel, w: World) -> String {
    let x = observe(w, &mut seeded(99));
    let holding = m.holding(&x).expect("fits");
    let mut s = String::from("[ENV_INIT]\n");
    for (i, sym) in m.symbols.iter().enumerate() {
        if !holding.contains(&i) {
            s.push('!');
        }
        s.push_str(&sym.name);
        s.push('\n');
    }
    s
}

/// The conjunction of the symbols of factors {r_x, r_y} that hold with r at `loc`.
fn r_at(m: &SkillModel, loc: usize, primed: bool) -> String {
    let x = observe((loc, 0), &mut seeded(5));
    let p = if primed { "'" } else { "" };
    m.holding(&x)
        .expect("fits")
        .into_iter()
        .filter(|&s| m.symbols[s].factor.starts_with("r_"))
        .map(|s| format!("{}{p}", m.symbols[s].name))
        .collect::<Vec<_>>()
        .join(" & ")
}

#[test]
fn learn_model_encodes_and_a_task_is_realizable() {
    let (m, _) = learned();
    let spec = encode_skills(&m).expect("a valid spec");
    assert_eq!(spec.vocab.n_env(), 6);
    assert_eq!(spec.vocab.n_sys(), 5);
    // Visit R and P forever, from r at P and g at U. r-back may fail, so the task needs
    // the fairness assumption that it eventually succeeds (the paper's eq. 14 form).
    let mut task = env_init(&m, (0, 0));
    task.push_str(&format!(
        "\n[SYS_INIT]\n!r_p_to_q\n!r_q_to_r\n!r_back\n!g_toggle_0\n!g_toggle_1\n\n[SYS_LIVENESS]\n{}\n{}\n",
        r_at(&m, 2, false),
        r_at(&m, 0, false)
    ));
    let fair = format!(
        "{task}\n[ENV_LIVENESS]\n!r_back | ({})\n",
        r_at(&m, 0, true)
    );
    let opts = SolveOptions {
        semantics: InitSemantics::Slugs,
        ..SolveOptions::default()
    };
    let real = encode(&m, &fair, "fair").expect("encodes");
    assert!(solve(&real, &opts).expect("solves").realizable, "{fair}");
    // Without fairness the environment can make r-back fail forever.
    let unfair = encode(&m, &task, "unfair").expect("encodes");
    assert!(!solve(&unfair, &opts).expect("solves").realizable);
}

#[test]
fn learn_rejects_malformed_input() {
    let mut d = collect(1, 1);
    d.rows[3].post.pop();
    assert!(matches!(
        learn(&d, &LearnOptions::default()),
        Err(LearnError::Row { row: 3, .. })
    ));
    let mut d = collect(1, 1);
    d.rows[2].pre[0] = f64::NAN;
    assert!(matches!(
        learn(&d, &LearnOptions::default()),
        Err(LearnError::Row { row: 2, .. })
    ));
    let mut d = collect(1, 1);
    d.rows[0].skill = 9;
    assert!(learn(&d, &LearnOptions::default()).is_err());
    let mut d = collect(1, 1);
    d.rows.clear();
    assert!(matches!(
        learn(&d, &LearnOptions::default()),
        Err(LearnError::Input(_))
    ));
}

/// Plates seen by a camera: two plates (bright and mid-grey squares) each in one of three
/// regions of a 24 × 16 image, pixel noise sd 3 grey levels. Skills move plate k from
/// region i to i + 1 (mod 3), executable when it is there: 6 skills, 6 partitions.
mod images {
    use super::*;
    use crate::learn::ica::{reduce, HELD_OUT_FOLDS, PAPER_COMPONENTS};
    use crate::learn::learn_images;
    use crate::skills::Projection;

    const W: usize = 24;
    const H: usize = 16;

    fn render(w: (usize, usize), rng: &mut ChaCha) -> Vec<f64> {
        let mut im = vec![50.0; W * H];
        for (plate, (region, grey)) in [(w.0, 200.0), (w.1, 120.0)].into_iter().enumerate() {
            let (x0, y0) = (2 + 8 * region, 2 + 8 * plate);
            for y in y0..y0 + 5 {
                for x in x0..x0 + 5 {
                    im[y * W + x] = grey;
                }
            }
        }
        im.iter().map(|v| v + 3.0 * normal(rng)).collect()
    }

    fn executable(w: (usize, usize)) -> Vec<bool> {
        (0..6)
            .map(|a| if a < 3 { w.0 == a } else { w.1 == a - 3 })
            .collect()
    }

    fn collect(n: usize, seed: u64) -> Transitions {
        let mut rng = seeded(seed);
        let mut rows = Vec::new();
        let mut w = (0, 0);
        for _ in 0..n {
            let ex = executable(w);
            let choices: Vec<usize> = (0..6).filter(|&a| ex[a]).collect();
            let a = choices[rng.gen_range(0..choices.len())];
            let next = if a < 3 {
                ((w.0 + 1) % 3, w.1)
            } else {
                (w.0, (w.1 + 1) % 3)
            };
            rows.push(Row {
                pre: render(w, &mut rng),
                skill: a,
                post: render(next, &mut rng),
                executable: ex,
            });
            w = next;
        }
        Transitions {
            state_variables: (0..W * H).map(|i| format!("px{i}")).collect(),
            skills: (0..6)
                .map(|a| format!("plate{}_from{}", a / 3, a % 3))
                .collect(),
            rows,
        }
    }

    #[test]
    fn learn_ica_projection_is_kept_and_deterministic() {
        let data = collect(60, 4);
        let (reduced, p, fit) = reduce(&data, W, H, PAPER_COMPONENTS, 5.0).expect("reduces");
        assert_eq!(reduced.state_variables.len(), 5);
        assert_eq!(reduced.state_variables[0], "exposure");
        assert_eq!(p.rows.len(), 5);
        assert_eq!(fit.difference_spectrum.len(), 5);
        // A row holds the image as a fit that did not see it reads it: close to the
        // stored projection's reading (components have unit sd over the images), and
        // the exposure, which no fit rotates, the same.
        assert_eq!(fit.held_out_folds, HELD_OUT_FOLDS);
        let again = p.project(&data.rows[7].post).expect("projects");
        assert!((again[0] - reduced.rows[7].post[0]).abs() < 1e-6);
        for (a, b) in again.iter().zip(&reduced.rows[7].post) {
            assert!((a - b).abs() < 0.5, "{a} vs {b}");
        }
        // The projection survives JSON and the same data give the same projection.
        let text = serde_json::to_string(&p).expect("serializes");
        let back: Projection = serde_json::from_str(&text).expect("reads");
        back.validate(5, "projection").expect("valid");
        let a = back.project(&data.rows[3].pre).expect("projects");
        let b = p.project(&data.rows[3].pre).expect("projects");
        assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9));
        let (_, q, _) = reduce(&data, W, H, PAPER_COMPONENTS, 5.0).expect("reduces");
        assert!(p == q, "the same data gave another projection");
        assert!(p.project(&[0.0; 3]).is_err());
        // Two plates in three regions: the differences span four directions.
        assert!(reduce(&data, W, H, 200, 5.0).is_err());
    }

    #[test]
    fn learn_from_images_matches_the_oracle() {
        // The exposure and four independent components: the signal is 4-dimensional
        // (two plates, three regions each).
        let data = collect(150, 8);
        let (m, report, _) = learn_images(
            &data,
            W,
            H,
            PAPER_COMPONENTS,
            &LearnOptions::default(),
            &|_| {},
        )
        .expect("learns");
        assert_eq!(report.partitions, 6);
        let p = m.projection.clone().expect("kept");
        let mut rng = seeded(77);
        let mut wrong = 0;
        for _ in 0..300 {
            let w = (rng.gen_range(0..3), rng.gen_range(0..3));
            let x = p.project(&render(w, &mut rng)).expect("projects");
            let truth = executable(w);
            for (a, t) in truth.iter().enumerate() {
                if model_allows(&m, a, &x) != *t {
                    wrong += 1;
                }
            }
        }
        assert!(wrong <= 18, "{wrong} of 1800 precondition answers wrong");
    }
}

/// The Baxter Blocks world of `../shared/design/domains.md` (three blocks, eight skills,
/// 1040 transitions), simulated here in a few lines until `domains` lands: the learner
/// should find its 20 partitions, 7 factors ({x, y} and {z} of red and blue; x, y and z
/// of green apart) and 17 symbols, each one block on one factor.
mod blocks {
    use super::*;

    // Locations: A, AT, D, E (red/blue); F, G, C, B (green).
    const AT: [[f64; 3]; 8] = [
        [0.65, 0.10, 0.00],
        [0.65, 0.10, 0.05],
        [0.55, 0.30, 0.00],
        [0.75, 0.30, 0.00],
        [0.55, -0.45, 0.00],
        [0.70, -0.45, 0.00],
        [0.70, -0.30, 0.08],
        [0.70, -0.15, 0.00],
    ];
    const A: usize = 0;
    const T: usize = 1;
    const D: usize = 2;
    const E: usize = 3;
    const F: usize = 4;
    const G: usize = 5;
    const C: usize = 6;
    const B: usize = 7;
    const NAMES: [&str; 8] = [
        "d-to-a", "e-to-a", "a-to-d", "a-to-e", "f-to-c", "g-to-c", "c-to-b", "b-to-f",
    ];

    /// (red, blue, green) locations.
    type W = [usize; 3];

    fn random(rng: &mut ChaCha) -> W {
        loop {
            let (r, b) = (rng.gen_range(0..4), rng.gen_range(0..4));
            let ok = r != b && (r != T || b == A) && (b != T || r == A);
            if ok {
                return [r, b, rng.gen_range(4..8)];
            }
        }
    }

    /// The red/blue block at `loc`, if any.
    fn at(w: W, loc: usize) -> Option<usize> {
        (0..2).find(|&k| w[k] == loc)
    }

    /// The top red/blue block at A/AT.
    fn top(w: W) -> Option<usize> {
        at(w, T).or(at(w, A))
    }

    fn executable(w: W) -> Vec<bool> {
        let free = |l| at(w, l).is_none();
        vec![
            at(w, D).is_some() && free(T),
            at(w, E).is_some() && free(T),
            top(w).is_some() && free(D),
            top(w).is_some() && free(E),
            w[2] == F,
            w[2] == G,
            w[2] == C,
            w[2] == B,
        ]
    }

    fn execute(mut w: W, a: usize, rng: &mut ChaCha) -> W {
        let dest = |w: W| if at(w, A).is_some() { T } else { A };
        match a {
            0 | 1 => {
                let k = at(w, if a == 0 { D } else { E }).unwrap_or(0);
                w[k] = dest(w);
            }
            2 | 3 => {
                let k = top(w).unwrap_or(0);
                w[k] = if a == 2 { D } else { E };
            }
            4 => w[2] = if rng.gen::<f64>() < 0.7 { C } else { G },
            5 => w[2] = if rng.gen::<f64>() < 0.6 { C } else { G },
            6 => w[2] = B,
            _ => w[2] = F,
        }
        w
    }

    fn observe(w: W, rng: &mut ChaCha) -> Vec<f64> {
        w.iter()
            .flat_map(|&l| AT[l])
            .map(|x| x + NOISE * normal(rng))
            .collect::<Vec<f64>>()
    }

    fn collect(episodes: usize, seed: u64) -> Transitions {
        let mut rng = seeded(seed);
        let mut rows = Vec::new();
        for _ in 0..episodes {
            let mut w = random(&mut rng);
            for _ in 0..20 {
                let ex = executable(w);
                let choices: Vec<usize> = (0..8).filter(|&a| ex[a]).collect();
                let a = choices[rng.gen_range(0..choices.len())];
                let next = execute(w, a, &mut rng);
                rows.push(Row {
                    pre: observe(w, &mut rng),
                    skill: a,
                    post: observe(next, &mut rng),
                    executable: ex,
                });
                w = next;
            }
        }
        let vars = ["red", "blue", "green"]
            .iter()
            .flat_map(|b| ["x", "y", "z"].map(|a| format!("{b}_{a}")))
            .collect();
        Transitions {
            state_variables: vars,
            skills: NAMES.map(String::from).to_vec(),
            rows,
        }
    }

    #[test]
    fn learn_blocks_world_structure_and_preconditions() {
        let data = collect(52, 2026);
        let (m, report) = learn(&data, &LearnOptions::default()).expect("learns");
        assert_eq!(report.partitions, 20, "{report:?}");
        assert_eq!(report.factors, 7, "{:?}", m.factors);
        assert_eq!(report.symbols, 17, "{report:?}");
        let per_skill: Vec<usize> = m.skills.iter().map(|s| s.partitions.len()).collect();
        assert_eq!(per_skill, vec![4, 4, 4, 4, 1, 1, 1, 1]);
        // f-to-c and g-to-c keep their two outcomes.
        assert_eq!(m.skills[4].partitions[0].outcomes.len(), 2);
        assert_eq!(m.skills[5].partitions[0].outcomes.len(), 2);
        // Every factor is over one block.
        for f in &m.factors {
            let block = f.variables[0].split('_').next().expect("name");
            assert!(f.variables.iter().all(|v| v.starts_with(block)), "{f:?}");
        }
        // Preconditions against the oracle on fresh states.
        let mut rng = seeded(31);
        let (mut tp, mut fp, mut fneg) = ([0usize; 8], [0usize; 8], [0usize; 8]);
        for _ in 0..3000 {
            let w = random(&mut rng);
            let x = observe(w, &mut rng);
            for (a, t) in executable(w).into_iter().enumerate() {
                match (t, model_allows(&m, a, &x)) {
                    (true, true) => tp[a] += 1,
                    (false, true) => fp[a] += 1,
                    (true, false) => fneg[a] += 1,
                    _ => {}
                }
            }
        }
        for a in 0..8 {
            let precision = tp[a] as f64 / (tp[a] + fp[a]).max(1) as f64;
            let recall = tp[a] as f64 / (tp[a] + fneg[a]).max(1) as f64;
            assert!(
                precision >= 0.99 && recall >= 0.99,
                "{}: precision {precision}, recall {recall}",
                NAMES[a]
            );
        }
        encode_skills(&m).expect("encodes");
        eprintln!("blocks: {:?}", report.times);
    }
}
