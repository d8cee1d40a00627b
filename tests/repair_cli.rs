//! `taskrepair repair` end to end: the answers and exit codes (a repair found, none up
//! to the size asked, the task already realizable, a model and task that do not fit, a
//! malformed model), the JSON-lines stream and its schema, `--json`, and `--apply`
//! writing a model that `encode` and `synth` take and find realizable.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_taskrepair"))
}

fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("datasets")
        .join(path)
}

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskrepair-repair-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// `repair` of `domain`'s task `task` over `model` (a path under `datasets/`), with
/// `extra` arguments.
fn repair(model: &Path, domain: &str, task: &str, extra: &[&str]) -> Output {
    bin()
        .arg("repair")
        .arg(model)
        .arg(data(&format!("{domain}/tasks/{task}.structuredslugs")))
        .arg("--predicates")
        .arg(data(&format!("{domain}/tasks/{task}.predicates.json")))
        .args(extra)
        .output()
        .expect("runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn an_already_realizable_task_is_not_searched() {
    let out = repair(
        &data("blocks/ground_truth.skills.json"),
        "blocks",
        "base",
        &[],
    );
    assert_eq!(out.status.code(), Some(10), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("realizable: the task needs no repair"));
}

#[test]
fn no_new_skills_means_no_repair() {
    let out = repair(
        &data("blocks/ground_truth.skills.json"),
        "blocks",
        "unreal1",
        &["--max-new", "0", "--json"],
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["summary"]["suggestions"], 0, "{v}");
    assert_eq!(v["summary"]["complete"], true, "{v}");
}

#[test]
fn a_task_over_symbols_the_model_lacks_is_an_error_naming_them() {
    let dir = scratch("unknown");
    let task = dir.join("task.structuredslugs");
    std::fs::write(
        &task,
        "[SYS_LIVENESS]\ngreen_y_C\n\n[SYS_TRANS]\n!green_y_Q'\n",
    )
    .unwrap();
    let out = bin()
        .arg("repair")
        .arg(data("blocks/ground_truth.skills.json"))
        .arg(&task)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("green_y_Q") && err.contains("task.structuredslugs:5:"),
        "{err}"
    );
    // Predicates over variables the model does not measure: named with their place.
    let out = repair(
        &data("vials/ground_truth.skills.json"),
        "blocks",
        "unreal1",
        &[],
    );
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(
        err.contains("unreal1.predicates.json:") && err.contains("unknown state variable"),
        "{err}"
    );
}

#[test]
fn a_truncated_model_is_an_error_with_its_place() {
    let dir = scratch("truncated");
    let full = std::fs::read_to_string(data("blocks/ground_truth.skills.json")).unwrap();
    let cut = dir.join("skills.json");
    std::fs::write(&cut, &full[..full.len() / 2]).unwrap();
    let out = repair(&cut, "blocks", "unreal1", &[]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    let place = format!("{}:", cut.display());
    assert!(err.contains(&place) && err.contains("EOF"), "{err}");
}

/// Every line of a JSON-lines file, parsed.
/// `repaired` (a skills.json) encodes with plates spec 5 into a spec `synth` finds
/// realizable.
fn encodes_realizable(repaired: &Path, dir: &Path) {
    let spec = dir.join("repaired.structuredslugs");
    let enc = bin()
        .arg("encode")
        .arg(repaired)
        .arg(data("plates/tasks/unreal5.structuredslugs"))
        .arg("--predicates")
        .arg(data("plates/tasks/unreal5.predicates.json"))
        .arg("-o")
        .arg(&spec)
        .output()
        .expect("runs");
    assert_eq!(enc.status.code(), Some(0), "{}", text(&enc.stderr));
    let syn = bin().arg("synth").arg(&spec).output().expect("runs");
    assert_eq!(syn.status.code(), Some(10), "{}", text(&syn.stderr));
}

fn read_jsonl(path: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(path).expect("jsonl file");
    assert!(text.ends_with('\n'), "complete lines");
    text.lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{l:?}: {e}")))
        .collect()
}

#[test]
fn suggestions_stream_as_json_lines_and_apply_to_a_realizable_model() {
    let dir = scratch("stream");
    let model = data("plates/ground_truth.skills.json");
    let lines = dir.join("s.jsonl");
    let repaired = dir.join("repaired.skills.json");
    let out = repair(
        &model,
        "plates",
        "unreal5",
        &["--max-new", "2", "--json", "--apply", "1", "--jsonl"],
    );
    // `--apply` needs `-o`: a usage error before any search.
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    let out = bin()
        .arg("repair")
        .arg(&model)
        .arg(data("plates/tasks/unreal5.structuredslugs"))
        .arg("--predicates")
        .arg(data("plates/tasks/unreal5.predicates.json"))
        .args(["--max-new", "2", "--json", "--apply", "1", "-o"])
        .arg(&repaired)
        .arg("--jsonl")
        .arg(&lines)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let rows = read_jsonl(&lines);
    let (summary, suggestions) = rows.split_last().expect("lines");
    assert_eq!(summary["kind"], "summary", "{summary}");
    assert_eq!(summary["complete"], true, "{summary}");
    assert_eq!(summary["suggestions"], suggestions.len(), "{summary}");
    assert_eq!(
        summary["minimal_repairs"],
        suggestions.len(),
        "every sat suggestion is a minimal repair"
    );
    assert!(!suggestions.is_empty());
    for (i, s) in suggestions.iter().enumerate() {
        assert_eq!(s["kind"], "suggestion", "{s}");
        assert_eq!(s["index"], i + 1, "{s}");
        assert_eq!(s["method"], "sat", "{s}");
        let skills = s["skills"].as_array().expect("skills");
        assert!(!skills.is_empty() && skills.len() <= 2, "{s}");
        assert_eq!(s["words"].as_array().map(Vec::len), Some(skills.len()));
        assert!(s["verified"]["strategy_nodes"].as_u64() > Some(0), "{s}");
    }
    // The --json object on stdout holds the same suggestions.
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(
        v["suggestions"].as_array().map(Vec::len),
        Some(suggestions.len())
    );
    // The repaired model is a skills.json that encode and synth take: realizable.
    encodes_realizable(&repaired, &dir);
    // And the original model is not.
    let orig = repair(&model, "plates", "unreal5", &["--max-new", "0"]);
    assert_eq!(orig.status.code(), Some(2));
}

#[test]
fn enumeration_reports_how_far_it_got_under_a_time_limit() {
    // Pairs on spec 1: some 21,000 combinations, far more than 15 s solve; the game
    // is built in a fraction of that.
    let out = repair(
        &data("blocks/ground_truth.skills.json"),
        "blocks",
        "unreal1",
        &[
            "--max-new",
            "2",
            "--method",
            "enumerate",
            "--time-limit",
            "15",
            "--json",
        ],
    );
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let s = &v["summary"];
    assert_eq!(s["complete"], false, "{s}");
    let tried = s["progress"]["tried"].as_u64().expect("tried");
    let total = s["space"]["combinations"].as_u64().expect("combinations");
    assert!(tried < total, "{s}");
    assert!(
        s["stopped"].as_str().is_some_and(|r| r.contains("time")),
        "{s}"
    );
}

#[test]
fn repair_bench_gives_one_row_per_task_and_method() {
    let dir = scratch("bench");
    let lines = dir.join("rows.jsonl");
    let out = bin()
        .arg("repair-bench")
        .arg(data(""))
        .args([
            "--task",
            "unreal5",
            "--method",
            "sat,enumerate",
            "--json",
            "--jsonl",
        ])
        .arg(&lines)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let rows: Vec<serde_json::Value> = text(&out.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON row"))
        .collect();
    assert_eq!(rows, read_jsonl(&lines), "the file holds the rows printed");
    assert_eq!(rows.len(), 2);
    let (sat, en) = (&rows[0], &rows[1]);
    assert_eq!(
        (&sat["method"], &en["method"]),
        (&"sat".into(), &"enumerate".into())
    );
    for r in &rows {
        assert_eq!(
            (&r["task"], &r["max_new"], &r["complete"]),
            (&"unreal5".into(), &2.into(), &true.into())
        );
    }
    // Both count the same working combinations; the enumeration solved every one.
    assert_eq!(sat["working_combinations"], en["working_combinations"]);
    assert_eq!(en["tried"], en["combinations"]);
    assert!(
        sat["game_solves"].as_u64() < en["game_solves"].as_u64(),
        "{sat} {en}"
    );
}

/// A repair spec of the reference tool (`../shared/conformance/repair-specs`), if here.
fn repair_spec(name: &str) -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/conformance/repair-specs")
        .join(name);
    p.exists().then_some(p)
}

#[test]
fn synthesis_on_a_model_streams_its_changes_and_applies_them() {
    let dir = scratch("synthesis");
    let lines = dir.join("s.jsonl");
    let repaired = dir.join("repaired.skills.json");
    let out = bin()
        .arg("repair")
        .arg(data("plates/ground_truth.skills.json"))
        .arg(data("plates/tasks/unreal5.structuredslugs"))
        .arg("--predicates")
        .arg(data("plates/tasks/unreal5.predicates.json"))
        .args(["--method", "synthesis", "--apply", "1", "-o"])
        .arg(&repaired)
        .arg("--jsonl")
        .arg(&lines)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("green_clean_to_set no longer has outcome"),
        "{stdout}"
    );
    assert!(stdout.contains("by synthesis-based repair"), "{stdout}");
    let rows = read_jsonl(&lines);
    let (summary, suggestions) = rows.split_last().expect("lines");
    assert_eq!(summary["method"], "synthesis", "{summary}");
    assert_eq!(summary["complete"], true, "{summary}");
    assert_eq!(suggestions.len(), 1, "{rows:?}");
    let s = &suggestions[0];
    assert_eq!(s["method"], "synthesis", "{s}");
    assert_eq!(
        s["outcomes_removed"][0]["skill"], "green_clean_to_set",
        "{s}"
    );
    assert!(s["verified"]["strategy_nodes"].as_u64() > Some(0), "{s}");
    // The applied model has one outcome fewer there, and solves realizable.
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&repaired).expect("written")).expect("json");
    let gcts = m["skills"]
        .as_array()
        .and_then(|a| a.iter().find(|s| s["name"] == "green_clean_to_set"))
        .expect("skill kept");
    assert_eq!(
        gcts["partitions"][0]["outcomes"].as_array().map(Vec::len),
        Some(1)
    );
    encodes_realizable(&repaired, &dir);
}

#[test]
fn synthesis_on_a_plain_spec_prints_spec_lines_and_writes_the_repaired_spec() {
    let Some(spec) = repair_spec("stretch/stretch.structuredslugs") else {
        eprintln!("repair specs not here: skipped");
        return;
    };
    let dir = scratch("plain");
    let repaired = dir.join("repaired.structuredslugs");
    let out = bin()
        .arg("repair")
        .arg(&spec)
        .args(["--method", "synthesis", "--apply", "1", "-o"])
        .arg(&repaired)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout
            .lines()
            .any(|l| l.trim_start().starts_with("skillStretch")
                && l.contains("' & ")
                && l.contains(" -> (")),
        "{stdout}"
    );
    let syn = bin().arg("synth").arg(&repaired).output().expect("runs");
    assert_eq!(syn.status.code(), Some(10), "{}", text(&syn.stderr));
    let orig = bin().arg("synth").arg(&spec).output().expect("runs");
    assert_eq!(orig.status.code(), Some(20), "{}", text(&orig.stderr));
    // One file needs the synthesis method.
    let sat = bin().arg("repair").arg(&spec).output().expect("runs");
    assert_eq!(sat.status.code(), Some(1));
    assert!(
        text(&sat.stderr).contains("needs --method synthesis"),
        "{}",
        text(&sat.stderr)
    );
}

#[test]
fn synthesis_past_the_state_limit_says_why_and_exits_3() {
    let out = bin()
        .arg("repair")
        .arg(data("blocks/ground_truth.skills.json"))
        .arg(data("blocks/tasks/unreal1.structuredslugs"))
        .arg("--predicates")
        .arg(data("blocks/tasks/unreal1.predicates.json"))
        .args(["--method", "synthesis", "--max-states", "5000"])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("state limit reached"), "{err}");
    assert!(err.contains("every precondition dropped"), "{err}");
}

#[test]
fn a_full_stdout_stops_repair_with_an_error_not_a_panic() {
    let Ok(full) = std::fs::OpenOptions::new().write(true).open("/dev/full") else {
        eprintln!("no /dev/full here: skipped");
        return;
    };
    let out = bin()
        .arg("repair")
        .arg(data("plates/ground_truth.skills.json"))
        .arg(data("plates/tasks/unreal5.structuredslugs"))
        .arg("--predicates")
        .arg(data("plates/tasks/unreal5.predicates.json"))
        .args(["--method", "synthesis"])
        .stdout(full)
        .output()
        .expect("runs");
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("standard output"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}
