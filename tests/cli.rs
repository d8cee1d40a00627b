//! End-to-end tests of the `taskrepair` binary on the bundled examples and tiny specs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_taskrepair"))
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("datasets/examples")
        .join(name)
}

/// A fresh empty folder for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskrepair-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run taskrepair")
}

fn code(o: &Output) -> i32 {
    o.status.code().expect("exited normally")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Realizable: the system copies `a` into `b`, and the environment makes `a` true
/// infinitely often.
const TINY_REALIZABLE: &str = "[INPUT]\na\n\n[OUTPUT]\nb\n\n[SYS_TRANS]\nb' <-> a'\n\n[ENV_LIVENESS]\na\n\n[SYS_LIVENESS]\nb\n";
/// Unrealizable: the same without the assumption; the environment keeps `a` false.
const TINY_UNREALIZABLE: &str =
    "[INPUT]\na\n\n[OUTPUT]\nb\n\n[SYS_TRANS]\nb' <-> a'\n\n[SYS_LIVENESS]\nb\n";

#[test]
fn bundled_examples_are_realizable() {
    for name in ["patrol.structuredslugs", "pickplace_2x3.structuredslugs"] {
        let p = example(name);
        for extra in [None, Some("--robotics-init")] {
            let mut args = vec!["synth", p.to_str().unwrap()];
            args.extend(extra);
            let o = run(&args);
            assert_eq!(code(&o), 10, "{name} {extra:?}: {}", text(&o.stderr));
            let out = text(&o.stdout);
            assert_eq!(out.lines().next(), Some("realizable"), "{out}");
            assert!(out.contains("states"), "{out}");
        }
    }
}

#[test]
fn tiny_specs_give_exit_codes_10_and_20() {
    let dir = scratch("tiny");
    let r = dir.join("r.structuredslugs");
    let u = dir.join("u.structuredslugs");
    std::fs::write(&r, TINY_REALIZABLE).unwrap();
    std::fs::write(&u, TINY_UNREALIZABLE).unwrap();
    let o = run(&["synth", r.to_str().unwrap()]);
    assert_eq!(code(&o), 10, "{}", text(&o.stderr));
    let o = run(&["synth", u.to_str().unwrap()]);
    assert_eq!(code(&o), 20, "{}", text(&o.stderr));
    assert_eq!(text(&o.stdout).lines().next(), Some("unrealizable"));
}

#[test]
fn json_output_parses() {
    let p = example("patrol.structuredslugs");
    let o = run(&["synth", p.to_str().unwrap(), "--json"]);
    assert_eq!(code(&o), 10, "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["answer"], "realizable");
    assert_eq!(v["semantics"], "slugs");
    assert!(v["stats"]["states"].as_u64().unwrap() > 0);

    let o = run(&["synth", p.to_str().unwrap(), "--json", "--robotics-init"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(v["semantics"], "robotics");
}

#[test]
fn strategy_and_dot_files_are_written() {
    let dir = scratch("strategy");
    let s = dir.join("strategy.json");
    let d = dir.join("strategy.dot");
    let p = example("patrol.structuredslugs");
    let o = run(&[
        "synth",
        p.to_str().unwrap(),
        "--strategy",
        s.to_str().unwrap(),
        "--dot",
        d.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 10, "{}", text(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&s).unwrap()).expect("valid JSON");
    assert!(json["variables"].is_array());
    assert!(!json["nodes"].as_object().unwrap().is_empty());
    let strategy = taskrepair::game::Strategy::from_json(&std::fs::read_to_string(&s).unwrap())
        .expect("re-reads as a Strategy");
    assert!(!strategy.initial.is_empty());
    assert!(std::fs::read_to_string(&d).unwrap().starts_with("digraph"));
    // Only the two output files: no temporary file left behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
}

#[test]
fn counter_strategy_file_is_written() {
    let dir = scratch("counter");
    let spec = dir.join("u.structuredslugs");
    std::fs::write(&spec, TINY_UNREALIZABLE).unwrap();
    let c = dir.join("counter.json");
    let s = dir.join("strategy.json");
    let o = run(&[
        "synth",
        spec.to_str().unwrap(),
        "--counter-strategy",
        c.to_str().unwrap(),
        "--strategy",
        s.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 20, "{}", text(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&c).unwrap()).expect("valid JSON");
    assert!(json["n_env"].is_u64());
    assert!(!s.exists(), "no strategy for an unrealizable spec");
}

#[test]
fn malformed_spec_fails_with_position() {
    let dir = scratch("malformed");
    let bad = dir.join("bad.structuredslugs");
    // Line 8 has a dangling operator.
    std::fs::write(&bad, "[INPUT]\na\n\n[OUTPUT]\nb\n\n[SYS_TRANS]\nb' & & a\n").unwrap();
    let o = run(&["synth", bad.to_str().unwrap()]);
    assert_eq!(code(&o), 1);
    let err = text(&o.stderr);
    let prefix = format!("error: {}:", bad.display());
    assert!(err.starts_with(&prefix), "{err}");
    // file:line:col: message
    let rest = &err[prefix.len()..];
    let mut parts = rest.splitn(3, ':');
    let line: u32 = parts.next().unwrap().parse().expect("a line number");
    let col: u32 = parts.next().unwrap().parse().expect("a column number");
    assert_eq!(line, 8, "{err}");
    assert!(col >= 1);
    assert!(o.stdout.is_empty());
}

#[test]
fn missing_file_and_bad_arguments_exit_1() {
    let o = run(&["synth", "/nonexistent/spec.structuredslugs"]);
    assert_eq!(code(&o), 1);
    assert!(text(&o.stderr).starts_with("error: "));
    let o = run(&["synth"]);
    assert_eq!(code(&o), 1);
    let o = run(&["frobnicate"]);
    assert_eq!(code(&o), 1);
    let o = run(&["--help"]);
    assert_eq!(code(&o), 0);
}

#[test]
fn state_limit_is_an_error() {
    let p = example("pickplace_2x3.structuredslugs");
    let o = run(&["synth", p.to_str().unwrap(), "--max-states", "2"]);
    // Resource limits have their own exit code.
    assert_eq!(code(&o), 3);
    assert!(
        text(&o.stderr).contains("state limit"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn export_output_reads_back() {
    let dir = scratch("export");
    for name in ["patrol.structuredslugs", "pickplace_2x3.structuredslugs"] {
        let p = example(name);
        // To a file with -o.
        let out = dir.join(format!("{name}.slugsin"));
        let o = run(&[
            "export",
            p.to_str().unwrap(),
            "--to",
            "slugsin",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code(&o), 0, "{}", text(&o.stderr));
        let o = run(&["synth", out.to_str().unwrap()]);
        assert_eq!(code(&o), 10, "{name} as slugsin: {}", text(&o.stderr));

        // To stdout.
        let o = run(&["export", p.to_str().unwrap(), "--to", "structuredslugs"]);
        assert_eq!(code(&o), 0, "{}", text(&o.stderr));
        let again = dir.join(format!("again_{name}"));
        std::fs::write(&again, &o.stdout).unwrap();
        let o = run(&["synth", again.to_str().unwrap()]);
        assert_eq!(code(&o), 10, "{name} re-exported: {}", text(&o.stderr));
    }
}

#[test]
fn bench_reports_rows_and_agreement() {
    let dir = scratch("bench");
    std::fs::write(dir.join("r.structuredslugs"), TINY_REALIZABLE).unwrap();
    std::fs::write(dir.join("u.structuredslugs"), TINY_UNREALIZABLE).unwrap();
    std::fs::write(
        dir.join("expected.tsv"),
        "file\tslugs\tslugs_robotics\tslugs_seconds\nr.structuredslugs\trealizable\trealizable\t0.01\nu.structuredslugs\tunrealizable-by-construction\tunrealizable\t0.01\n",
    )
    .unwrap();
    let o = bin()
        .args(["bench", "--json", dir.to_str().unwrap()])
        .env_remove("SLUGS")
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let rows: Vec<serde_json::Value> = text(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["spec"], "r.structuredslugs");
    assert_eq!(rows[0]["answer"], "realizable");
    assert_eq!(rows[1]["answer"], "unrealizable");
    assert!(rows.iter().all(|r| r["agree"] == "yes"));

    // A wrong expectation makes the run fail.
    std::fs::write(
        dir.join("expected.tsv"),
        "file\tslugs\tslugs_robotics\tslugs_seconds\nr.structuredslugs\tunrealizable\tunrealizable\t0.01\n",
    )
    .unwrap();
    let o = bin()
        .args(["bench", dir.to_str().unwrap()])
        .env_remove("SLUGS")
        .output()
        .unwrap();
    assert_ne!(code(&o), 0);
    assert!(text(&o.stdout).contains("NO"));
}

#[test]
fn bdd_and_auto_backends_give_the_same_exit_codes() {
    let dir = scratch("backends");
    let r = dir.join("r.structuredslugs");
    let u = dir.join("u.structuredslugs");
    std::fs::write(&r, TINY_REALIZABLE).unwrap();
    std::fs::write(&u, TINY_UNREALIZABLE).unwrap();
    for backend in ["explicit", "bdd", "auto"] {
        for (p, want) in [(&r, 10), (&u, 20)] {
            let o = run(&["synth", p.to_str().unwrap(), "--backend", backend, "--json"]);
            assert_eq!(code(&o), want, "{backend}: {}", text(&o.stderr));
            let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
            let used = if backend == "auto" {
                "explicit"
            } else {
                backend
            };
            assert_eq!(v["backend"], used);
        }
    }
    // The BDD backend writes strategies that re-read and pass the checker.
    let s = dir.join("strategy.json");
    let o = run(&[
        "synth",
        r.to_str().unwrap(),
        "--backend",
        "bdd",
        "--strategy",
        s.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 10, "{}", text(&o.stderr));
    let st = taskrepair::game::Strategy::from_json(&std::fs::read_to_string(&s).unwrap())
        .expect("re-reads as a Strategy");
    let spec = taskrepair::spec::Spec::read_file(&r).unwrap();
    taskrepair::check::check_strategy(&spec, &st, taskrepair::game::InitSemantics::Slugs)
        .expect("the BDD strategy passes the checker");
    // ... and counter-strategies that re-read and pass the checker.
    let c = dir.join("counter.json");
    let o = run(&[
        "synth",
        u.to_str().unwrap(),
        "--backend",
        "bdd",
        "--counter-strategy",
        c.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 20, "{}", text(&o.stderr));
    let cs = taskrepair::game::CounterStrategy::from_json(&std::fs::read_to_string(&c).unwrap())
        .expect("re-reads as a CounterStrategy");
    let spec = taskrepair::spec::Spec::read_file(&u).unwrap();
    taskrepair::check::check_counter_strategy(&spec, &cs, taskrepair::game::InitSemantics::Slugs)
        .expect("the BDD counter-strategy passes the checker");
}

#[test]
fn compare_reports_agreement_of_the_backends() {
    let dir = scratch("compare");
    std::fs::write(dir.join("r.structuredslugs"), TINY_REALIZABLE).unwrap();
    std::fs::write(dir.join("u.structuredslugs"), TINY_UNREALIZABLE).unwrap();
    let o = bin()
        .args(["compare", "--json", dir.to_str().unwrap()])
        .env_remove("SLUGS")
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let rows: Vec<serde_json::Value> = text(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["backends"]["explicit"]["answer"], "realizable");
    assert_eq!(rows[0]["backends"]["bdd"]["answer"], "realizable");
    assert_eq!(rows[1]["backends"]["bdd"]["answer"], "unrealizable");
    assert!(rows.iter().all(|r| r["agree"] == "yes"));
    let o = bin()
        .args(["compare", dir.join("r.structuredslugs").to_str().unwrap()])
        .env_remove("SLUGS")
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("yes"), "{}", text(&o.stdout));
}

#[test]
fn compare_isolate_reports_each_backends_peak_memory() {
    let dir = scratch("compare-isolate");
    std::fs::write(dir.join("r.structuredslugs"), TINY_REALIZABLE).unwrap();
    let o = bin()
        .args([
            "compare",
            "--json",
            "--isolate",
            "--backends",
            "explicit,bdd",
        ])
        .arg(dir.join("r.structuredslugs"))
        .env_remove("SLUGS")
        .output()
        .unwrap();
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let row: serde_json::Value = serde_json::from_str(text(&o.stdout).trim()).expect("JSON");
    for b in ["explicit", "bdd"] {
        assert_eq!(row["backends"][b]["answer"], "realizable", "{row}");
        if std::path::Path::new("/proc/self/status").exists() {
            let mib = row["backends"][b]["rss_mib"].as_f64();
            assert!(mib.is_some_and(|m| m > 0.0), "{b}: {row}");
        }
    }
}

#[test]
fn classic_writes_named_instances_and_refuses_unknown_ones() {
    let dir = scratch("classic");
    let o = run(&[
        "classic",
        "--out",
        dir.to_str().unwrap(),
        "amba_2",
        "cinderella_n3_k1_c3_b2",
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let written = std::fs::read_to_string(dir.join("amba_2.structuredslugs")).unwrap();
    assert_eq!(written, taskrepair::classic::amba(2).unwrap().text);
    let o = bin()
        .args(["synth", "--backend", "bdd"])
        .arg(dir.join("cinderella_n3_k1_c3_b2.structuredslugs"))
        .output()
        .unwrap();
    assert_eq!(code(&o), 20, "{}", text(&o.stderr));
    let o = run(&["classic", "--out", dir.to_str().unwrap(), "amba_x"]);
    assert_eq!(code(&o), 1);
    assert!(
        text(&o.stderr).contains("unknown instance name"),
        "{}",
        text(&o.stderr)
    );
    let o = run(&[
        "classic",
        "--out",
        dir.to_str().unwrap(),
        "--family",
        "nosuch",
    ]);
    assert_eq!(code(&o), 1);
    assert!(
        text(&o.stderr).contains("unknown family"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn fuzz_runs_reproducibly_and_agrees() {
    let dir = scratch("fuzz");
    let o = run(&[
        "fuzz",
        "--count",
        "50",
        "--seed",
        "7",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("50 random specs"),
        "{}",
        text(&o.stdout)
    );
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn simulate_stops_at_the_time_limit_and_keeps_its_runs() {
    let t = std::time::Instant::now();
    let o = run(&[
        "simulate",
        "blocks",
        "--task",
        "base",
        "--runs",
        "100000000",
        "--time-limit",
        "1",
        "--json",
    ]);
    assert_eq!(code(&o), 3, "{}", text(&o.stderr));
    assert!(
        t.elapsed().as_secs_f64() < 30.0,
        "did not stop soon after the limit"
    );
    assert!(
        text(&o.stderr).contains("time limit reached"),
        "{}",
        text(&o.stderr)
    );
    let v: serde_json::Value =
        serde_json::from_str(text(&o.stdout).trim()).expect("one JSON object");
    let runs = v["runs"].as_array().expect("runs").len();
    assert!(runs > 0 && runs < 100_000_000, "{runs} runs");
    assert_eq!(v["stopped_by_deadline"], true);
    assert_eq!(v["runs_all_goals"].as_u64(), Some(runs as u64));
}

/// `synth --backend bdd --json` reports both winning regions over the reachable
/// states; the environment's is the explicit solver's losing states.
#[test]
fn bdd_json_counts_the_environment_region_like_the_explicit_solver() {
    let dir = scratch("regions");
    let tiny = dir.join("u.structuredslugs");
    // The environment wins from the states where b is already true (b stays true and
    // the guarantee wants it false), the system from the others: 2 of 4 states.
    std::fs::write(
        &tiny,
        "[INPUT]\na\n[OUTPUT]\nb\n[SYS_TRANS]\nb -> b'\n[SYS_LIVENESS]\n!b\n[SYS_INIT]\nb\n",
    )
    .unwrap();
    for (spec, want_env) in [
        (tiny, Some(2.0)),
        (example("pickplace_2x3.structuredslugs"), None),
    ] {
        let json = |backend: &str| -> serde_json::Value {
            let o = run(&[
                "synth",
                "--json",
                "--backend",
                backend,
                spec.to_str().unwrap(),
            ]);
            assert!(matches!(code(&o), 10 | 20), "{}", text(&o.stderr));
            serde_json::from_str(&text(&o.stdout)).expect("JSON")
        };
        let (e, b) = (json("explicit"), json("bdd"));
        assert_eq!(e["answer"], b["answer"]);
        let r = &b["regions"];
        assert_eq!(r["counted_over"], "reachable states");
        let states = e["stats"]["states"].as_f64().unwrap();
        let losing = states - e["stats"]["winning_states"].as_f64().unwrap();
        assert_eq!(r["states"].as_f64(), Some(states), "{b}");
        assert_eq!(r["env_winning"].as_f64(), Some(losing), "{b}");
        assert_eq!(r["sys_winning"].as_f64(), Some(states - losing), "{b}");
        if let Some(w) = want_env {
            assert_eq!(r["env_winning"].as_f64(), Some(w), "{b}");
            assert_eq!(b["answer"], "unrealizable");
        }
        assert!(e["regions"].is_null());
    }
}

/// Encodes `tasks/TASK` (with its predicates) on `model` into `dir` and checks `synth`'s
/// exit code.
fn encode_and_synth(dir: &Path, model: &Path, tasks: &Path, task: &str, want: i32) {
    let spec = dir.join(format!("{task}.structuredslugs"));
    let file = |ext: &str| tasks.join(format!("{task}.{ext}"));
    let o = run(&[
        "encode",
        model.to_str().unwrap(),
        file("structuredslugs").to_str().unwrap(),
        "--predicates",
        file("predicates.json").to_str().unwrap(),
        "-o",
        spec.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let o = run(&["synth", spec.to_str().unwrap()]);
    assert_eq!(code(&o), want, "{task}: {}", text(&o.stdout));
}

/// The pipeline through the binary on the bundled blocks data: learn, encode, synth. The
/// base task is realizable on the learned model; spec 4 (learned with `--drop-skill
/// c_to_b`) is not; an unknown skill to drop is an error naming the dataset's skills.
#[test]
fn learn_encode_synth_on_the_blocks_data() {
    let dir = scratch("learn-pipeline");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/blocks");
    let d = data.to_str().unwrap();
    let tasks = data.join("tasks");
    for (task, drop, want) in [("base", None, 10), ("unreal4", Some("c_to_b"), 20)] {
        let model = dir.join(format!("{task}.skills.json"));
        let mut args = vec!["learn", d, "-o", model.to_str().unwrap()];
        if let Some(s) = drop {
            args.extend(["--drop-skill", s]);
        }
        let o = run(&args);
        assert_eq!(code(&o), 0, "{}", text(&o.stderr));
        encode_and_synth(&dir, &model, &tasks, task, want);
    }
    let o = run(&["learn", d, "--drop-skill", "c_to_x"]);
    assert_eq!(code(&o), 1);
    let err = text(&o.stderr);
    assert!(
        err.contains("no skill `c_to_x`") && err.contains("c_to_b"),
        "{err}"
    );
}

/// `learn --png` draws the learned symbols: a PNG with every block's colour in it (the
/// map's boxes and bands, the height strips).
#[test]
fn learn_draws_the_symbols() {
    let dir = scratch("learn-png");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/blocks");
    let png = dir.join("symbols.png");
    let o = run(&[
        "learn",
        data.to_str().unwrap(),
        "-o",
        dir.join("m.json").to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let bytes = std::fs::read(&png).expect("png written");
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size().expect("size")];
    let info = reader.next_frame(&mut buf).expect("decodes");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let px: Vec<[u8; 3]> = buf[..info.buffer_size()]
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    assert_eq!(info.width, 960);
    for name in ["red", "blue", "green"] {
        let c = taskrepair::plot::colour(name, 0);
        let n = px.iter().filter(|&&p| p == [c.0, c.1, c.2]).count();
        assert!(n > 100, "{name}: {n} pixels");
    }
}

/// The camera pipeline through the binary: `learn` on the plates images (with
/// `--report` and `--png`), `encode` with the predicates' example images, `synth`, and
/// `simulate` with the learned model sensing rendered images.
#[test]
fn learn_from_images_then_encode_synth_simulate() {
    let dir = scratch("learn-plates");
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("datasets/plates");
    let d = data.to_str().unwrap();
    let model = dir.join("learned.skills.json");
    let png = dir.join("components.png");
    let o = run(&[
        "learn",
        d,
        "-o",
        model.to_str().unwrap(),
        "--report",
        "--png",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let report = text(&o.stderr);
    assert!(report.contains("partitioned skills: 6"), "{report}");
    assert!(report.contains("time (ms): ICA"), "{report}");
    let bytes = std::fs::read(&png).expect("png written");
    assert_eq!(&bytes[1..4], b"PNG");
    let tasks = data.join("tasks");
    for (task, want) in [("base", 10), ("unreal5", 20)] {
        encode_and_synth(&dir, &model, &tasks, task, want);
    }
    let o = run(&[
        "simulate",
        "plates",
        "--model",
        model.to_str().unwrap(),
        "--task",
        "base",
        "--runs",
        "5",
    ]);
    assert_eq!(code(&o), 0, "{}{}", text(&o.stdout), text(&o.stderr));
    assert!(
        text(&o.stdout).contains("every goal reached in 5 runs"),
        "{}",
        text(&o.stdout)
    );
}

#[test]
fn auto_leaves_an_explicit_round_whose_states_are_slow_to_expand() {
    // Each state of this rung has 6 435 environment moves: the explicit solver took
    // 21 s to reach its first round's 20 000 states, the BDD solver answers in a
    // tenth of a second. The round's time slice sends it to BDD well within the
    // limit (a tenth of the old time, with room for a machine three times slower).
    let dir = scratch("auto-slow-round");
    let o = run(&[
        "classic",
        "--out",
        dir.to_str().unwrap(),
        "cinderella_n8_k3_c10_b7",
    ]);
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let spec = dir.join("cinderella_n8_k3_c10_b7.structuredslugs");
    let started = std::time::Instant::now();
    let o = run(&[
        "bench",
        "--backend",
        "auto",
        "--json",
        "--time-limit",
        "60",
        spec.to_str().unwrap(),
    ]);
    let seconds = started.elapsed().as_secs_f64();
    assert_eq!(code(&o), 0, "{}", text(&o.stderr));
    let row: serde_json::Value = serde_json::from_str(text(&o.stdout).trim()).expect("one row");
    assert_eq!(row["answer"], "unrealizable");
    assert_eq!(row["backend"], "bdd");
    assert!(seconds < 10.0, "auto took {seconds:.1} s");
}
