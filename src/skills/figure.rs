//! `learn --png`: a model's symbols drawn over its state space (the paper's Figure 4).
//!
//! Top panel, the table from above (x down the image, y to the left, as from the robot,
//! the same view as `simulate --png`), for state variables named `<object>_x`,
//! `<object>_y`: a symbol over an object's (x, y) is its grounding box, hatched in
//! the object's colour with a frame and its mean as a dot (objects sharing a place are
//! inset one inside the other); a symbol over x alone is
//! a band across the map (hatched, framed), over y alone a column. Below it, one strip
//! per variable of every other factor (heights, image components): each symbol's
//! interval as a bar, neighbours in alternating shades, its mean as a tick.

use super::SkillModel;
use crate::canvas::{colour, lighter, objects, Canvas};

const W: usize = 720;
const MAP_H: usize = 400;
const MARGIN: usize = 20;
const STRIP: usize = 14;
const GAP: usize = 6;

/// The object a variable belongs to (`red_z` → `red`), if its name has that shape.
fn object_of(var: &str) -> &str {
    var.rsplit_once('_').map_or(var, |(o, _)| o)
}

/// A finite interval around `[lo, hi]`, widened when it is empty or a point.
fn span(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        let c = if lo.is_finite() { lo } else { 0.0 };
        (c - 0.5, c + 0.5)
    } else {
        let pad = (hi - lo) * 0.05;
        (lo - pad, hi + pad)
    }
}

/// The model's symbols as PNG bytes.
pub fn symbols_png(model: &SkillModel) -> Result<Vec<u8>, String> {
    let vars = &model.state_variables;
    let objs = objects(vars);
    let obj_index = |name: &str| objs.iter().position(|(o, _, _)| o == name);
    // Which factors go on the map: those over an object's x, y or both, nothing else.
    let on_map: Vec<bool> = model
        .factors
        .iter()
        .map(|f| {
            let o = object_of(&f.variables[0]);
            obj_index(o).is_some()
                && f.variables.len() <= 2
                && f.variables
                    .iter()
                    .all(|v| *v == format!("{o}_x") || *v == format!("{o}_y"))
        })
        .collect();
    let strips: Vec<(usize, usize)> = model
        .factors
        .iter()
        .enumerate()
        .filter(|(f, _)| !on_map[*f])
        .flat_map(|(f, fac)| (0..fac.variables.len()).map(move |j| (f, j)))
        .collect();
    let map_h = if on_map.iter().any(|&m| m) { MAP_H } else { 0 };
    let h = map_h + MARGIN + strips.len() * (STRIP + GAP) + MARGIN;
    let mut c = Canvas::new(W, h);

    // The map's extent: every box and mean of the symbols drawn on it.
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for (s, sym) in model.symbols.iter().enumerate() {
        let Some(f) = model.factor_of(s) else {
            continue;
        };
        if !on_map[f] {
            continue;
        }
        let b = model.bounds(s);
        for (j, v) in model.factors[f].variables.iter().enumerate() {
            let k = usize::from(v.ends_with("_y"));
            let (mean, _) = sym.grounding.mean_sd();
            for x in [b.low[j], b.high[j], mean[j]] {
                if x.is_finite() {
                    lo[k] = lo[k].min(x);
                    hi[k] = hi[k].max(x);
                }
            }
        }
    }
    if map_h > 0 {
        let (x0, x1) = span(lo[0], hi[0]);
        let (y0, y1) = span(lo[1], hi[1]);
        let scale =
            ((map_h - 2 * MARGIN) as f64 / (x1 - x0)).min((W - 2 * MARGIN) as f64 / (y1 - y0));
        let row = |x: f64| (MARGIN as f64 + (x - x0) * scale) as i64;
        let col = |y: f64| (W as f64 / 2.0 - (y - (y0 + y1) / 2.0) * scale) as i64;
        // Bands first, boxes on top.
        for pass in 0..2 {
            for (s, sym) in model.symbols.iter().enumerate() {
                let Some(f) = model.factor_of(s).filter(|&f| on_map[f]) else {
                    continue;
                };
                let fvars = &model.factors[f].variables;
                let o = object_of(&fvars[0]);
                let dark = colour(o, obj_index(o).unwrap_or(0));
                let b = model.bounds(s);
                let (mean, _) = sym.grounding.mean_sd();
                let clip = |v: f64, a: f64, z: f64| v.clamp(a, z);
                if fvars.len() == 2 && pass == 1 {
                    let (ix, iy) = if fvars[0].ends_with("_x") {
                        (0, 1)
                    } else {
                        (1, 0)
                    };
                    let r0 = row(clip(b.low[ix], x0, x1));
                    let r1 = row(clip(b.high[ix], x0, x1));
                    let c0 = col(clip(b.high[iy], y0, y1));
                    let c1 = col(clip(b.low[iy], y0, y1));
                    // Objects share places (red and blue at A, D, E): each object's
                    // boxes are inset a little more and hatched at its own phase, so
                    // that all of them stay visible.
                    let k = obj_index(o).unwrap_or(0) as i64;
                    let (r0, r1) = (r0.min(r1) + 2 * k, r0.max(r1) - 2 * k);
                    let (c0, c1) = (c0.min(c1) + 2 * k, c0.max(c1) - 2 * k);
                    for r in r0..=r1 {
                        for q in c0..=c1 {
                            if (r + q + 2 * k) % 6 == 0 {
                                c.set(q, r, lighter(dark));
                            }
                        }
                    }
                    c.frame((c0, r0), (c1, r1), dark);
                    c.frame((c0 + 1, r0 + 1), (c1 - 1, r1 - 1), dark);
                    c.dot(col(mean[iy]) + 3 * k - 3, row(mean[ix]), 2, dark);
                } else if fvars.len() == 1 && pass == 0 {
                    let along_x = fvars[0].ends_with("_x");
                    let (a, z) = if along_x { (x0, x1) } else { (y0, y1) };
                    let (p0, p1) = if along_x {
                        (row(clip(b.low[0], a, z)), row(clip(b.high[0], a, z)))
                    } else {
                        (col(clip(b.high[0], a, z)), col(clip(b.low[0], a, z)))
                    };
                    let (p0, p1) = (p0.min(p1), p0.max(p1));
                    let across = if along_x {
                        (MARGIN as i64, (W - MARGIN) as i64)
                    } else {
                        (MARGIN as i64, (map_h - MARGIN) as i64)
                    };
                    // Hatched, so that crossing bands of other objects stay visible.
                    for p in p0..=p1 {
                        for q in across.0..across.1 {
                            if (p + q) % 6 == 0 {
                                if along_x {
                                    c.set(q, p, lighter(dark));
                                } else {
                                    c.set(p, q, lighter(dark));
                                }
                            }
                        }
                    }
                    for p in [p0, p1] {
                        if along_x {
                            c.line((across.0, p), (across.1, p), dark);
                        } else {
                            c.line((p, across.0), (p, across.1), dark);
                        }
                    }
                }
            }
        }
    }

    // Strips.
    for (k, &(f, j)) in strips.iter().enumerate() {
        let top = map_h + MARGIN + k * (STRIP + GAP);
        let syms = model.symbols_of(f);
        let var = &model.factors[f].variables[j];
        let o = object_of(var);
        let dark = colour(o, obj_index(o).unwrap_or(f));
        let (mut a, mut z) = (f64::MAX, f64::MIN);
        for &s in &syms {
            let b = model.bounds(s);
            for x in [b.low[j], b.high[j]] {
                if x.is_finite() {
                    a = a.min(x);
                    z = z.max(x);
                }
            }
        }
        let (a, z) = span(a, z);
        let px = |v: f64| {
            (MARGIN as f64 + (v.clamp(a, z) - a) / (z - a) * (W - 2 * MARGIN) as f64) as i64
        };
        c.rect(MARGIN, top + STRIP / 2, W - 2 * MARGIN, 1, [200, 200, 200]);
        for (n, &s) in syms.iter().enumerate() {
            let b = model.bounds(s);
            let shade = if n % 2 == 0 { dark } else { lighter(dark) };
            let (p0, p1) = (px(b.low[j]), px(b.high[j]));
            let inset = if n % 2 == 0 { 0 } else { 3 };
            for p in p0..=p1.max(p0) {
                c.line(
                    (p, (top + inset) as i64),
                    (p, (top + STRIP - inset) as i64),
                    shade,
                );
            }
            let (mean, _) = model.symbols[s].grounding.mean_sd();
            let m = px(mean[j]);
            c.line(
                (m, top as i64 - 2),
                (m, (top + STRIP) as i64 + 2),
                [0, 0, 0],
            );
        }
    }
    c.to_png()
}
