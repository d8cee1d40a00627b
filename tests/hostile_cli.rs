//! Odd flags from the command line get a clear message and the right exit code (rows
//! of issue 16; the output-file rows are in `tests/output_files.rs`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_taskrepair"))
}

fn patrol() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/examples/patrol.structuredslugs")
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("runs")
}

fn synth(extra: &[&str]) -> Output {
    bin()
        .arg("synth")
        .arg(patrol())
        .args(extra)
        .output()
        .expect("runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn negative_counts_say_so_without_clap_tips() {
    for flag in ["--max-states", "--max-memory"] {
        let o = synth(&[flag, "-1"]);
        assert_eq!(o.status.code(), Some(1));
        let e = stderr(&o);
        assert!(e.contains("is negative; a count is 0 or more"), "{e}");
        assert!(!e.contains("-- -1"), "no misleading tip: {e}");
    }
}

#[test]
fn time_limits_out_of_range_name_the_range() {
    for (value, says) in [
        ("1e300", "more than the largest limit"),
        ("-3", "not a positive number of seconds"),
        ("soon", "not a number of seconds"),
    ] {
        let o = synth(&["--time-limit", value]);
        assert_eq!(o.status.code(), Some(1), "{value}");
        assert!(stderr(&o).contains(says), "{value}: {}", stderr(&o));
    }
}

#[test]
fn an_unknown_simulate_task_lists_the_domains_tasks() {
    let o = run(&["simulate", "blocks", "--task", "nosuch"]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("--task nosuch") && e.contains("base, unreal1"),
        "{e}"
    );
}

#[test]
fn absurd_thread_counts_are_capped_with_a_warning() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/examples");
    let start = std::time::Instant::now();
    let o = bin()
        .arg("bench")
        .arg(&dir)
        .args(["--threads", "100000"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: --threads 100000 capped at"),
        "{}",
        stderr(&o)
    );
    assert!(start.elapsed().as_secs() < 20, "{:?}", start.elapsed());
}

#[test]
fn zero_runs_and_a_model_of_another_domain_are_named() {
    let o = run(&["simulate", "blocks", "--task", "base", "--runs", "0"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("'0' is zero; it must be 1 or more"),
        "{}",
        stderr(&o)
    );
    let blocks =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/blocks/ground_truth.skills.json");
    let o = bin()
        .args([
            "simulate", "vials", "--task", "base", "--runs", "1", "--model",
        ])
        .arg(&blocks)
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(
        e.contains("ground_truth.skills.json does not fit task `base` of vials: predicates[0]")
            && !e.contains("  "),
        "{e}"
    );
}

/// Runs `args` and returns the output and the seconds it took.
fn timed(args: &[&str]) -> (Output, f64) {
    let t = std::time::Instant::now();
    let o = run(args);
    (o, t.elapsed().as_secs_f64())
}

#[test]
fn fuzz_sizes_past_their_range_are_named_not_a_stack_overflow() {
    for (flag, value, range) in [
        ("--max-depth", "100000", "0..=64"),
        ("--max-lines", "100000", "0..=1000"),
        ("--max-vars", "0", "1..=64"),
    ] {
        let o = run(&["fuzz", "--count", "5", flag, value]);
        assert_eq!(o.status.code(), Some(1), "{flag} {value}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(&format!("'{value}' is outside {range}")), "{e}");
    }
    let o = run(&["fuzz", "--count", "-5"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("is negative"), "{}", stderr(&o));
}

#[test]
fn fuzz_at_its_largest_sizes_stops_at_the_time_limit() {
    let out = std::env::temp_dir().join(format!("hostile-fuzz-{}", std::process::id()));
    let out = out.to_str().expect("utf-8 temp dir");
    for size in [["--max-depth", "64"], ["--max-lines", "1000"]] {
        let (o, secs) = timed(&[
            "fuzz",
            "--count",
            "1000",
            size[0],
            size[1],
            "--time-limit",
            "1",
            "--out",
            out,
        ]);
        assert_eq!(o.status.code(), Some(3), "{size:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("time limit reached"), "{}", stderr(&o));
        assert!(secs < 2.5, "{size:?}: {secs} s");
    }
}

#[test]
fn simulate_stops_inside_a_long_run_at_the_time_limit() {
    let (o, secs) = timed(&[
        "simulate",
        "blocks",
        "--task",
        "base",
        "--runs",
        "1",
        "--steps",
        "100000000",
        "--time-limit",
        "1",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(secs < 2.5, "{secs} s");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    assert_eq!(v["last_run_cut"], true);
    let steps = v["runs"][0]["steps"].as_u64().expect("steps");
    assert!(steps > 0 && steps < 100_000_000, "{steps}");
    assert!(
        stderr(&o).contains("the last one stopped after"),
        "{}",
        stderr(&o)
    );
}
