//! Data collection as the paper's robots did it (7.3, `domains.md`): from a random valid
//! configuration, repeatedly ask the oracle which skills are executable, record that
//! list, run one of them picked uniformly, and record (pre-state, skill, post-state);
//! start a new episode from a fresh random configuration every 20 steps. Rows whose
//! skill failed (no change, or a slip) are kept.
//!
//! The sensor is read once per step, as a real robot's log: the post-state of step k is
//! the pre-state of step k + 1 of the same episode (the same numbers, or the same image).

use super::{Domain, GrayImage, World};
use crate::skills::grounding::seeded;
use std::fmt::Write as _;

/// Steps per episode.
pub const EPISODE_STEPS: usize = 20;

/// One sensor reading: the continuous state, or the index of a camera image.
#[derive(Clone, Debug, PartialEq)]
pub enum Reading {
    /// The state vector ([`Domain::state_variables`] order).
    State(Vec<f64>),
    /// An image, by its number (`images/NNNNN.png`).
    Image(usize),
}

/// One transition.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// Episode number (from 0).
    pub episode: usize,
    /// Step within the episode (from 0).
    pub step: usize,
    /// The reading before the skill.
    pub pre: Reading,
    /// The skill run (index into [`Domain::skills`]).
    pub skill: usize,
    /// The reading after it.
    pub post: Reading,
    /// The skills the oracle allowed before it.
    pub executable: Vec<usize>,
    /// The configuration before the skill (the simulator's truth; not written to the
    /// CSV, which holds what a robot records).
    pub pre_world: World,
    /// The configuration after it.
    pub post_world: World,
}

/// A collected data set.
#[derive(Clone, Debug, PartialEq)]
pub struct Collected {
    /// The transitions, in order.
    pub rows: Vec<Row>,
    /// The camera images, by number (empty for domains without a camera).
    pub images: Vec<GrayImage>,
}

/// Collects `n` transitions from `domain` with the generator seeded by `seed`.
pub fn collect(domain: &dyn Domain, n: usize, seed: u64) -> Collected {
    let mut rng = seeded(seed);
    let mut out = Collected {
        rows: Vec::with_capacity(n),
        images: Vec::new(),
    };
    let mut episode = 0;
    while out.rows.len() < n {
        let mut world = domain.random_world(&mut rng);
        let mut reading = read(domain, &world, &mut rng, &mut out.images);
        for step in 0..EPISODE_STEPS {
            if out.rows.len() == n {
                break;
            }
            let executable: Vec<usize> = domain
                .executable(&world)
                .iter()
                .enumerate()
                .filter_map(|(i, &ok)| ok.then_some(i))
                .collect();
            if executable.is_empty() {
                // A configuration where nothing can run ends the episode early.
                break;
            }
            let skill = executable[rand::Rng::gen_range(&mut rng, 0..executable.len())];
            let pre_world = world.clone();
            world = domain.execute(&world, skill, &mut rng);
            let post = read(domain, &world, &mut rng, &mut out.images);
            out.rows.push(Row {
                episode,
                step,
                pre: reading,
                skill,
                post: post.clone(),
                executable,
                pre_world,
                post_world: world.clone(),
            });
            reading = post;
        }
        episode += 1;
    }
    out
}

/// Reads the sensor: a noisy state, rendered to an image by camera domains.
fn read(
    domain: &dyn Domain,
    world: &super::World,
    rng: &mut crate::skills::ChaCha,
    images: &mut Vec<GrayImage>,
) -> Reading {
    let state = domain.observe(world, rng);
    match domain.render(&state, rng) {
        Some(img) => {
            images.push(img);
            Reading::Image(images.len() - 1)
        }
        None => Reading::State(state),
    }
}

/// The file name of image `i`, relative to the CSV's folder.
pub fn image_name(i: usize) -> String {
    format!("images/{i:05}.png")
}

/// The transitions as CSV text: `episode,step,pre_<v>...,skill,post_<v>...,executable`
/// (or `pre_image`/`post_image` with file names for camera domains); floats in Rust's
/// shortest round-trip form, so the text is the same on every platform.
pub fn to_csv(domain: &dyn Domain, data: &Collected) -> String {
    let images = matches!(data.rows.first(), Some(r) if matches!(r.pre, Reading::Image(_)));
    let vars = if images {
        vec!["image".to_string()]
    } else {
        domain.state_variables()
    };
    let skills = domain.skills();
    let mut s = String::from("episode,step");
    for v in &vars {
        let _ = write!(s, ",pre_{v}");
    }
    s.push_str(",skill");
    for v in &vars {
        let _ = write!(s, ",post_{v}");
    }
    s.push_str(",executable\n");
    let cell = |s: &mut String, r: &Reading| match r {
        Reading::State(x) => {
            for v in x {
                let _ = write!(s, ",{v}");
            }
        }
        Reading::Image(i) => {
            let _ = write!(s, ",{}", image_name(*i));
        }
    };
    for r in &data.rows {
        let _ = write!(s, "{},{}", r.episode, r.step);
        cell(&mut s, &r.pre);
        let _ = write!(s, ",{}", skills[r.skill]);
        cell(&mut s, &r.post);
        let names: Vec<&str> = r.executable.iter().map(|&i| skills[i].as_str()).collect();
        let _ = writeln!(s, ",{}", names.join(";"));
    }
    s
}
