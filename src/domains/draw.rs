//! `simulate --png`: one run drawn as a picture, pixel by pixel (no font, no plotting
//! crate; the `png` crate encodes it).
//!
//! Top panel: the table seen from above (x down the image, y to the left, as from the
//! robot); every sensed position of every object as a small dot in its colour, so the
//! locations show as clusters, and the object's path from step to step as a faint line.
//! Bottom panel, the timeline: one row per given skill, a cell per step filled in the
//! colour of the object the skill moved (grey when nothing moved), and under it one row
//! per user input, black where it is true.

use super::simulate::RunReport;
use super::Domain;
use crate::canvas::{colour, lighter, objects, Canvas};

const W: usize = 720;
const MAP_H: usize = 360;
const MARGIN: usize = 20;

/// The run as PNG bytes.
pub fn run_png(domain: &dyn Domain, run: &RunReport) -> Result<Vec<u8>, String> {
    let skills = domain.skills();
    let vars = domain.state_variables();
    let objs = objects(&vars);
    let row = if skills.len() > 24 { 4 } else { 10 };
    let users = run.inputs.first().map_or(0, Vec::len);
    let h = MAP_H + MARGIN + (skills.len() + users) * row + MARGIN + row;
    let mut c = Canvas::new(W, h);
    // Map: bounding box of all sensed positions.
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for s in &run.states {
        for &(_, ix, iy) in &objs {
            for (k, v) in [s[ix], s[iy]].into_iter().enumerate() {
                lo[k] = lo[k].min(v);
                hi[k] = hi[k].max(v);
            }
        }
    }
    if !objs.is_empty() && !run.states.is_empty() {
        let span = |k: usize| (hi[k] - lo[k]).max(1e-6);
        let scale = ((MAP_H - 2 * MARGIN) as f64 / span(0)).min((W - 2 * MARGIN) as f64 / span(1));
        // x grows away from the robot (down the image), y to the robot's left.
        let to_px = |x: f64, y: f64| -> (i64, i64) {
            (
                (W as f64 / 2.0 - (y - (lo[1] + hi[1]) / 2.0) * scale) as i64,
                (MARGIN as f64 + (x - lo[0]) * scale) as i64,
            )
        };
        for (i, (name, ix, iy)) in objs.iter().enumerate() {
            let col = colour(name, i);
            let pts: Vec<(i64, i64)> = run.states.iter().map(|s| to_px(s[*ix], s[*iy])).collect();
            for p in pts.windows(2) {
                // Offset each object's path a little so that shared moves stay visible.
                let d = i as i64 * 2 - 2;
                c.line(
                    (p[0].0 + d, p[0].1 + d),
                    (p[1].0 + d, p[1].1 + d),
                    lighter(col),
                );
            }
            for &(x, y) in &pts {
                c.dot(x, y, 2, col);
            }
            if let Some(&(x, y)) = pts.last() {
                c.dot(x, y, 6, col);
            }
        }
    }
    // Timeline.
    let steps = run.skills.len().max(1);
    let cell = ((W - 2 * MARGIN) / steps).max(1);
    let top = MAP_H + MARGIN;
    c.rect(MARGIN, top - 2, cell * steps, 1, [0, 0, 0]);
    for (t, name) in run.skills.iter().enumerate() {
        let Some(k) = skills.iter().position(|s| s == name) else {
            continue;
        };
        // The object that moved: the one whose location changed.
        let moved = match (run.worlds.get(t), run.worlds.get(t + 1)) {
            (Some(a), Some(b)) => a.at.iter().zip(&b.at).position(|(x, y)| x != y),
            _ => None,
        };
        let col = match moved {
            Some(o) => objs.get(o).map_or([90, 90, 90], |(n, _, _)| colour(n, o)),
            None => [170, 170, 170],
        };
        c.rect(
            MARGIN + t * cell,
            top + k * row,
            cell.saturating_sub(1).max(1),
            row - 1,
            col,
        );
    }
    for (t, u) in run.inputs.iter().skip(1).enumerate() {
        for (j, &v) in u.iter().enumerate() {
            if v == 1 {
                let y = top + (skills.len() + j) * row + row / 2;
                c.rect(MARGIN + t * cell, y, cell, row / 2, [0, 0, 0]);
            }
        }
    }
    c.to_png()
}

/// Pixels between two components in [`projection_png`].
const COMPONENT_GAP: usize = 2;

/// `learn --png` for a camera dataset: each component's pixel row of `p` as a
/// `width × height` greyscale image (its weights rescaled linearly to 0–255; a flat row,
/// the exposure's, is mid-grey), side by side in component order with a white gap.
pub fn projection_png(p: &crate::skills::Projection) -> Vec<u8> {
    let (w, h) = (p.width, p.height);
    let k = p.rows.len();
    let total_w = k * w + k.saturating_sub(1) * COMPONENT_GAP;
    let mut pixels = vec![255u8; total_w * h];
    for (c, row) in p.rows.iter().enumerate() {
        let lo = row.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let span = hi - lo;
        let x0 = c * (w + COMPONENT_GAP);
        for y in 0..h {
            for x in 0..w {
                let v = row.get(y * w + x).copied().unwrap_or(0.0);
                let g = if span > 0.0 {
                    (255.0 * (v - lo) / span).round().clamp(0.0, 255.0) as u8
                } else {
                    128
                };
                pixels[y * total_w + x0 + x] = g;
            }
        }
    }
    super::GrayImage {
        width: total_w,
        height: h,
        pixels,
    }
    .to_png()
}
