//! `learn --png`: a model's symbols drawn over its state space (the paper's Figure 4).
//!
//! Under a title, the map: for state variables named `<object>_x`, `<object>_y`, the
//! table from above in the orientation of [`Units`] (metres as seen from the robot,
//! pixels as the camera sees). A symbol over an object's (x, y) is its grounding box
//! (bounds, else the 5-sd box) filled lightly in the object's colour, framed, with its
//! mean as a dot and its name (without the factor's prefix) beside it; several objects'
//! boxes at one place share one label in black. A symbol over x or y alone is a band
//! across the map, labelled at its edge. The legend names the objects' colours. Below
//! the map, one strip per variable of every other factor (heights, image components):
//! each symbol's interval as a labelled bar on a ticked axis, its mean as a tick.

use super::{Skill, SkillModel};
use crate::plot::{self, colour, font, lighter, objects, Area, PictureError, Units, INK};
use plotters::prelude::*;

/// Width of the picture in pixels.
const W: usize = 960;
/// Height of the map panel.
const MAP_H: usize = 560;
/// Height of one strip panel.
const STRIP_H: usize = 86;
/// Where the legend row starts, above the map.
const MAP_LEGEND_X: i32 = 76;

/// The object a variable belongs to (`red_z` → `red`), if its name has that shape.
fn object_of(var: &str) -> &str {
    var.rsplit_once('_').map_or(var, |(o, _)| o)
}

/// What goes where: per factor whether it is drawn on the map, and the strips as
/// (factor, variable index in the factor).
struct Plan {
    on_map: Vec<bool>,
    /// Factors of two variables not on the map, each drawn as a panel of boxes.
    pairs: Vec<usize>,
    strips: Vec<(usize, usize)>,
    objects: Vec<(String, usize, usize)>,
    /// Moves of new skills to draw on the map (a repair's suggestion).
    arrows: Vec<Arrow>,
}

/// One object's move by a new skill, in state coordinates (x, y).
#[derive(Clone, Debug, PartialEq)]
struct Arrow {
    from: [f64; 2],
    to: [f64; 2],
    skill: String,
    colour: RGBColor,
}

impl Plan {
    fn new(model: &SkillModel) -> Plan {
        let objs = objects(&model.state_variables);
        let on_map: Vec<bool> = model
            .factors
            .iter()
            .map(|f| {
                let o = object_of(&f.variables[0]);
                objs.iter().any(|(n, _, _)| n == o)
                    && f.variables.len() <= 2
                    && f.variables
                        .iter()
                        .all(|v| *v == format!("{o}_x") || *v == format!("{o}_y"))
            })
            .collect();
        let pairs = (0..model.factors.len())
            .filter(|&f| !on_map[f] && model.factors[f].variables.len() == 2)
            .collect::<Vec<_>>();
        let strips = model
            .factors
            .iter()
            .enumerate()
            .filter(|(f, _)| !on_map[*f] && !pairs.contains(f))
            .flat_map(|(f, fac)| (0..fac.variables.len()).map(move |j| (f, j)))
            .collect();
        Plan {
            on_map,
            pairs,
            strips,
            objects: objs,
            arrows: Vec::new(),
        }
    }

    /// The colour of the object a variable belongs to.
    fn colour_of(&self, var: &str, fallback: usize) -> RGBColor {
        let o = object_of(var);
        let i = self.objects.iter().position(|(n, _, _)| n == o);
        colour(o, i.unwrap_or(fallback))
    }
}

/// The model's symbols as PNG bytes.
pub fn symbols_png(model: &SkillModel) -> Result<Vec<u8>, String> {
    draw_symbols(model).map_err(|e| e.to_string())
}

/// [`symbols_png`] with a typed error.
pub fn draw_symbols(model: &SkillModel) -> Result<Vec<u8>, PictureError> {
    let title = format!(
        "Symbols: {} over {} factors, {} skills",
        model.symbols.len(),
        model.factors.len(),
        model.skills.len()
    );
    draw_figure(model, Plan::new(model), &title)
}

/// A repair's new skills (`Suggestion::skills`) drawn over `model`'s symbols: the
/// picture of [`symbols_png`] with an arrow per object a new skill moves, from where its
/// precondition puts the object to where its outcome does, named after the skill. A new
/// skill whose move the map cannot show (no position in its precondition, or symbols off
/// the map) adds no arrow; the title counts all new skills.
pub fn repair_png(model: &SkillModel, new_skills: &[Skill]) -> Result<Vec<u8>, String> {
    let mut plan = Plan::new(model);
    plan.arrows = arrows(model, &plan, new_skills);
    let names: Vec<&str> = new_skills.iter().map(|s| s.name.as_str()).collect();
    let n = new_skills.len();
    let noun = if n == 1 { "skill" } else { "skills" };
    let title = format!("Repair: {n} new {noun} ({})", names.join(", "));
    draw_figure(model, plan, &title).map_err(|e| e.to_string())
}

/// The coordinate `axis` (`x` or `y`) of `object` that symbol `name` gives: its mean
/// on that variable, when the symbol's factor is on the map and has the variable.
fn coord(model: &SkillModel, plan: &Plan, name: &str, object: &str, axis: &str) -> Option<f64> {
    let s = model.symbols.iter().position(|s| s.name == name)?;
    let f = model.factor_of(s).filter(|&f| plan.on_map[f])?;
    let var = format!("{object}_{axis}");
    let j = model.factors[f].variables.iter().position(|v| *v == var)?;
    model.symbols[s].grounding.mean_sd().0.get(j).copied()
}

/// The arrows of `skills`: per partition, precondition combination, outcome and object,
/// the object's (x, y) from the combination's symbols to the outcome's (a coordinate
/// the outcome does not set stays), when both are known and differ.
fn arrows(model: &SkillModel, plan: &Plan, skills: &[Skill]) -> Vec<Arrow> {
    let mut out = Vec::new();
    for skill in skills {
        for part in &skill.partitions {
            for combo in &part.precondition {
                for outcome in &part.outcomes {
                    for (i, (o, _, _)) in plan.objects.iter().enumerate() {
                        let at = |names: &[String], axis: &str| {
                            names.iter().find_map(|n| coord(model, plan, n, o, axis))
                        };
                        // A coordinate the precondition leaves open is where a symbol
                        // the outcome makes false puts it (the place the object leaves).
                        let was =
                            |axis| at(combo, axis).or_else(|| at(&outcome.becomes_false, axis));
                        let (Some(x0), Some(y0)) = (was("x"), was("y")) else {
                            continue;
                        };
                        let x1 = at(&outcome.becomes_true, "x").unwrap_or(x0);
                        let y1 = at(&outcome.becomes_true, "y").unwrap_or(y0);
                        let a = Arrow {
                            from: [x0, y0],
                            to: [x1, y1],
                            skill: skill.name.clone(),
                            colour: colour(o, i),
                        };
                        if (x0, y0) != (x1, y1) && !out.contains(&a) {
                            out.push(a);
                        }
                    }
                }
            }
        }
    }
    out
}

/// The picture of `model`'s symbols as `plan` lays them out, under `title`.
fn draw_figure(model: &SkillModel, plan: Plan, title: &str) -> Result<Vec<u8>, PictureError> {
    let map_h = if plan.on_map.iter().any(|&m| m) {
        MAP_H
    } else {
        0
    };
    let comp_h = model.projection.as_ref().map_or(0, components_height);
    let pairs_h = plan.pairs.len().div_ceil(2) * PAIR_H;
    let head = 64;
    let h = head + comp_h + map_h + pairs_h + plan.strips.len() * STRIP_H + 8;
    plot::render(W, h, |root| {
        root.fill(&WHITE)?;
        let note = if plan.arrows.is_empty() {
            "Boxes and bands: each symbol's grounding (its bounds, else mean +/- 5 sd); \
             dot: its mean; label: its name."
        } else {
            "Arrows: where each new skill moves an object (from its precondition's symbols \
             to its outcome's); boxes and bands: the symbols' groundings."
        };
        plot::title(root, title, note)?;
        let (_, body) = root.split_vertically(head as u32);
        let (comp_area, body) = body.split_vertically(comp_h as u32);
        if let Some(p) = &model.projection {
            draw_components(p, &model.state_variables, &comp_area)?;
        }
        let (map_area, body) = body.split_vertically(map_h as u32);
        if map_h > 0 {
            draw_map(model, &plan, &map_area)?;
        }
        let (pairs_area, strips_area) = body.split_vertically(pairs_h as u32);
        if !plan.pairs.is_empty() {
            let cells = pairs_area.split_evenly((plan.pairs.len().div_ceil(2), 2));
            for (&f, area) in plan.pairs.iter().zip(&cells) {
                draw_pair(model, f, area)?;
            }
        }
        let rows = strips_area.split_evenly((plan.strips.len().max(1), 1));
        for (&(f, j), area) in plan.strips.iter().zip(&rows) {
            draw_strip(model, &plan, f, j, area)?;
        }
        Ok(())
    })
}

/// Components drawn per row in [`draw_components`].
const COMPONENTS_PER_ROW: usize = 3;
/// Height of one row of component images (image at twice its size, axes, caption).
const COMPONENT_ROW_H: usize = 220;
/// Height of one panel of a two-variable factor.
const PAIR_H: usize = 380;

/// Height of the component images' panel of `p`.
pub fn components_height(p: &super::Projection) -> usize {
    p.rows.len().div_ceil(COMPONENTS_PER_ROW) * COMPONENT_ROW_H + 24
}

/// The image projection's components: each pixel row as an image on pixel axes, its
/// weights in grey from black (the most negative) to white (the most positive), a flat
/// row (the exposure's) mid-grey; `names` are the state variables the rows give.
pub fn draw_components(
    p: &super::Projection,
    names: &[String],
    area: &Area,
) -> Result<(), PictureError> {
    area.draw(&Text::new(
        format!(
            "Image components: the weight of each pixel of a {} x {} px image in each state \
             variable (black: most negative, white: most positive)",
            p.width, p.height
        ),
        (14, 2),
        font(13.0, INK),
    ))?;
    let (_, grid) = area.split_vertically(24);
    let rows = p.rows.len().div_ceil(COMPONENTS_PER_ROW);
    let cells = grid.split_evenly((rows.max(1), COMPONENTS_PER_ROW));
    for (c, (row, cell)) in p.rows.iter().zip(&cells).enumerate() {
        let name = names.get(c).map_or("?", String::as_str);
        cell.draw(&Text::new(name.to_string(), (76, 0), font(13.0, INK)))?;
        let (_, below) = cell.split_vertically(16);
        let mut map = plot::map(
            &below,
            Units::Pixels,
            [0.0, 0.0],
            [p.width as f64, p.height as f64],
            0.0,
        )?;
        let lo = row.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let grey = |v: f64| {
            let g = if hi > lo {
                (255.0 * (v - lo) / (hi - lo)).round().clamp(0.0, 255.0) as u8
            } else {
                128
            };
            RGBColor(g, g, g)
        };
        let at = |x: usize, y: usize| Units::Pixels.to_map(x as f64, y as f64);
        map.chart.draw_series((0..p.height).flat_map(|y| {
            (0..p.width).map(move |x| {
                let v = row.get(y * p.width + x).copied().unwrap_or(0.0);
                Rectangle::new([at(x, y), at(x + 1, y + 1)], grey(v).filled())
            })
        }))?;
    }
    Ok(())
}

/// A factor over two variables off the map (image components): each symbol's box on
/// the two variables' axes, framed, filled lightly, its mean as a dot, its name beside.
fn draw_pair(model: &SkillModel, f: usize, area: &Area) -> Result<(), PictureError> {
    let syms = model.symbols_of(f);
    let vars = &model.factors[f].variables;
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for &s in &syms {
        let b = model.bounds(s);
        for k in 0..2 {
            for v in [b.low[k], b.high[k]] {
                if v.is_finite() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
        }
    }
    let (a0, a1) = span(lo[0], hi[0]);
    let (b0, b1) = span(lo[1], hi[1]);
    // Room right of the boxes for their names.
    let a1 = a1 + (a1 - a0) * 0.2;
    let mut chart = ChartBuilder::on(area)
        .caption(format!("factor {}", model.factors[f].name), font(14.0, INK))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(66)
        .build_cartesian_2d(a0..a1, b0..b1)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (component value, no unit)", vars[0]))
        .y_desc(format!("{} (no unit)", vars[1]))
        .label_style(font(12.0, INK))
        .axis_desc_style(font(13.0, INK))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(RGBColor(245, 245, 245))
        .draw()?;
    for (n, &s) in syms.iter().enumerate() {
        let c = colour("", n);
        let b = model.bounds(s);
        let clip = |v: f64, a: f64, z: f64| v.clamp(a, z);
        let p = (clip(b.low[0], a0, a1), clip(b.low[1], b0, b1));
        let q = (clip(b.high[0], a0, a1), clip(b.high[1], b0, b1));
        chart.draw_series([Rectangle::new([p, q], c.mix(0.15).filled())])?;
        chart.draw_series([Rectangle::new([p, q], c.stroke_width(2))])?;
        let (mean, _) = model.symbols[s].grounding.mean_sd();
        chart.draw_series([Circle::new((mean[0], mean[1]), 3, c.filled())])?;
        let name = model.symbols[s].name.clone();
        chart
            .draw_series([EmptyElement::at((p.0.max(q.0), p.1.max(q.1)))
                + Text::new(name, (4, 2), font(13.0, c))])?;
    }
    Ok(())
}

/// The state coordinates (x, y) every map symbol's box and mean lie in, and the units
/// they are in.
fn map_extent(model: &SkillModel, plan: &Plan) -> ([f64; 2], [f64; 2], Units) {
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for (s, sym) in model.symbols.iter().enumerate() {
        let Some(f) = model.factor_of(s).filter(|&f| plan.on_map[f]) else {
            continue;
        };
        let b = model.bounds(s);
        let (mean, _) = sym.grounding.mean_sd();
        for (j, v) in model.factors[f].variables.iter().enumerate() {
            let k = usize::from(v.ends_with("_y"));
            for x in [b.low[j], b.high[j], mean[j]] {
                if x.is_finite() {
                    lo[k] = lo[k].min(x);
                    hi[k] = hi[k].max(x);
                }
            }
        }
    }
    for k in 0..2 {
        if lo[k] > hi[k] {
            (lo[k], hi[k]) = (0.0, 1.0);
        }
    }
    (lo, hi, Units::guess(lo.into_iter().chain(hi)))
}

/// A label on the map: its text, anchor (map coordinates), colour, and the half size of
/// the box it names (to tell whether two labels name the same place).
struct Label {
    text: String,
    at: (f64, f64),
    colour: RGBColor,
    half: f64,
}

/// The line each label takes at its place: labels of boxes at one place (several
/// objects' symbols, or overlapping symbols of one object) are stacked, one per line.
fn label_lines(labels: &[Label]) -> Vec<i32> {
    let mut lines = vec![0; labels.len()];
    for i in 0..labels.len() {
        let (l, near) = (&labels[i], |m: &Label| {
            let d = m.half.max(labels[i].half) * 2.0;
            m.half > 0.0
                && (m.at.0 - labels[i].at.0).abs() <= d
                && (m.at.1 - labels[i].at.1).abs() <= d
        });
        if l.half > 0.0 {
            lines[i] = labels[..i].iter().filter(|m| near(m)).count() as i32;
        }
    }
    lines
}

/// The map panel: boxes, bands, means, labels and the legend.
fn draw_map(model: &SkillModel, plan: &Plan, area: &Area) -> Result<(), PictureError> {
    let (lo, hi, units) = map_extent(model, plan);
    let (_, below) = area.split_vertically(20);
    let mut map = plot::map(&below, units, lo, hi, 0.12)?;
    let ((h0, h1), (v0, v1)) = {
        let r = map.chart.plotting_area().get_x_range();
        let s = map.chart.plotting_area().get_y_range();
        ((r.start, r.end), (s.start, s.end))
    };
    let mut labels = Vec::new();
    let mut shown = vec![false; plan.objects.len()];
    // Bands first, boxes over them.
    let mut order: Vec<usize> = (0..model.symbols.len()).collect();
    order.sort_by_key(|&s| {
        model
            .factor_of(s)
            .map_or(0, |f| model.factors[f].variables.len())
    });
    for s in order {
        let sym = &model.symbols[s];
        let Some(f) = model.factor_of(s).filter(|&f| plan.on_map[f]) else {
            continue;
        };
        let vars = &model.factors[f].variables;
        let obj = plan
            .objects
            .iter()
            .position(|(n, _, _)| n == object_of(&vars[0]));
        let k = obj.unwrap_or(0);
        if let Some(o) = obj {
            shown[o] = true;
        }
        let dark = plan.colour_of(&vars[0], k);
        let b = model.bounds(s);
        let (mean, _) = sym.grounding.mean_sd();
        let name = sym.name.clone();
        let clip = |v: f64, a: f64, z: f64| v.clamp(a.min(z), a.max(z));
        if vars.len() == 2 {
            let ix = usize::from(!vars[0].ends_with("_x"));
            let iy = 1 - ix;
            // Objects share places: each object's boxes are inset by 2 px more than
            // the previous object's, so that all frames stay visible.
            let inset = 2.0 * k as f64 * map.per_pixel;
            let p = map.at(b.low[ix], b.low[iy]);
            let q = map.at(b.high[ix], b.high[iy]);
            let (a0, a1) = (p.0.min(q.0) + inset, p.0.max(q.0) - inset);
            let (c0, c1) = (p.1.min(q.1) + inset, p.1.max(q.1) - inset);
            let (a0, a1, c0, c1) = (
                clip(a0, h0, h1),
                clip(a1, h0, h1),
                clip(c0, v0, v1),
                clip(c1, v0, v1),
            );
            let fill = lighter(dark, 0.75).filled();
            map.chart
                .draw_series([Rectangle::new([(a0, c0), (a1, c1)], fill)])?;
            map.chart
                .draw_series([Rectangle::new([(a0, c0), (a1, c1)], dark.stroke_width(2))])?;
            let m = map.at(mean[ix], mean[iy]);
            map.chart.draw_series([Circle::new(m, 3, dark.filled())])?;
            labels.push(Label {
                text: name,
                at: (a1.max(a0) + inset, c0.max(c1) + inset),
                colour: dark,
                half: (a1 - a0).abs().max((c1 - c0).abs()) / 2.0,
            });
        } else {
            let along_x = vars[0].ends_with("_x");
            draw_band(
                &mut map,
                &b.low[..1],
                &b.high[..1],
                along_x,
                dark,
                &name,
                &mut labels,
            )?;
        }
    }
    draw_labels(&mut map, &labels)?;
    draw_arrows(&mut map, &plan.arrows)?;
    let entries: Vec<(String, RGBColor)> = plan
        .objects
        .iter()
        .enumerate()
        .filter(|(i, _)| shown[*i])
        .map(|(i, (name, _, _))| (format!("{name}'s symbols"), lighter(colour(name, i), 0.5)))
        .collect();
    plot::legend(area, &entries, (MAP_LEGEND_X, 0))?;
    Ok(())
}

/// A symbol over one coordinate: a band across the whole map between `lo` and `hi` of
/// x (`along_x`) or y, labelled at its start.
fn draw_band(
    map: &mut plot::Map,
    lo: &[f64],
    hi: &[f64],
    along_x: bool,
    dark: RGBColor,
    name: &str,
    labels: &mut Vec<Label>,
) -> Result<(), PictureError> {
    let r = map.chart.plotting_area().get_x_range();
    let s = map.chart.plotting_area().get_y_range();
    // The band's two edges in map coordinates; the other axis spans the whole map.
    let (p, q) = if along_x {
        (map.at(lo[0], 0.0), map.at(hi[0], 0.0))
    } else {
        (map.at(0.0, lo[0]), map.at(0.0, hi[0]))
    };
    let horizontal_band = (p.1 - q.1).abs() > (p.0 - q.0).abs();
    let (c0, c1) = if horizontal_band {
        (
            (r.start, p.1.clamp(s.start, s.end)),
            (r.end, q.1.clamp(s.start, s.end)),
        )
    } else {
        (
            (p.0.clamp(r.start, r.end), s.start),
            (q.0.clamp(r.start, r.end), s.end),
        )
    };
    map.chart
        .draw_series([Rectangle::new([c0, c1], dark.mix(0.12).filled())])?;
    map.chart
        .draw_series([Rectangle::new([c0, c1], dark.stroke_width(1))])?;
    let at = if horizontal_band {
        (r.start + 4.0 * map.per_pixel, c0.1.max(c1.1))
    } else {
        (c0.0.min(c1.0), s.end)
    };
    labels.push(Label {
        text: name.to_string(),
        at,
        colour: dark,
        half: 0.0,
    });
    Ok(())
}

/// The new skills' moves: a thick line with a head at its end, the skill's name at its
/// middle.
fn draw_arrows(map: &mut plot::Map, arrows: &[Arrow]) -> Result<(), PictureError> {
    for a in arrows {
        let p = map.at(a.from[0], a.from[1]);
        let q = map.at(a.to[0], a.to[1]);
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let len = (dx * dx + dy * dy).sqrt();
        if len <= 0.0 {
            continue;
        }
        // The head: 14 px back from the end, 6 px to each side.
        let (ux, uy) = (dx / len, dy / len);
        let (back, side) = (14.0 * map.per_pixel, 6.0 * map.per_pixel);
        let base = (q.0 - ux * back, q.1 - uy * back);
        let head = vec![
            q,
            (base.0 - uy * side, base.1 + ux * side),
            (base.0 + uy * side, base.1 - ux * side),
        ];
        map.chart
            .draw_series([PathElement::new(vec![p, base], INK.stroke_width(3))])?;
        map.chart.draw_series([Polygon::new(head, INK.filled())])?;
        let mid = ((p.0 + q.0) / 2.0, (p.1 + q.1) / 2.0);
        map.chart.draw_series([EmptyElement::at(mid)
            + Circle::new((0, 0), 4, a.colour.filled())
            + Text::new(a.skill.clone(), (8, -8), font(14.0, INK))])?;
    }
    Ok(())
}

/// The labels, each right of its anchor (a box's top right corner, a band's start),
/// stacked where several name one place.
fn draw_labels(map: &mut plot::Map, labels: &[Label]) -> Result<(), PictureError> {
    let lines = label_lines(labels);
    map.chart
        .draw_series(labels.iter().zip(lines).map(|(l, line)| {
            let dy = if l.half > 0.0 { line * 15 } else { -16 };
            EmptyElement::at(l.at) + Text::new(l.text.clone(), (6, dy), font(13.0, l.colour))
        }))?;
    Ok(())
}

/// A finite interval around `[lo, hi]`, widened when it is empty or a point.
fn span(lo: f64, hi: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        let c = if lo.is_finite() { lo } else { 0.0 };
        (c - 0.5, c + 0.5)
    } else {
        let pad = (hi - lo) * 0.06;
        (lo - pad, hi + pad)
    }
}

/// One strip: the symbols of factor `f` over its `j`-th variable as labelled bars.
fn draw_strip(
    model: &SkillModel,
    plan: &Plan,
    f: usize,
    j: usize,
    area: &Area,
) -> Result<(), PictureError> {
    let syms = model.symbols_of(f);
    let var = &model.factors[f].variables[j];
    let dark = plan.colour_of(var, f);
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
    let unit = if ["_x", "_y", "_z"].iter().any(|s| var.ends_with(s)) {
        let (lo, hi, _) = map_extent(model, plan);
        format!(
            "({})",
            Units::guess(lo.into_iter().chain(hi).chain([a, z])).symbol()
        )
    } else {
        "(component value, no unit)".to_string()
    };
    let mut chart = ChartBuilder::on(area)
        .margin_left(12)
        .margin_right(24)
        .margin_top(4)
        .x_label_area_size(34)
        .y_label_area_size(64)
        .build_cartesian_2d(a..z, 0.0..2.0)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_labels(8)
        .x_desc(format!("{var} {unit}"))
        .label_style(font(12.0, INK))
        .axis_desc_style(font(13.0, INK))
        .bold_line_style(RGBColor(230, 230, 230))
        .light_line_style(WHITE)
        .draw()?;
    for (n, &s) in syms.iter().enumerate() {
        let b = model.bounds(s);
        let lane = (n % 2) as f64;
        let (p0, p1) = (b.low[j].clamp(a, z), b.high[j].clamp(a, z));
        let shade = if n % 2 == 0 {
            dark
        } else {
            lighter(dark, 0.35)
        };
        let (y0, y1) = (lane + 0.15, lane + 0.55);
        chart.draw_series([Rectangle::new([(p0, y0), (p1, y1)], shade.filled())])?;
        let (mean, _) = model.symbols[s].grounding.mean_sd();
        let m = mean[j].clamp(a, z);
        chart.draw_series([PathElement::new(
            vec![(m, lane + 0.05), (m, lane + 0.65)],
            INK,
        )])?;
        let name = &model.symbols[s].name;
        chart.draw_series([
            EmptyElement::at((p1, y1)) + Text::new(name.to_string(), (4, -2), font(12.0, INK))
        ])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domains::by_name;
    use crate::plot::tests::{dark_in, decode};

    #[test]
    fn symbol_pictures_have_a_title_a_map_and_strips() {
        let m = by_name("blocks").expect("blocks").ground_truth();
        let png = symbols_png(&m).expect("draws");
        assert_eq!(
            png,
            symbols_png(&m).expect("draws"),
            "same model, same bytes"
        );
        let (w, h, px) = decode(&png);
        let plan = Plan::new(&m);
        // Blocks: the x-y factors and green's x and y on the map, three heights in strips.
        assert_eq!(plan.strips.len(), 3);
        assert_eq!((w as usize, h as usize), (W, 64 + MAP_H + 3 * STRIP_H + 8));
        assert!(dark_in(&png, (10, 8), (400, 34)) > 100, "no title");
        // The red block's colour is on the map (its symbols' frames).
        let red = colour("red", 0);
        let map_rows = 64 * w as usize * 3..(64 + MAP_H) * w as usize * 3;
        assert!(px[map_rows].chunks(3).any(|c| c == [red.0, red.1, red.2]));
        // Another model draws another picture.
        let v = by_name("vials").expect("vials").ground_truth();
        assert_ne!(symbols_png(&v).expect("draws"), png);
    }

    #[test]
    fn a_camera_model_draws_its_components_and_factor_panels() {
        let mut m = by_name("plates").expect("plates").ground_truth();
        let plain = decode(&symbols_png(&m).expect("draws")).1 as usize;
        // Two image components under the positions' names, as a learned model has.
        m.projection = Some(crate::skills::Projection {
            width: 12,
            height: 8,
            mean: vec![0.0; 96],
            rows: vec![(0..96).map(f64::from).collect(), vec![1.0; 96]],
            scale: vec![1.0, 1.0],
        });
        let (_, h, _) = decode(&symbols_png(&m).expect("draws"));
        let comps = components_height(m.projection.as_ref().expect("set above"));
        assert_eq!(h as usize, plain + comps);
        // A factor of two variables off the map gets a panel of its own.
        m.factors[0].variables = vec!["ic0".into(), "ic1".into()];
        let plan = Plan::new(&m);
        assert_eq!(plan.pairs, [0]);
        assert!(plan.strips.is_empty());
        symbols_png(&m).expect("draws");
    }

    #[test]
    fn labels_at_one_place_stack_and_bands_do_not() {
        let l = |x: f64, half: f64| Label {
            text: "s".into(),
            at: (x, 0.0),
            colour: INK,
            half,
        };
        let labels = [l(0.0, 0.01), l(0.001, 0.01), l(0.5, 0.01), l(0.0, 0.0)];
        assert_eq!(label_lines(&labels), [0, 1, 0, 0]);
    }
}

#[cfg(test)]
mod repair_tests {
    use super::*;
    use crate::domains::by_name;

    #[test]
    fn a_repair_draws_the_new_skills_moves() {
        let d = by_name("blocks").expect("blocks");
        let m = d.ground_truth();
        let rep = d.expected_repairs();
        let unreal1 = rep.iter().find(|r| r.task == "unreal1").expect("unreal1");
        let plan = Plan::new(&m);
        // c_to_f: green from C (x 0.70, y -0.30) to F (x 0.55, y -0.45).
        let a = arrows(&m, &plan, &unreal1.add);
        assert_eq!(a.len(), 1, "{a:?}");
        assert_eq!(a[0].skill, "c_to_f");
        for (got, want) in a[0]
            .from
            .iter()
            .chain(&a[0].to)
            .zip([0.70, -0.30, 0.55, -0.45])
        {
            assert!((got - want).abs() < 0.01, "{a:?}");
        }
        let png = repair_png(&m, &unreal1.add).expect("draws");
        assert_ne!(png, symbols_png(&m).expect("draws"), "the arrow is drawn");
    }
}
