//! Learning from the bundled datasets of the numeric domains (blocks, vials): the
//! learned preconditions agree with the simulator's oracle on fresh random states
//! (issue 6's target: precision and recall at least 0.99 for every skill), and the
//! structure matches the ground truth.

use std::path::Path;
use taskrepair::cli::learn::read_dir;
use taskrepair::domains::by_name;
use taskrepair::learn::evaluate::agreement;
use taskrepair::learn::{learn, LearnOptions};
use taskrepair::skills::grounding::seeded;

/// Fresh states per domain (the issue asks for 10,000; the test's figure is the same).
const FRESH: usize = 10_000;

#[test]
fn learned_blocks_preconditions_match_the_oracle_on_fresh_states() {
    check_domain("blocks");
}

#[test]
fn learned_vials_preconditions_match_the_oracle_on_fresh_states() {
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
            assert!(
                a.precision() >= 0.99 && a.recall() >= 0.99,
                "{name}/{}: precision {:.4} recall {:.4} ({} tp, {} fp, {} fn)",
                a.skill,
                a.precision(),
                a.recall(),
                a.true_positives,
                a.false_positives,
                a.false_negatives
            );
        }
    }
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
    let learned = learn_dataset(&ds, PAPER_COMPONENTS, &LearnOptions::default()).expect("learns");
    let (model, report) = (&learned.model, &learned.report);
    eprintln!(
        "plates: {} partitions, {} symbols, {} factors",
        report.partitions,
        model.symbols.len(),
        model.factors.len()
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
        eprintln!(
            "  {}: precision {:.4} recall {:.4} ({} tp, {} fp, {} fn)",
            a.skill,
            a.precision(),
            a.recall(),
            a.true_positives,
            a.false_positives,
            a.false_negatives
        );
    }
    for a in &agree {
        assert!(
            a.precision() >= 0.99 && a.recall() >= 0.99,
            "plates/{}: precision {:.4} recall {:.4}",
            a.skill,
            a.precision(),
            a.recall()
        );
    }
}
