//! `taskrepair explain` end to end: on the six unrealizable tasks of `datasets/` the
//! verified core holds the line the task added (or, where a skill is missing, a goal);
//! on every unrealizable conformance example a verified core or a clean stop at the
//! time limit; the play is told in names; the vacuity warnings where the environment
//! cannot play and nowhere else.

use serde_json::Value;
use std::collections::HashSet;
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

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn scratch(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("taskrepair-explain-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// The model a task is solved on: its own `.skills.json` if it has one (a skill
/// removed), else the domain's ground truth.
fn model_of(domain: &str, task: &str) -> PathBuf {
    let own = data(&format!("{domain}/tasks/{task}.skills.json"));
    if own.exists() {
        own
    } else {
        data(&format!("{domain}/ground_truth.skills.json"))
    }
}

fn explain_task(domain: &str, task: &str, extra: &[&str]) -> Output {
    bin()
        .arg("explain")
        .arg(model_of(domain, task))
        .arg(data(&format!("{domain}/tasks/{task}.structuredslugs")))
        .arg("--predicates")
        .arg(data(&format!("{domain}/tasks/{task}.predicates.json")))
        .args(extra)
        .output()
        .expect("runs")
}

/// The formula lines of a task file (trimmed, no comments or headers).
fn formula_lines(path: &Path) -> HashSet<String> {
    std::fs::read_to_string(path)
        .expect("task")
        .lines()
        .map(|l| l.split('#').next().unwrap_or("").trim().to_string())
        .filter(|l| !l.is_empty() && !l.starts_with('['))
        .collect()
}

fn json_of(o: &Output) -> Value {
    serde_json::from_str(&text(&o.stdout)).unwrap_or_else(|e| panic!("{e}: {}", text(&o.stdout)))
}

#[test]
fn the_core_holds_the_line_each_task_added() {
    for (domain, task) in [
        ("blocks", "unreal1"),
        ("blocks", "unreal2"),
        ("plates", "unreal5"),
        ("vials", "unreal6"),
    ] {
        let o = explain_task(domain, task, &["--json"]);
        assert_eq!(o.status.code(), Some(0), "{task}: {}", text(&o.stderr));
        let doc = json_of(&o);
        let base = formula_lines(&data(&format!("{domain}/tasks/base.structuredslugs")));
        let added: Vec<String> =
            formula_lines(&data(&format!("{domain}/tasks/{task}.structuredslugs")))
                .difference(&base)
                .cloned()
                .collect();
        assert!(!added.is_empty(), "{task} adds no line to base");
        let core: Vec<&str> = doc["core"]
            .as_array()
            .expect("core")
            .iter()
            .map(|l| l["text"].as_str().expect("text"))
            .collect();
        assert!(
            core.iter()
                .any(|c| added.iter().any(|a| c.ends_with(&format!(": {a}")))),
            "{task}: core {core:?} holds none of the added lines {added:?}"
        );
        // Every core line names its file and line.
        for l in doc["core"].as_array().expect("core") {
            assert!(l["line"].as_u64().is_some_and(|n| n > 0), "{l}");
        }
        assert!(doc["verification_solves"]
            .as_u64()
            .is_some_and(|n| n as usize == core.len() + 1));
    }
}

#[test]
fn a_missing_skill_shows_as_the_goal_that_needs_it() {
    for task in ["unreal3", "unreal4"] {
        let o = explain_task("blocks", task, &[]);
        assert_eq!(o.status.code(), Some(0), "{task}: {}", text(&o.stderr));
        let out = text(&o.stdout);
        assert!(
            out.contains("[goal]"),
            "{task}: no goal in the core:\n{out}"
        );
        assert!(
            out.contains("unreal") && out.contains(".structuredslugs:"),
            "{out}"
        );
        // The play is told in the task's predicates and ends at the goal never reached.
        assert!(out.contains("is never reached"), "{out}");
        assert!(out.contains("red_at_"), "not in the task's words:\n{out}");
    }
}

#[test]
fn every_unrealizable_conformance_example_gets_a_verified_core() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/conformance/slugs-examples");
    let tsv = std::fs::read_to_string(dir.with_extension("expected.tsv")).expect("expected.tsv");
    let mut seen = 0;
    for row in tsv.lines().skip(1) {
        let cols: Vec<&str> = row.split('\t').collect();
        if cols.get(1) != Some(&"unrealizable") {
            continue;
        }
        seen += 1;
        let o = bin()
            .arg("explain")
            .arg(dir.join(cols[0]))
            .args(["--json", "--time-limit", "10"])
            .output()
            .expect("runs");
        match o.status.code() {
            Some(0) => {
                let doc = json_of(&o);
                let core = doc["core"].as_array().expect("core");
                assert!(!core.is_empty(), "{}: empty core", cols[0]);
                assert!(doc["story"]["steps"].is_array(), "{}: no play", cols[0]);
            }
            Some(3) => assert!(
                text(&o.stderr).contains("time limit"),
                "{}",
                text(&o.stderr)
            ),
            c => panic!("{}: exit {c:?}: {}", cols[0], text(&o.stderr)),
        }
    }
    assert_eq!(seen, 7, "unrealizable examples");
}

#[test]
fn a_game_too_large_to_reuse_is_explained_by_bdds() {
    // 12x12 is past the explicit probe's budget, so every question goes to the BDD
    // backend (whether 8x8 reuses its explored game depends on the measured costs), and
    // so does the play.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/conformance/families");
    for name in [
        "moving_obstacle_8x8_1glitches",
        "moving_obstacle_12x12_2glitches",
    ] {
        let o = bin()
            .arg("explain")
            .arg(dir.join(format!("{name}.structuredslugs")))
            .args(["--json", "--time-limit", "60"])
            .output()
            .expect("runs");
        assert_eq!(o.status.code(), Some(0), "{name}: {}", text(&o.stderr));
        let doc = json_of(&o);
        let core: Vec<&str> = doc["core"]
            .as_array()
            .expect("core")
            .iter()
            .map(|l| l["text"].as_str().unwrap_or(""))
            .collect();
        // The robot may not meet the obstacle, and the obstacle must move when it says
        // so: without either line the robot escapes.
        assert_eq!(core.len(), 2, "{name}: {core:?}");
        assert!(
            core.iter().any(|l| l.contains("(robx < obsx)")),
            "{name}: {core:?}"
        );
        // The play is told on both: on 12x12 from the BDD backend's counter-strategy
        // (the explicit game does not fit the story's slice).
        let steps = doc["story"]["steps"].as_array().map_or(0, |s| s.len());
        assert!(steps > 0, "{name}: no play told: {}", text(&o.stderr));
    }
}

#[test]
fn a_hand_written_task_is_explained_in_its_own_names() {
    let dir = scratch("rooms");
    let spec = dir.join("rooms.structuredslugs");
    std::fs::write(
        &spec,
        "# two rooms and a door the environment controls\n[INPUT]\ndoor_open\n\n[OUTPUT]\nroom: 1...2\n\n[SYS_INIT]\nroom = 1\n\n[SYS_TRANS]\n!door_open -> room' = room\n\n[SYS_LIVENESS]\nroom = 2\nroom = 1\n",
    )
    .expect("write");
    let dot = dir.join("play.dot");
    let o = bin()
        .arg("explain")
        .arg(&spec)
        .arg("--dot")
        .arg(&dot)
        .output()
        .expect("runs");
    let out = text(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(
        out.contains("rooms.structuredslugs:12: !door_open -> room' = room"),
        "{out}"
    );
    assert!(
        out.contains("room=1"),
        "integers are not read as numbers:\n{out}"
    );
    assert!(!out.contains("room@"), "bits shown:\n{out}");
    assert!(
        out.contains("goal 1 `room = 2` (line 15) is never reached"),
        "{out}"
    );
    let d = std::fs::read_to_string(&dot).expect("dot");
    assert!(d.starts_with("digraph") && d.contains("room=1"), "{d}");
    // `export` keeps its structure (integers, comments) instead of bit formulas.
    let e = bin()
        .arg("export")
        .arg(&spec)
        .args(["--to", "structuredslugs"])
        .output()
        .expect("runs");
    assert_eq!(
        text(&e.stdout),
        std::fs::read_to_string(&spec).expect("spec")
    );
    // The counter-strategy files read the integer as a number and name the goal.
    let cs = dir.join("cs.json");
    let cdot = dir.join("cs.dot");
    let s = bin()
        .arg("synth")
        .arg(&spec)
        .arg("--counter-strategy")
        .arg(&cs)
        .arg("--dot")
        .arg(&cdot)
        .output()
        .expect("runs");
    assert_eq!(s.status.code(), Some(20), "{}", text(&s.stderr));
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(&cs).expect("json")).expect("json");
    assert_eq!(doc["nodes"]["0"]["values"]["room"], Value::from(1));
    let d = std::fs::read_to_string(&cdot).expect("dot");
    assert!(
        d.contains("blocking goal 1 `room = 2` (line 15)") && !d.contains("assumption"),
        "{d}"
    );
    // `synth` on it says where to look.
    let s = bin().arg("synth").arg(&spec).output().expect("runs");
    assert_eq!(s.status.code(), Some(20));
    assert!(
        text(&s.stderr).contains("taskrepair explain"),
        "{}",
        text(&s.stderr)
    );
}

#[test]
fn vacuity_is_reported_where_the_environment_cannot_play_and_nowhere_else() {
    let dir = scratch("vacuity");
    let init0 = dir.join("init0.structuredslugs");
    std::fs::write(
        &init0,
        "[INPUT]\nx\n[OUTPUT]\ny\n[ENV_INIT]\n0\n[SYS_LIVENESS]\ny\n",
    )
    .expect("write");
    // Whenever y holds the environment has no legal move; the system may set y at once.
    let stuck = dir.join("stuck.structuredslugs");
    std::fs::write(
        &stuck,
        "[INPUT]\nx\n[OUTPUT]\ny\n[ENV_INIT]\nx\n[ENV_TRANS]\nx -> !x'\n!x -> x'\ny -> x'\n[SYS_LIVENESS]\ny\n",
    )
    .expect("write");
    for (spec, words) in [
        (&init0, "[ENV_INIT] allows no initial values"),
        (&stuck, "break its own assumptions"),
    ] {
        let s = bin()
            .arg("synth")
            .arg("--json")
            .arg(spec)
            .output()
            .expect("runs");
        assert_eq!(s.status.code(), Some(10));
        assert!(text(&s.stderr).contains(words), "{}", text(&s.stderr));
        assert_eq!(json_of(&s)["vacuous"], Value::Bool(true));
        let e = bin().arg("explain").arg(spec).output().expect("runs");
        assert_eq!(e.status.code(), Some(10));
        assert!(text(&e.stdout).contains(words), "{}", text(&e.stdout));
    }
    // None on the domains' tasks, realizable or not.
    let out = scratch("vacuity-tasks");
    for (domain, task) in [
        ("blocks", "base"),
        ("blocks", "unreal1"),
        ("blocks", "unreal2"),
        ("blocks", "unreal3"),
        ("blocks", "unreal4"),
        ("plates", "base"),
        ("plates", "unreal5"),
        ("vials", "base"),
        ("vials", "unreal6"),
    ] {
        let spec = out.join(format!("{domain}-{task}.structuredslugs"));
        let enc = bin()
            .arg("encode")
            .arg(model_of(domain, task))
            .arg(data(&format!("{domain}/tasks/{task}.structuredslugs")))
            .arg("--predicates")
            .arg(data(&format!("{domain}/tasks/{task}.predicates.json")))
            .arg("-o")
            .arg(&spec)
            .output()
            .expect("runs");
        assert_eq!(enc.status.code(), Some(0), "{}", text(&enc.stderr));
        let s = bin()
            .arg("synth")
            .arg("--json")
            .arg(&spec)
            .output()
            .expect("runs");
        assert!(
            !text(&s.stderr).contains("warning"),
            "{domain} {task}: {}",
            text(&s.stderr)
        );
        if s.status.code() == Some(10) {
            assert_eq!(
                json_of(&s)["well_separated"],
                Value::Bool(true),
                "{domain} {task}"
            );
        }
    }
}
