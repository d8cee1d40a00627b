//! `taskrepair demo` end to end on the bundled data (plates and vials, two repair
//! methods, a short time per method), then `taskrepair report` on what it wrote.

use std::path::{Path, PathBuf};
use std::process::Command;
use taskrepair::cli::demo::summary::DemoSummary;

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("taskrepair-demo-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_taskrepair"))
}

#[test]
fn demo_learns_synthesizes_explains_repairs_and_reports() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = out_dir("plates-vials");
    let run = bin()
        .args([
            "demo",
            "--domains",
            "plates,vials",
            "--methods",
            "sat,synthesis",
        ])
        .args(["--time-per-run", "5", "--runs", "20", "--out"])
        .arg(&out)
        .arg("--datasets")
        .arg(root.join("datasets"))
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(0), "stderr:\n{stderr}");
    let text = std::fs::read_to_string(out.join("summary.json")).expect("summary.json");
    let summary: DemoSummary = serde_json::from_str(&text).expect("parses");
    let names: Vec<&str> = summary.domains.iter().map(|d| d.domain.as_str()).collect();
    assert_eq!(names, ["plates", "vials"]);
    for d in &summary.domains {
        assert!(
            d.learn.symbols > 0 && d.learn.partitions > 0,
            "{}",
            d.domain
        );
        assert!(out.join(&d.model).is_file());
        let base = d.tasks.iter().find(|t| t.task == "base").expect("base");
        assert!(base.realizable, "{}: base", d.domain);
        let sim = base.simulation.as_ref().expect("simulated");
        assert_eq!(sim.runs, 20);
        assert!(sim.runs_all_goals > 0, "{}: {sim:?}", d.domain);
        let unreal: Vec<_> = d.tasks.iter().filter(|t| !t.expected_realizable).collect();
        assert!(!unreal.is_empty(), "{}", d.domain);
        for t in unreal {
            assert!(!t.realizable, "{}/{}", d.domain, t.task);
            let e = t.explanation.as_ref().expect("explained");
            assert!(e.core_lines > 0);
            let explained = std::fs::read_to_string(out.join(&e.text)).expect("explanation");
            assert!(explained.contains("minimal core"), "{explained}");
            assert_eq!(t.repairs.len(), 2);
            assert!(t.repairs.iter().all(|r| r.verified > 0), "{:?}", t.repairs);
            let a = t.applied.as_ref().expect("a repair applied");
            let sim = a
                .simulation
                .as_ref()
                .expect("the repaired task is realizable");
            assert!(sim.runs_all_goals > 0, "{}/{}: {sim:?}", d.domain, t.task);
            // The suggested skills ran as scripted moves in the repaired runs.
            assert!(sim.scripted_moves > 0, "{}/{}: {sim:?}", d.domain, t.task);
            // The applied repair is drawn: a PNG the report links.
            let png = a.png.as_ref().expect("the repair drawn");
            let bytes = std::fs::read(out.join(png)).expect("repair picture");
            assert!(bytes.starts_with(b"\x89PNG"), "{png}");
            let jsonl = std::fs::read_to_string(out.join(&t.repairs[0].jsonl)).expect("jsonl");
            assert!(jsonl
                .lines()
                .last()
                .is_some_and(|l| l.contains("\"kind\":\"summary\"")));
        }
    }
    // The report: both tables with the figures of the summary.
    let readme = std::fs::read_to_string(out.join("README.md")).expect("README.md");
    assert!(readme.contains("## Table 1") && readme.contains("## Table 2"));
    for d in &summary.domains {
        let row = readme
            .lines()
            .find(|l| l.starts_with(&format!("| {} | ", d.domain)))
            .expect("a Table 1 row");
        assert!(
            row.contains(&format!("| {} (", d.learn.symbols)),
            "symbols in {row}"
        );
    }
    assert!(
        readme.contains("| 5 | plates | unreal5 | sat |"),
        "{readme}"
    );
    assert!(
        readme.contains("| 6 | vials | unreal6 | synthesis |"),
        "{readme}"
    );
    // `report` writes the same file again from summary.json.
    std::fs::remove_file(out.join("README.md")).expect("removes");
    let rep = bin()
        .args(["report", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert_eq!(rep.status.code(), Some(0));
    assert_eq!(
        std::fs::read_to_string(out.join("README.md")).expect("rewritten"),
        readme
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn report_without_a_demo_is_an_error_that_says_what_to_run() {
    let out = out_dir("empty");
    std::fs::create_dir_all(&out).expect("mkdir");
    let rep = bin()
        .args(["report", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert_eq!(rep.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&rep.stderr).contains("taskrepair demo"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn demo_refuses_an_unknown_domain_before_any_work() {
    let out = out_dir("unknown");
    let rep = bin()
        .args(["demo", "--domains", "kitchen", "--out"])
        .arg(&out)
        .output()
        .expect("runs");
    assert_eq!(rep.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&rep.stderr).contains("no such domain"));
    assert!(!out.exists());
}
