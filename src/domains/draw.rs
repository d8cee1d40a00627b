//! `simulate --png` and the camera half of `learn --png`: pictures drawn with `plotters`
//! and the bundled font ([`crate::plot`]).
//!
//! A run ([`run_png`]): under a title with the run's figures, the map (the table from
//! above in the orientation of [`Units`], the domain's named places as labelled grey
//! markers, every sensed position of every object as a dot in its colour, its path as
//! a faint line, start and end marked) and the timeline: one row per skill that ran,
//! named, against a time axis in steps. Consecutive steps of one skill are one bar
//! (labelled with its length when it spans several steps), coloured by the object the
//! skill moved; one row per user input shows where it was true. Long runs show their
//! first [`TIMELINE_STEPS`] steps, with the whole run's count per skill beside each row.

use super::simulate::RunReport;
use super::{Domain, Place};
use crate::plot::{self, colour, font, lighter, objects, Area, PictureError, Units, GREY, INK};
use plotters::prelude::*;

/// Width of a run picture.
const W: usize = 1000;
/// Height of a run picture's map panel.
const MAP_H: usize = 430;
/// Height of one timeline row.
const ROW_H: usize = 22;
/// The most steps a timeline draws; a longer run shows its first steps and a note.
pub const TIMELINE_STEPS: usize = 200;

/// The run as PNG bytes.
pub fn run_png(domain: &dyn Domain, run: &RunReport) -> Result<Vec<u8>, String> {
    draw_run(domain, run).map_err(|e| e.to_string())
}

/// A bar of the timeline: `len` steps of one skill from step `start`, in `colour`.
#[derive(Clone, Debug, PartialEq)]
struct Bar {
    row: usize,
    start: usize,
    len: usize,
    colour: RGBColor,
}

/// The timeline's rows (skill names, then one per user input) and bars, for the first
/// `shown` steps: consecutive steps of one skill that moved the same object merge.
fn timeline(domain: &dyn Domain, run: &RunReport, shown: usize) -> (Vec<String>, Vec<Bar>) {
    let skills = domain.skills();
    let objs = objects(&domain.state_variables());
    let ran: Vec<usize> = (0..skills.len())
        .filter(|&k| run.skills.iter().take(shown).any(|s| *s == skills[k]))
        .collect();
    let mut rows: Vec<String> = ran.iter().map(|&k| skills[k].clone()).collect();
    let mut bars: Vec<Bar> = Vec::new();
    for (t, name) in run.skills.iter().take(shown).enumerate() {
        let Some(row) = ran.iter().position(|&k| skills[k] == *name) else {
            continue;
        };
        // The object that moved: the one whose location changed.
        let moved = match (run.worlds.get(t), run.worlds.get(t + 1)) {
            (Some(a), Some(b)) => a.at.iter().zip(&b.at).position(|(x, y)| x != y),
            _ => None,
        };
        let c = match moved {
            Some(o) => objs.get(o).map_or(GREY, |(n, _, _)| colour(n, o)),
            None => RGBColor(170, 170, 170),
        };
        push_step(&mut bars, row, t, c);
    }
    let users = run.inputs.first().map_or(0, Vec::len);
    for j in 0..users {
        let row = rows.len();
        rows.push(format!("user input {j}"));
        // inputs[t + 1] is what the user set after step t.
        for (t, u) in run.inputs.iter().skip(1).take(shown).enumerate() {
            if u.get(j) == Some(&1) {
                push_step(&mut bars, row, t, INK);
            }
        }
    }
    (rows, bars)
}

/// Extends the last bar of `row` by step `t` when it ends just before it in the same
/// colour, else starts a new bar.
fn push_step(bars: &mut Vec<Bar>, row: usize, t: usize, colour: RGBColor) {
    if let Some(b) = bars.iter_mut().rev().find(|b| b.row == row) {
        if b.start + b.len == t && b.colour == colour {
            b.len += 1;
            return;
        }
    }
    bars.push(Bar {
        row,
        start: t,
        len: 1,
        colour,
    });
}

/// [`run_png`] with a typed error.
pub fn draw_run(domain: &dyn Domain, run: &RunReport) -> Result<Vec<u8>, PictureError> {
    let shown = run.skills.len().min(TIMELINE_STEPS);
    let (rows, bars) = timeline(domain, run, shown);
    let head = 88;
    let line_h = rows.len().max(1) * ROW_H + 80;
    let h = head + MAP_H + line_h;
    plot::render(W, h, |root| {
        root.fill(&WHITE)?;
        let title = format!(
            "{}: a closed-loop run of {} steps",
            domain.name(),
            run.steps
        );
        let note = format!(
            "Goals reached per goal (steps): {:?}; safety violations {}; sensing steps with no \
             symbol {}, with two {}; refused skills {}{}",
            run.goals_reached,
            run.safety_violations,
            run.no_symbol_steps,
            run.ambiguous_steps,
            run.refused_skills,
            if run.stopped_unknown > 0 {
                "; stopped: unknown state"
            } else {
                ""
            }
        );
        plot::title(root, &title, &note)?;
        let (_, body) = root.split_vertically(head as u32);
        let (map_area, line_area) = body.split_vertically(MAP_H as u32);
        draw_run_map(domain, run, root, &map_area)?;
        draw_timeline(run, &rows, &bars, shown, &line_area)
    })
}

/// The map panel of a run, with its legend in the header row above it.
fn draw_run_map(
    domain: &dyn Domain,
    run: &RunReport,
    root: &Area,
    area: &Area,
) -> Result<(), PictureError> {
    let vars = domain.state_variables();
    let objs = objects(&vars);
    let places = domain.places();
    // The states of the timeline's steps and the last one (a run cut by a time limit
    // may have millions: the picture stays the same size and as fast to draw).
    let cut = run.states.len().saturating_sub(1).min(TIMELINE_STEPS + 1);
    let drawn: Vec<&Vec<f64>> = run.states[..cut].iter().chain(run.states.last()).collect();
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    let points = drawn
        .iter()
        .flat_map(|s| objs.iter().map(|&(_, ix, iy)| [s[ix], s[iy]]));
    for p in points.chain(places.iter().map(|p| p.xy)) {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if objs.is_empty() || lo[0] > hi[0] {
        root.draw(&Text::new(
            "(no object positions to draw)",
            (14, 70),
            font(13.0, GREY),
        ))?;
        return Ok(());
    }
    let units = Units::guess(lo.into_iter().chain(hi));
    let mut map = plot::map(area, units, lo, hi, 0.10)?;
    draw_places(&mut map, &places)?;
    let mut entries = Vec::new();
    for (i, (name, ix, iy)) in objs.iter().enumerate() {
        let c = colour(name, i);
        // Each object's path is offset by 2 px from the previous one's, so that moves
        // of objects sharing places stay visible.
        let d = (2.0 * i as f64 - 2.0) * map.per_pixel;
        let pts: Vec<(f64, f64)> = drawn
            .iter()
            .map(|s| map.at(s[*ix], s[*iy]))
            .map(|(a, b)| (a + d, b + d))
            .collect();
        map.chart
            .draw_series([PathElement::new(pts.clone(), lighter(c, 0.55))])?;
        map.chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 2, c.mix(0.6).filled())))?;
        if let (Some(&a), Some(&z)) = (pts.first(), pts.last()) {
            map.chart
                .draw_series([Circle::new(a, 7, c.stroke_width(2))])?;
            map.chart.draw_series([Circle::new(z, 6, c.filled())])?;
        }
        entries.push((name.clone(), c));
    }
    let x = plot::legend(root, &entries, (14, 62))?;
    let style = font(13.0, INK);
    root.draw(&Circle::new((x + 7, 70), 6, INK.stroke_width(2)))?;
    root.draw(&Text::new("start", (x + 18, 62), style.clone()))?;
    root.draw(&Circle::new((x + 74, 70), 5, INK.filled()))?;
    root.draw(&Text::new(
        "end; dots: sensed positions; grey squares: named places",
        (x + 84, 62),
        style,
    ))?;
    Ok(())
}

/// The domain's named places: a grey square each, named once per place (objects that
/// share a place share its label).
fn draw_places(map: &mut plot::Map, places: &[Place]) -> Result<(), PictureError> {
    let mut named: Vec<(String, (f64, f64))> = Vec::new();
    for p in places {
        let at = map.at(p.xy[0], p.xy[1]);
        let near = |q: &(f64, f64)| {
            (q.0 - at.0).abs() < 12.0 * map.per_pixel && (q.1 - at.1).abs() < 12.0 * map.per_pixel
        };
        // Places at one spot (blocks' A and the stack AT on it) share one label.
        match named.iter_mut().find(|(_, q)| near(q)) {
            Some((n, _)) if !n.split(" / ").any(|m| m == p.name) => {
                *n = format!("{n} / {}", p.name);
            }
            Some(_) => {}
            None => named.push((p.name.clone(), at)),
        }
    }
    let half = 9.0 * map.per_pixel;
    map.chart.draw_series(named.iter().map(|(_, (a, b))| {
        Rectangle::new(
            [(a - half, b - half), (a + half, b + half)],
            RGBColor(215, 215, 215).filled(),
        )
    }))?;
    map.chart.draw_series(
        named
            .iter()
            .map(|(n, p)| EmptyElement::at(*p) + Text::new(n.clone(), (12, -22), font(13.0, GREY))),
    )?;
    Ok(())
}

/// The timeline panel: named rows, bars, a time axis in steps and per-skill counts.
fn draw_timeline(
    run: &RunReport,
    rows: &[String],
    bars: &[Bar],
    shown: usize,
    area: &Area,
) -> Result<(), PictureError> {
    let style = font(12.0, INK);
    let widest = rows
        .iter()
        .map(|r| area.estimate_text_size(r, &style).map(|(w, _)| w))
        .try_fold(0u32, |m, w| w.map(|w| m.max(w)))?;
    let n = rows.len().max(1) as f64;
    let mut chart = ChartBuilder::on(area)
        .margin_left(14)
        .margin_right(64)
        .margin_top(26)
        .x_label_area_size(40)
        .y_label_area_size(widest + 14)
        .build_cartesian_2d(0.0..shown.max(1) as f64, 0.0..n)?;
    chart
        .configure_mesh()
        .disable_y_mesh()
        .y_labels(0)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .x_desc("step")
        .label_style(font(12.0, INK))
        .axis_desc_style(font(13.0, INK))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(RGBColor(245, 245, 245))
        .draw()?;
    // Row names, right-aligned left of the axis (a categorical axis of our own: the
    // mesh's numeric ticks would not fall on the rows).
    // Row r spans n - r - 1 .. n - r, so that the first row is on top.
    for (r, name) in rows.iter().enumerate() {
        let (w, _) = area.estimate_text_size(name, &style)?;
        chart.draw_series([EmptyElement::at((0.0, n - r as f64 - 0.5))
            + Text::new(name.clone(), (-(w as i32) - 8, -7), style.clone())])?;
    }
    draw_bars(&mut chart, bars, n)?;
    draw_counts(&mut chart, run, rows, shown, n)?;
    Ok(())
}

/// The bars, each labelled with its length when it spans several steps and has room.
fn draw_bars(chart: &mut plot::Chart, bars: &[Bar], n: f64) -> Result<(), PictureError> {
    let (x0, x1) = {
        let r = chart.plotting_area().get_x_range();
        (r.start, r.end)
    };
    let px_per_step = chart.plotting_area().dim_in_pixel().0 as f64 / (x1 - x0);
    for b in bars {
        let top = n - b.row as f64 - 0.15;
        let bottom = n - b.row as f64 - 0.85;
        let (s, e) = (b.start as f64, (b.start + b.len) as f64);
        chart.draw_series([Rectangle::new([(s, bottom), (e, top)], b.colour.filled())])?;
        if b.len > 1 && px_per_step * b.len as f64 > 26.0 {
            chart.draw_series([EmptyElement::at((s, top))
                + Text::new(format!("{}", b.len), (3, 2), font(11.0, WHITE))])?;
        }
    }
    Ok(())
}

/// Per skill row, how often the skill ran in the whole run, right of the timeline; and a
/// note on what the timeline leaves out.
fn draw_counts(
    chart: &mut plot::Chart,
    run: &RunReport,
    rows: &[String],
    shown: usize,
    n: f64,
) -> Result<(), PictureError> {
    let end = chart.plotting_area().get_x_range().end;
    for (r, name) in rows.iter().enumerate() {
        if name.starts_with("user input ") {
            continue;
        }
        let count = run.skills.iter().filter(|s| *s == name).count();
        chart.draw_series([EmptyElement::at((end, n - r as f64 - 0.5))
            + Text::new(format!("{count}x"), (8, -7), font(12.0, GREY))])?;
    }
    let note = if run.skills.len() > shown {
        format!(
            "Timeline: steps 0-{shown} of {}; the counts on the right are over the whole run.",
            run.skills.len()
        )
    } else {
        "Timeline: one row per skill that ran, coloured by the object it moved (grey: none); \
         a bar's number: steps in a row; right: times run."
            .to_string()
    };
    chart
        .draw_series([EmptyElement::at((0.0, n)) + Text::new(note, (0, -22), font(12.0, GREY))])?;
    Ok(())
}

/// An image projection's components alone, as PNG bytes (`learn --png` draws them
/// above the symbols of a camera dataset's model): a title and each component's pixel
/// row as an image, named `component 0`, `component 1`, ... .
pub fn projection_png(p: &crate::skills::Projection) -> Result<Vec<u8>, String> {
    let names: Vec<String> = (0..p.rows.len())
        .map(|i| format!("component {i}"))
        .collect();
    let head = 44;
    let h = head + crate::skills::figure::components_height(p);
    plot::render(W, h, |root| {
        root.fill(&WHITE)?;
        let title = format!("Image projection: {} components", p.rows.len());
        plot::title(root, &title, "")?;
        let (_, body) = root.split_vertically(head as u32);
        crate::skills::figure::draw_components(p, &names, &body)
    })
    .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domains::by_name;
    use crate::plot::tests::{dark_in, decode};
    use rand::SeedableRng;

    /// A run of `steps` steps of `domain` that always takes the first executable skill,
    /// with one user input that is true every third step.
    fn walk(domain: &dyn Domain, steps: usize) -> RunReport {
        let mut rng = crate::skills::ChaCha::seed_from_u64(7);
        let names = domain.skills();
        let mut w = domain.random_world(&mut rng);
        let mut run = RunReport {
            steps,
            ..RunReport::default()
        };
        run.worlds.push(w.clone());
        run.states.push(domain.observe(&w, &mut rng));
        run.inputs.push(vec![0]);
        for t in 0..steps {
            let k = domain.executable(&w).iter().position(|&e| e);
            let k = k.expect("every world of the domains has an executable skill");
            w = domain.execute(&w, k, &mut rng);
            run.skills.push(names[k].clone());
            run.worlds.push(w.clone());
            run.states.push(domain.observe(&w, &mut rng));
            run.inputs.push(vec![u8::from(t % 3 == 0)]);
        }
        run
    }

    #[test]
    fn timeline_rows_are_the_skills_that_ran_and_steps_of_one_skill_merge() {
        let d = by_name("blocks").expect("blocks");
        let run = RunReport {
            steps: 4,
            skills: ["a_to_d", "a_to_d", "-", "d_to_a"]
                .map(String::from)
                .to_vec(),
            inputs: vec![vec![0], vec![1], vec![1], vec![0], vec![1]],
            ..RunReport::default()
        };
        let (rows, bars) = timeline(d.as_ref(), &run, 4);
        // Domain order (d_to_a comes first in blocks' skills), then the input.
        assert_eq!(rows, ["d_to_a", "a_to_d", "user input 0"]);
        let spans: Vec<(usize, usize, usize)> =
            bars.iter().map(|b| (b.row, b.start, b.len)).collect();
        assert_eq!(spans, [(1, 0, 2), (0, 3, 1), (2, 0, 2), (2, 3, 1)]);
        // Without worlds nothing is known to have moved: grey bars.
        assert_eq!(bars[0].colour, RGBColor(170, 170, 170));
        assert_eq!(bars[2].colour, INK);
    }

    #[test]
    fn long_runs_show_only_their_first_steps() {
        let d = by_name("blocks").expect("blocks");
        let run = walk(d.as_ref(), 3 * TIMELINE_STEPS);
        let (_, bars) = timeline(d.as_ref(), &run, TIMELINE_STEPS);
        assert!(!bars.is_empty());
        assert!(bars.iter().all(|b| b.start + b.len <= TIMELINE_STEPS));
        let png = run_png(d.as_ref(), &run).expect("draws");
        let (w, h, _) = decode(&png);
        assert_eq!(w as usize, W);
        assert!(h as usize > 88 + MAP_H, "a timeline under the map");
    }

    #[test]
    fn run_pictures_have_a_title_and_the_same_bytes_every_time() {
        for name in ["blocks", "vials", "plates"] {
            let d = by_name(name).expect("a domain");
            let run = walk(d.as_ref(), 30);
            let png = run_png(d.as_ref(), &run).expect("draws");
            assert_eq!(png, run_png(d.as_ref(), &run).expect("draws"), "{name}");
            let (w, h, _) = decode(&png);
            let (_, bars) = timeline(d.as_ref(), &run, 30);
            let rows = 1 + bars.iter().map(|b| b.row).max().unwrap_or(0);
            assert_eq!(
                (w as usize, h as usize),
                (W, 88 + MAP_H + rows * ROW_H + 80)
            );
            assert!(dark_in(&png, (10, 8), (400, 34)) > 100, "{name}: no title");
            // Row names left of the timeline.
            assert!(
                dark_in(&png, (10, 88 + MAP_H), (120, h as usize)) > 50,
                "{name}"
            );
        }
    }

    #[test]
    fn places_are_named_as_the_ground_truth_symbols() {
        for name in ["blocks", "vials", "plates"] {
            let d = by_name(name).expect("a domain");
            let places = d.places();
            assert!(places.len() >= 6, "{name}");
            let truth = d.ground_truth();
            for p in &places {
                let named = truth.symbols.iter().any(|s| {
                    s.name.starts_with(&p.object)
                        && (s.name.split('_').any(|w| w == p.name)
                            || s.name.contains(&format!("_{}", p.name)))
                });
                assert!(named, "{name}: place {} of {}", p.name, p.object);
            }
        }
    }

    #[test]
    fn a_projection_draws_its_components() {
        let p = crate::skills::Projection {
            width: 12,
            height: 8,
            mean: vec![0.0; 96],
            rows: vec![(0..96).map(f64::from).collect(), vec![1.0; 96]],
            scale: vec![1.0, 1.0],
        };
        let png = projection_png(&p).expect("draws");
        let (_, _, px) = decode(&png);
        // The ramp row spans black to white; the flat row is mid-grey.
        assert!(px.chunks(3).any(|c| c == [128, 128, 128]));
        assert!(px.chunks(3).any(|c| c == [0, 0, 0]));
        assert!(dark_in(&png, (10, 8), (300, 34)) > 50, "no title");
    }
}
