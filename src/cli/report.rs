//! `taskrepair report`: `DIR/README.md` from what `demo` wrote in `DIR/summary.json`:
//! the paper's Table 1 (learning) and Table 2 (repair), each beside the paper's
//! numbers, the closed-loop runs, and links to the pictures and explanations.

use super::demo::summary::{DemoSummary, MethodResult, SimFigures};
use super::output::write_atomic;
use super::CliError;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `taskrepair report`.
#[derive(clap::Args, Debug)]
#[command(
    after_help = "Example:\n  taskrepair demo --out report && taskrepair report --out report\n\n\
Exit code 0: written; 1: no summary.json in the folder (run `taskrepair demo` first) or \
an I/O error."
)]
pub struct ReportArgs {
    /// The folder `demo` wrote (it holds `summary.json`); `README.md` is written there.
    #[arg(long, value_name = "DIR", default_value = "report")]
    pub out: PathBuf,
}

/// The paper's Table 1 row of a domain: given skills, partitioned skills, symbols,
/// pre/post pairs, formulas of φ_skills.
fn paper_table1(domain: &str) -> Option<[usize; 5]> {
    match domain {
        "blocks" => Some([9, 20, 19, 1052, 83]),
        "plates" => Some([6, 7, 9, 100, 35]),
        "vials" => Some([48, 48, 18, 860, 195]),
        _ => None,
    }
}

/// The paper's Table 2 row of a task: (enumeration suggestions, seconds), (synthesis
/// suggestions, seconds); the vials enumeration was stopped midway.
fn paper_table2(task: &str) -> Option<((u32, f64), (u32, f64))> {
    match task {
        "unreal1" => Some(((6, 163.2), (50, 70.0))),
        "unreal2" => Some(((3, 171.6), (36, 47.0))),
        "unreal3" => Some(((68, 6420.0), (32, 49.0))),
        "unreal4" => Some(((17, 2868.0), (35, 32.0))),
        "unreal5" => Some(((9, 1214.0), (1, 1.1))),
        "unreal6" => Some(((22, 25167.0), (25, 381.0))),
        _ => None,
    }
}

/// Runs `report`; returns 0.
pub fn run(args: &ReportArgs) -> Result<i32, CliError> {
    let path = args.out.join("summary.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        CliError::Other(format!(
            "{}: {e} (run `taskrepair demo --out {}` first)",
            path.display(),
            args.out.display()
        ))
    })?;
    let summary: DemoSummary = serde_json::from_str(&text)
        .map_err(|e| CliError::Other(format!("{}: {e}", path.display())))?;
    let readme = write_report(&args.out, &summary)?;
    say!("wrote {}", readme.display())?;
    Ok(0)
}

/// Writes `out/README.md` for `summary`; its path.
pub fn write_report(out: &Path, summary: &DemoSummary) -> Result<PathBuf, CliError> {
    let path = out.join("README.md");
    write_atomic(&path, render(summary).as_bytes())?;
    Ok(path)
}

/// The report as Markdown.
pub fn render(s: &DemoSummary) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "# taskrepair demo report\n");
    let _ = writeln!(
        t,
        "Written by `{}` in {:.1} s on {} cores{}. Every model here is learned from the \
         bundled transitions (`datasets/<domain>/transitions.csv`); every task is the \
         domain's own, posed over the learned model.\n",
        s.command,
        s.seconds,
        s.cores,
        s.load.map_or(String::new(), |l| format!(
            " (load average {l:.2} at the end)"
        ))
    );
    table1(&mut t, s);
    table2(&mut t, s);
    closed_loop(&mut t, s);
    figures(&mut t, s);
    t
}

fn table1(t: &mut String, s: &DemoSummary) {
    let _ = writeln!(t, "## Table 1: learning (paper's numbers in parentheses)\n");
    let _ = writeln!(
        t,
        "| domain | given skills | partitioned skills | symbols | factors | formulas in φ_skills | transitions | learn seconds |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    for d in &s.domains {
        let l = &d.learn;
        let p = paper_table1(&d.domain);
        let with = |ours: usize, k: usize| match p {
            Some(p) => format!("{ours} ({})", p[k]),
            None => ours.to_string(),
        };
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} |",
            d.domain,
            with(l.given_skills, 0),
            with(l.partitions, 1),
            with(l.symbols, 2),
            l.factors,
            with(l.formulas, 4),
            with(l.transitions, 3),
            l.seconds
        );
    }
    let _ = writeln!(
        t,
        "\nThe paper lists no factors or learning times. Our simulated robots generate the \
         data, so counts differ where the paper's robots and ours differ (`datasets/README.md`).\n"
    );
}

fn method_cell(r: &MethodResult) -> [String; 5] {
    let opt = |v: Option<String>| v.unwrap_or_else(|| "-".into());
    let more = if r.complete { "" } else { "+" };
    [
        format!("{}{more}", r.suggestions),
        opt(r.minimal_repairs.map(|v| format!("{v}{more}"))),
        opt(r.working_combinations.map(|v| v.to_string())),
        format!("{:.2}", r.seconds),
        r.game_solves.to_string(),
    ]
}

fn table2(t: &mut String, s: &DemoSummary) {
    let _ = writeln!(
        t,
        "## Table 2: repair (paper's numbers in the last column)\n"
    );
    let _ = writeln!(
        t,
        "| spec | domain | task | method | n | suggestions | minimal repairs | Algorithm 1's working combinations | seconds | game solves | verified | paper: suggestions, seconds |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for d in &s.domains {
        for task in &d.tasks {
            let spec = task.task.trim_start_matches("unreal");
            let paper = paper_table2(&task.task);
            for r in &task.repairs {
                let [sug, min, work, secs, solves] = method_cell(r);
                let p = match (paper, r.method.as_str()) {
                    (Some((_, (n, sec))), "synthesis") => format!("{n}, {sec} s (synthesis)"),
                    (Some(((n, sec), _)), _) => format!("{n}, {sec} s (enumeration)"),
                    (None, _) => "-".into(),
                };
                let _ = writeln!(
                    t,
                    "| {spec} | {} | {} | {} | {} | {sug} | {min} | {work} | {secs} | {solves} | {}/{} | {p} |",
                    d.domain, task.task, r.method, r.max_new, r.verified, r.verify_tried
                );
            }
        }
    }
    let _ = writeln!(
        t,
        "\n`+`: the run stopped at the demo's time limit per method (`--time-per-run`) \
         before it finished; the count is what it found until then. `sat` and `enumerate` \
         search without verifying (their seconds are the search's, as `repair-bench`); the \
         demo then verifies their first suggestions (the `verified` column: encoded from \
         scratch, solved, strategy checked). `synthesis` verifies every suggestion before \
         it reports it. The paper's enumeration count is Algorithm 1's working \
         combinations; its seconds are its machine's.\n"
    );
}

fn sim_cells(sim: Option<&SimFigures>) -> String {
    match sim {
        None => "- | - | - | - | -".into(),
        Some(s) => format!(
            "{}/{} | {} | {} | {} | {}",
            s.runs_all_goals,
            s.runs,
            s.safety_violations,
            s.no_symbol_steps + s.ambiguous_steps,
            s.refused_skills,
            if s.scripted_moves + s.unreachable_moves > 0 {
                format!("{} ({} unreachable)", s.scripted_moves, s.unreachable_moves)
            } else {
                "-".into()
            }
        ),
    }
}

fn closed_loop(t: &mut String, s: &DemoSummary) {
    let _ = writeln!(t, "## Closed loop\n");
    let _ = writeln!(
        t,
        "Each realizable task, and each repaired one, run on its simulator; suggested \
         skills run as scripted moves (refused outside their precondition; the objects \
         moved to a configuration whose sensed symbols are an outcome's).\n"
    );
    let _ = writeln!(
        t,
        "| domain | task | model | runs reaching every goal | safety violations | sensing steps naming no state | refused skills | scripted moves |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    for d in &s.domains {
        for task in &d.tasks {
            if let Some(sim) = &task.simulation {
                let _ = writeln!(
                    t,
                    "| {} | {} | {} | {} |",
                    d.domain,
                    task.task,
                    task.model,
                    sim_cells(Some(sim))
                );
            }
            if let Some(a) = &task.applied {
                let _ = writeln!(
                    t,
                    "| {} | {} repaired | + {} suggestion {}: {} | {} |",
                    d.domain,
                    task.task,
                    a.method,
                    a.index,
                    a.words.join("; ").replace('|', "\\|"),
                    sim_cells(a.simulation.as_ref())
                );
            }
        }
    }
    t.push('\n');
}

fn figures(t: &mut String, s: &DemoSummary) {
    let _ = writeln!(t, "## Figures and files\n");
    for d in &s.domains {
        let _ = writeln!(t, "### {}\n", d.domain);
        let _ = writeln!(t, "- learned model: [{}]({})", d.model, d.model);
        if let Some(p) = &d.symbols_png {
            let _ = writeln!(
                t,
                "- learned symbol groundings (paper Figure 4):\n\n  ![{p}]({p})\n"
            );
        }
        for task in &d.tasks {
            let _ = writeln!(
                t,
                "- `{}` ({}): spec [{}]({})",
                task.task, task.model, task.spec, task.spec
            );
            if let Some(p) = task.simulation.as_ref().and_then(|s| s.png.as_ref()) {
                let _ = writeln!(t, "  - first closed-loop run:\n\n    ![{p}]({p})\n");
            }
            if let Some(e) = &task.explanation {
                let _ = writeln!(t, "  - explanation: [{}]({})", e.text, e.text);
            }
            for r in &task.repairs {
                let _ = writeln!(
                    t,
                    "  - {} suggestions: [{}]({})",
                    r.method, r.jsonl, r.jsonl
                );
            }
            if let Some(a) = &task.applied {
                let _ = writeln!(t, "  - repaired model: [{}]({})", a.model, a.model);
                if let Some(p) = &a.png {
                    let _ = writeln!(
                        t,
                        "  - the applied repair on the domain (each new skill's move):\n\n    ![{p}]({p})\n"
                    );
                }
                if let Some(p) = a.simulation.as_ref().and_then(|s| s.png.as_ref()) {
                    let _ = writeln!(
                        t,
                        "  - first closed-loop run of the repaired task:\n\n    ![{p}]({p})\n"
                    );
                }
            }
        }
        t.push('\n');
    }
}
