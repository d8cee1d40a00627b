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

#[test]
fn a_full_stdout_is_an_error_of_every_command_not_a_panic() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let ex = |f: &str| root.join("datasets/examples").join(f);
    let out = std::env::temp_dir().join(format!("hostile-full-{}", std::process::id()));
    let spec = ex("patrol.structuredslugs");
    let commands: Vec<Vec<std::ffi::OsString>> = vec![
        vec!["synth".into(), spec.clone().into()],
        vec!["synth".into(), "--json".into(), spec.clone().into()],
        vec![
            "export".into(),
            spec.clone().into(),
            "--to".into(),
            "slugsin".into(),
        ],
        vec![
            "encode".into(),
            ex("skills_toy/skills.json").into(),
            ex("skills_toy/task.structuredslugs").into(),
        ],
        vec!["bench".into(), root.join("datasets/examples").into()],
        vec!["compare".into(), spec.clone().into()],
        vec![
            "fuzz".into(),
            "--count".into(),
            "1".into(),
            "--out".into(),
            out.clone().into(),
        ],
        vec![
            "simulate".into(),
            "blocks".into(),
            "--task".into(),
            "base".into(),
            "--runs".into(),
            "1".into(),
        ],
        vec![
            "datasets".into(),
            "--domain".into(),
            "blocks".into(),
            "--out".into(),
            out.clone().into(),
        ],
    ];
    for args in commands {
        let full = std::fs::File::create("/dev/full").expect("/dev/full");
        let o = bin().args(&args).stdout(full).output().expect("runs");
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {e}");
        assert!(
            e.contains("error: <stdout>: No space left on device"),
            "{args:?}: {e}"
        );
        assert!(!e.contains("panicked"), "{args:?}: {e}");
    }
}

/// Random flag combinations of every subcommand (hostile values among them): none may
/// panic (101), abort (134) or be killed (137, a signal), and none may run past its
/// time limit by more than a second.
mod random_flags {
    use super::*;
    use proptest::prelude::*;
    use std::time::{Duration, Instant};

    /// Time limits: mostly short valid ones, and hostile ones.
    const LIMITS: &[&str] = &["0.3", "0.6", "1", "1", "1", "0", "-2", "1e300"];

    fn root() -> PathBuf {
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
    }

    /// Mostly one of `good`, one time in twelve one of the hostile values (so that most
    /// command lines get past the parser and do some work).
    fn value(k: usize, good: &[&str]) -> String {
        const HOSTILE: &[&str] = &["-1", "-0.5", "1e300", "nan", "99999999999999999999999", "x"];
        if k.is_multiple_of(12) {
            HOSTILE[(k / 12) % HOSTILE.len()].to_string()
        } else {
            good[k % good.len()].to_string()
        }
    }

    /// Output paths: mostly a file in the scratch folder, else a device, a missing
    /// folder or `input`, an input of the command.
    fn output(k: usize, scratch: &Path, input: &str) -> String {
        match k % 12 {
            0 => "/dev/null".into(),
            1 => "/proc/x/y".into(),
            2 => input.into(),
            _ => scratch.join(format!("out{k}")).display().to_string(),
        }
    }

    /// The files the commands read: none may change.
    fn inputs() -> Vec<PathBuf> {
        let r = root();
        [
            "datasets/examples/patrol.structuredslugs",
            "datasets/examples/skills_toy/skills.json",
            "datasets/examples/skills_toy/task.structuredslugs",
            "datasets/examples/skills_toy/task_predicates.structuredslugs",
            "datasets/examples/skills_toy/predicates.json",
            "datasets/plates/ground_truth.skills.json",
            "datasets/plates/tasks/unreal5.structuredslugs",
            "datasets/plates/tasks/unreal5.predicates.json",
        ]
        .iter()
        .map(|p| r.join(p))
        .collect()
    }

    /// One command line (the subcommand, its fixed arguments, random flags) and the
    /// seconds it may take: its time limit plus one, or a few seconds for a command
    /// without one (or with a refused limit, which ends it at once).
    fn command(pick: &[usize], scratch: &Path) -> (Vec<String>, f64) {
        let r = root();
        let path = |p: &str| r.join(p).display().to_string();
        let spec = path("datasets/examples/patrol.structuredslugs");
        let toy = |f: &str| path(&format!("datasets/examples/skills_toy/{f}"));
        let v = |k: usize, good: &[&str]| value(pick[k], good);
        let model = toy("skills.json");
        let plates = path("datasets/plates/ground_truth.skills.json");
        let out = |k: usize, input: &str| output(pick[k], scratch, input);
        let sub = pick[0] % 9;
        let mut args: Vec<String> = match sub {
            0 => vec![
                "synth".into(),
                spec.clone(),
                "--max-states".into(),
                v(1, &["20000", "5", "0"]),
                "--backend".into(),
                v(2, &["explicit", "bdd", "auto"]),
                "--strategy".into(),
                out(3, &spec),
                "--dot".into(),
                out(4, &spec),
            ],
            1 => vec![
                "bench".into(),
                path("datasets/examples"),
                "--threads".into(),
                v(1, &["1", "2", "100000"]),
                "--max-memory".into(),
                v(2, &["100", "0"]),
                "--timeout".into(),
                v(3, &["1", "0.2"]),
            ],
            2 => vec![
                "compare".into(),
                spec.clone(),
                "--backends".into(),
                v(1, &["explicit,bdd", "auto", "bdd"]),
                "--jsonl".into(),
                out(2, &spec),
            ],
            3 => vec![
                "fuzz".into(),
                "--count".into(),
                v(1, &["1", "5", "1000000"]),
                "--max-depth".into(),
                v(2, &["0", "3", "64", "65"]),
                "--max-lines".into(),
                v(3, &["0", "3", "1000", "1001"]),
                "--max-vars".into(),
                v(4, &["1", "12", "64", "65"]),
                "--seed".into(),
                v(5, &["0", "7"]),
                "--out".into(),
                scratch.join("fuzz").display().to_string(),
            ],
            4 => vec![
                "simulate".into(),
                v(1, &["blocks", "vials", "plates", "nosuch"]),
                "--task".into(),
                v(2, &["base", "base", "unreal1", "nosuch"]),
                "--runs".into(),
                v(3, &["1", "5", "1000000", "0"]),
                "--steps".into(),
                v(4, &["60", "100000000", "0"]),
                "--png".into(),
                out(5, &scratch.join("png").display().to_string()),
            ],
            5 => vec![
                "export".into(),
                spec.clone(),
                "--to".into(),
                v(1, &["slugsin", "structuredslugs", "dot"]),
                "-o".into(),
                out(2, &spec),
            ],
            6 => vec![
                "encode".into(),
                model.clone(),
                toy(&v(
                    1,
                    &[
                        "task.structuredslugs",
                        "task_predicates.structuredslugs",
                        "nosuch",
                    ],
                )),
                "--predicates".into(),
                toy(&v(
                    2,
                    &["predicates.json", "predicates.json", "skills.json"],
                )),
                "-o".into(),
                out(3, &model),
            ],
            7 => vec![
                "datasets".into(),
                "--domain".into(),
                v(1, &["blocks", "blocks", "nosuch"]),
                "--seed".into(),
                v(2, &["1", "2"]),
                "--out".into(),
                scratch.join("ds").display().to_string(),
            ],
            _ => vec![
                "repair".into(),
                plates.clone(),
                path("datasets/plates/tasks/unreal5.structuredslugs"),
                "--predicates".into(),
                path("datasets/plates/tasks/unreal5.predicates.json"),
                "--max-new".into(),
                v(1, &["1", "2", "0"]),
                "--method".into(),
                v(2, &["sat", "enumerate", "synthesis"]),
                "--jsonl".into(),
                out(3, &plates),
            ],
        };
        let mut bound = 6.0;
        if !matches!(sub, 5..=7) {
            let l = LIMITS[pick[6] % LIMITS.len()];
            if let Some(secs) = l.parse::<f64>().ok().filter(|s| *s > 0.0 && *s < 10.0) {
                bound = secs + 1.0;
            }
            args.extend(["--time-limit".into(), l.into()]);
        }
        if pick[7].is_multiple_of(3) && !matches!(sub, 3 | 5..=7) {
            args.push("--json".into());
        }
        (args, bound)
    }

    /// Runs `args` in `scratch`, killing it after `within`; the exit status and seconds.
    fn run_bounded(args: &[String], scratch: &Path, within: Duration) -> (Option<i32>, f64) {
        let t = Instant::now();
        let mut child = bin()
            .args(args)
            .current_dir(scratch)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .expect("runs");
        loop {
            if let Some(status) = child.try_wait().expect("waits") {
                return (status.code(), t.elapsed().as_secs_f64());
            }
            if t.elapsed() > within {
                let _ = child.kill();
                let _ = child.wait();
                return (Some(-9), t.elapsed().as_secs_f64());
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 32, failure_persistence: None, ..ProptestConfig::default() })]
        #[test]
        fn no_crash_and_no_overrun(pick in proptest::collection::vec(0usize..1000, 8)) {
            let scratch = std::env::temp_dir().join(format!("hostile-flags-{}", std::process::id()));
            std::fs::create_dir_all(&scratch).expect("scratch folder");
            let (args, bound) = command(&pick, &scratch);
            let read = || inputs().iter().map(|p| std::fs::read(p).expect("an input")).collect::<Vec<_>>();
            let before = read();
            let (code, secs) = run_bounded(&args, &scratch, Duration::from_secs_f64(bound + 2.0));
            eprintln!("exit {code:?} after {secs:.2} s: {}", args.join(" "));
            prop_assert!(!matches!(code, Some(101 | 134 | 137 | -9) | None), "{args:?}: exit {code:?}");
            prop_assert!(secs <= bound, "{args:?}: {secs:.2} s, bound {bound} s");
            prop_assert!(read() == before, "{args:?} changed an input");
        }
    }
}

#[test]
fn progress_is_never_drawn_into_a_log() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = std::env::temp_dir().join(format!("hostile-log-{}", std::process::id()));
    let examples = root.join("datasets/examples");
    let runs: Vec<Vec<std::ffi::OsString>> = vec![
        vec![
            "fuzz".into(),
            "--count".into(),
            "50".into(),
            "--out".into(),
            out.into(),
        ],
        vec!["bench".into(), examples.clone().into()],
        vec!["compare".into(), examples.into()],
        vec![
            "simulate".into(),
            "blocks".into(),
            "--task".into(),
            "base".into(),
            "--runs".into(),
            "30".into(),
        ],
    ];
    for args in runs {
        let o = bin().args(&args).output().expect("runs");
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        let (out, err) = (String::from_utf8_lossy(&o.stdout).into_owned(), stderr(&o));
        for text in [&out, &err] {
            assert!(
                !text.contains('\r') && !text.contains('\u{1b}'),
                "{args:?}: {text:?}"
            );
        }
        // What stderr holds besides the result lines: nothing per item.
        assert!(err.lines().count() <= 2, "{args:?}: {err}");
    }
}

#[test]
fn an_output_in_proc_is_refused_before_the_work_naming_what_and_where() {
    let o = synth(&["--json", "--counter-strategy", "/proc/x"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains(
            "cannot write the counter-strategy to /proc/x: the folder /proc does not take new files"
        ),
        "{}",
        stderr(&o)
    );
    let blocks = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/blocks");
    let t = std::time::Instant::now();
    let o = bin()
        .arg("learn")
        .arg(&blocks)
        .args(["-o", "/proc/x/y"])
        .output()
        .expect("runs");
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot write the model to /proc/x/y: there is no folder /proc/x"),
        "{}",
        stderr(&o)
    );
    assert!(
        t.elapsed().as_secs_f64() < 1.0,
        "learned first: {:?}",
        t.elapsed()
    );
}

#[test]
fn learn_stops_at_its_time_limit_and_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("taskrepair-learn-limit-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch");
    let out = dir.join("model.json");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/vials");
    let (o, secs) = timed(&[
        "learn",
        data.to_str().expect("utf-8 path"),
        "-o",
        out.to_str().expect("utf-8 path"),
        "--time-limit",
        "0.05",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("time limit reached while learning"),
        "{}",
        stderr(&o)
    );
    assert!(secs < 1.5, "{secs} s");
    assert!(!out.exists(), "a model was written");
}

#[test]
fn a_jsonl_stream_over_an_input_spec_is_refused() {
    // Found by the flag proptest: `compare SPEC --jsonl SPEC` replaced the spec.
    let dir = std::env::temp_dir().join(format!("taskrepair-jsonl-input-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch");
    let spec = dir.join("patrol.structuredslugs");
    std::fs::copy(patrol(), &spec).expect("copy");
    let before = std::fs::read(&spec).expect("spec");
    for cmd in ["compare", "bench"] {
        let s = spec.to_str().expect("utf-8 path");
        let o = run(&[cmd, s, "--jsonl", s]);
        assert_eq!(o.status.code(), Some(1), "{cmd}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("it is an input of this command"),
            "{cmd}: {}",
            stderr(&o)
        );
        assert_eq!(
            std::fs::read(&spec).expect("spec"),
            before,
            "{cmd} changed its input"
        );
    }
}
