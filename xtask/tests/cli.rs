//! The command line as a user meets it: every value asked for is the value used or the run is
//! refused before it writes anything; an interrupted run leaves no truncated file under a final
//! name; a second run into a directory in use is refused.

use hri_arm::StudyConfig;
use hri_output::{OutputError, RunOutputs, verify};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

const PAPER_FIXED: &str = include_str!("../../crates/hri-scenarios/scenarios/paper-fixed.toml");

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hri-xtask-cli-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn run(cmd: &mut Command) -> (bool, String, String) {
    let Output {
        status,
        stdout,
        stderr,
    } = cmd.stdin(Stdio::null()).output().unwrap();
    (
        status.success(),
        String::from_utf8_lossy(&stdout).into_owned(),
        String::from_utf8_lossy(&stderr).into_owned(),
    )
}

/// A one-second reproduce run into `out`, without figures or the accuracy check.
fn quick_run(out: &Path) -> (bool, String, String) {
    run(xtask()
        .args([
            "reproduce",
            "--t-final",
            "1",
            "--no-plots",
            "--no-accuracy-check",
            "--out",
        ])
        .arg(out))
}

/// The paper's fixed case so stiff (`ks = 1e9`) that it stops at its start, as
/// `<dir>/stiff.toml`, named `stiff`.
fn stiff_scenario(dir: &Path) -> PathBuf {
    let cfg = dir.join("stiff.toml");
    fs::write(
        &cfg,
        PAPER_FIXED
            .replacen("ks = [200.0, 200.0]", "ks = [1e9, 1e9]", 1)
            .replacen("name = \"paper-fixed\"", "name = \"stiff\"", 1),
    )
    .unwrap();
    cfg
}

/// `reproduce` of 0.2 s with neither figures nor the accuracy check (the output and the
/// scenarios still to give).
fn short_reproduce() -> Command {
    let mut c = xtask();
    c.args([
        "reproduce",
        "--t-final",
        "0.2",
        "--no-plots",
        "--no-accuracy-check",
    ]);
    c
}

/// The names in `dir` (none if it does not exist).
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .map(|r| {
            r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The paper's fixed case as a file in `dir`, with one line replaced.
fn scenario_file(dir: &Path, file: &str, from: &str, to: &str) -> PathBuf {
    assert!(PAPER_FIXED.contains(from), "fixture lacks {from:?}");
    let p = dir.join(file);
    fs::write(&p, PAPER_FIXED.replacen(from, to, 1)).unwrap();
    p
}

#[test]
fn bad_input_is_refused_before_anything_is_written() {
    let base = scratch("refused");
    let extra = scenario_file(
        &base,
        "extra.toml",
        "x_m = [1.1, 0.6]",
        "x_m = [1.1, 0.6, 99, 42]",
    );
    let masses = scenario_file(
        &base,
        "masses.toml",
        "link_masses_kg = [3.0, 3.0]",
        "link_masses_kg = [3.0, 3.0, 3.0]",
    );
    let short = scenario_file(&base, "short.toml", "x_m = [1.1, 0.6]", "x_m = [1.1]");
    let escaped = scenario_file(
        &base,
        "escaped.toml",
        "name = \"paper-fixed\"",
        "name = \"../../escaped\"",
    );
    let empty = scenario_file(&base, "empty.toml", "name = \"paper-fixed\"", "name = \"\"");
    let other = scenario_file(&base, "other.toml", "radius_m = 0.5", "radius_m = 0.4");
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, &[&str])> = vec![
        // A step the loop would not take.
        (
            vec!["--dt".into(), "0.5".into()],
            &["dt_s", "0.5", "output_interval_s"],
        ),
        (vec!["--dt".into(), "0.003".into()], &["dt_s", "0.003"]),
        (
            vec!["--t-final".into(), "1.0005".into()],
            &["t_final_s", "1.0005"],
        ),
        // Arrays of the wrong length, from a file and from --set alike.
        (
            vec!["--config".into(), s(&extra)],
            &["initial.x_m", "expected an array of 2 elements, found 4"],
        ),
        (
            vec!["--config".into(), s(&masses)],
            &[
                "robot.arm.link_masses_kg",
                "expected an array of 2 elements, found 3",
            ],
        ),
        (
            vec!["--config".into(), s(&short)],
            &["initial.x_m", "expected an array of 2 elements, found 1"],
        ),
        (
            vec!["--set".into(), "initial.x_m=[1.1, 0.6, 99]".into()],
            &["initial.x_m", "expected an array of 2 elements, found 3"],
        ),
        (
            vec!["--set".into(), "robot.arm.link_masses_kg=[3.0]".into()],
            &["link_masses_kg", "expected an array of 2 elements, found 1"],
        ),
        // Names that are not file stems, and one name twice.
        (
            vec!["--config".into(), s(&escaped)],
            &["name", "../../escaped"],
        ),
        (vec!["--config".into(), s(&empty)], &["name", "empty"]),
        (
            vec!["--config".into(), s(&other), "--config".into(), s(&other)],
            &["two scenarios are named `paper-fixed`"],
        ),
    ];
    for (i, (extra_args, needles)) in cases.into_iter().enumerate() {
        let out = base.join(format!("out-{i}"));
        let (ok, _, err) = run(xtask()
            .arg("reproduce")
            .arg("--out")
            .arg(&out)
            .args(&extra_args)
            .arg("--no-plots"));
        assert!(!ok, "{extra_args:?}: accepted");
        for n in needles {
            assert!(
                err.contains(n),
                "{extra_args:?}: {err:?} does not name {n:?}"
            );
        }
        assert!(
            listing(&out).is_empty(),
            "{extra_args:?} wrote {:?}",
            listing(&out)
        );
    }
    // Nothing escaped the output directories.
    let parent = base.parent().unwrap();
    assert!(!parent.join("escaped.csv").exists());
    assert!(!base.join("escaped.csv").exists());
}

#[test]
fn a_path_that_cannot_be_written_is_found_before_the_work() {
    let out = scratch("blocked");
    fs::create_dir_all(out.join("fig3c_path.png")).unwrap();
    let start = Instant::now();
    let (ok, _, err) = run(xtask().arg("reproduce").arg("--out").arg(&out));
    assert!(!ok);
    assert!(
        err.contains("fig3c_path.png") && err.contains("not a regular file"),
        "{err}"
    );
    assert_eq!(listing(&out), [".manifest.json.lock", "fig3c_path.png"]);
    // Refused before the runs, not after them (a run takes seconds in this build).
    assert!(start.elapsed() < Duration::from_secs(20));
}

#[test]
fn the_step_asked_for_is_the_step_used_and_recorded() {
    let out = scratch("honoured");
    let (ok, stdout, err) = run(xtask()
        .args([
            "reproduce",
            "--t-final",
            "1",
            "--dt",
            "0.002",
            "--no-plots",
            "--no-accuracy-check",
            "--out",
        ])
        .arg(&out));
    assert!(ok, "{err}");
    // The settle time that had to follow --t-final is said and recorded.
    assert!(
        stdout.contains("time.settle_time_s lowered to 0.5 s"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for (run, cfg) in summary["runs"]
        .as_array()
        .unwrap()
        .iter()
        .zip(summary["scenarios"].as_array().unwrap())
    {
        assert_eq!(run["steps"], 500, "{run}");
        assert_eq!(cfg["simulation"]["integrator"]["dt_s"], 0.002);
        assert_eq!(cfg["time"]["t_final_s"], 1.0);
        assert_eq!(cfg["time"]["settle_time_s"], 0.5);
    }
    assert_eq!(summary["overrides"]["dt_s"], 0.002);
    assert_eq!(summary["overrides"]["paper-fixed: time.settle_time_s"], 0.5);
    let m = verify(&out, "manifest.json").unwrap();
    let names: Vec<&str> = m.files.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "paper-adaptive.csv",
            "paper-fixed.csv",
            "replay.html",
            "summary.json"
        ]
    );
    // `cargo xtask verify` agrees, and finds a file changed after the run.
    let (ok, stdout, err) = run(xtask().arg("verify").arg(&out));
    assert!(ok && stdout.contains("4 files"), "{stdout} {err}");
    fs::write(out.join("paper-fixed.csv"), "t [s]\n0\n").unwrap();
    let (ok, _, err) = run(xtask().arg("verify").arg(&out));
    assert!(
        !ok && err.contains("paper-fixed.csv") && err.contains("size"),
        "{err}"
    );
}

#[test]
fn a_second_run_into_a_directory_in_use_is_refused() {
    let out = scratch("in-use");
    // Another run holds the directory (here: this process, as a running reproduce would).
    let held = RunOutputs::begin(&out, "manifest.json", &[]).unwrap();
    let (ok, _, err) = run(xtask()
        .args(["reproduce", "--t-final", "1", "--no-plots", "--out"])
        .arg(&out));
    assert!(!ok);
    assert!(
        err.contains("another run is writing these outputs"),
        "{err}"
    );
    assert!(err.contains(".manifest.json.lock"), "{err}");
    assert_eq!(listing(&out), [".manifest.json.lock"]);
    // A sweep into the same file is refused the same way.
    let csv = out.join("sweep.csv");
    let (_single, _) = RunOutputs::single(&csv).unwrap();
    let (ok, _, err) = run(xtask()
        .args(["sweep", "--n", "2", "--t-final", "1", "--out"])
        .arg(&csv));
    assert!(!ok);
    assert!(err.contains("another run"), "{err}");
    assert!(!csv.exists());
    drop(held);
    let (ok, _, err) = quick_run(&out);
    assert!(ok, "{err}");
    verify(&out, "manifest.json").unwrap();
}

#[test]
fn of_two_concurrent_runs_into_one_directory_the_second_is_refused() {
    let out = scratch("concurrent");
    // A run of about a second in this build, long enough for the second to start inside it.
    let long = [
        "reproduce",
        "--t-final",
        "100",
        "--no-plots",
        "--no-accuracy-check",
        "--out",
    ];
    let mut first = xtask()
        .args(long)
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while !out.join(".manifest.json.lock").exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the first run never started"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    let (second_ok, _, err) = run(xtask().args(long).arg(&out));
    assert!(
        first.try_wait().unwrap().is_none(),
        "the first run ended before the second did: nothing was concurrent (make it longer)"
    );
    assert!(!second_ok, "two runs went ahead in one directory");
    assert!(
        err.contains("another run is writing these outputs"),
        "{err}"
    );
    assert!(first.wait().unwrap().success(), "the first run failed");
    let m = verify(&out, "manifest.json").unwrap();
    assert_eq!(m.files.len(), 4);
}

#[test]
fn an_interrupted_run_leaves_no_truncated_file_under_a_final_name() {
    let out = scratch("killed");
    // A long trace (100 001 rows per run), so that the kill lands while a file is being written.
    let mut child = xtask()
        .args([
            "reproduce",
            "--t-final",
            "100",
            "--set",
            "time.output_interval_s=0.001",
            "--no-plots",
            "--no-accuracy-check",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let temporary = loop {
        if let Some(t) = listing(&out)
            .into_iter()
            .find(|n| n.starts_with(".paper-fixed.csv.tmp-"))
        {
            break t;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it could be interrupted mid-write");
        }
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "no trace was ever written"
        );
        std::thread::sleep(Duration::from_millis(1));
    };
    child.kill().unwrap();
    child.wait().unwrap();
    let left = listing(&out);
    assert!(left.contains(&temporary), "{left:?}");
    // No final name of a file that was not finished, and no manifest: the directory says the
    // run did not finish.
    for name in [
        "paper-fixed.csv",
        "paper-adaptive.csv",
        "summary.json",
        "manifest.json",
    ] {
        assert!(
            !left.iter().any(|n| n == name),
            "{name} left by a killed run: {left:?}"
        );
    }
    assert!(matches!(
        verify(&out, "manifest.json"),
        Err(OutputError::NoManifest { .. })
    ));
    // The lock went with the process: the next run goes ahead, and cleans the temporary up.
    let (ok, _, err) = quick_run(&out);
    assert!(ok, "{err}");
    let left = listing(&out);
    assert!(!left.contains(&temporary), "{left:?}");
    let m = verify(&out, "manifest.json").unwrap();
    let rows = fs::read_to_string(out.join("paper-fixed.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 102, "header + 101 rows of a 1 s run at 0.01 s");
    assert_eq!(m.files.len(), 4);
}

#[test]
fn the_tables_and_the_sweep_are_written_whole_with_a_manifest() {
    let out = scratch("sweep");
    let csv = out.join("sweep.csv");
    let (ok, _, err) = run(xtask()
        .args(["sweep", "--n", "3", "--t-final", "1", "--out"])
        .arg(&csv));
    assert!(ok, "{err}");
    let m = verify(&out, "sweep.manifest.json").unwrap();
    assert_eq!(m.files[0].name, "sweep.csv");
    assert_eq!(fs::read_to_string(&csv).unwrap().lines().count(), 4);
    assert_eq!(
        listing(&out),
        [
            ".sweep.manifest.json.lock",
            "sweep.csv",
            "sweep.manifest.json"
        ]
    );
}

#[test]
fn slurm_array_tasks_write_their_shards_and_merge_gives_the_unsharded_table() {
    let out = scratch("shards");
    let sweep = [
        "sweep",
        "--grid",
        "inner.k1=5,10",
        "--vary",
        "inner.kappa_e_m=0.8:0.9",
        "--n",
        "3",
        "--t-final",
        "0.3",
        "--threads",
        "1",
    ];
    let (ok, _, err) = run(xtask().args(sweep).arg("--out").arg(out.join("whole.csv")));
    assert!(ok, "{err}");
    // `--array=1-3`: tasks 1, 2, 3 are shards 0, 1, 2; shard 1 not yet run.
    let shards = out.join("shards");
    for id in ["1", "3"] {
        let (ok, stdout, err) = run(xtask()
            .args(sweep)
            .arg("--out")
            .arg(shards.join("sweep.csv"))
            .env("SLURM_ARRAY_TASK_ID", id)
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .env("SLURM_ARRAY_TASK_MIN", "1"));
        assert!(ok, "{err}");
        assert!(stdout.contains("from SLURM_ARRAY_TASK_ID"), "{stdout}");
    }
    let (ok, _, err) = run(xtask().args(["sweep", "merge"]).arg(&shards));
    assert!(!ok);
    assert!(
        err.contains("1 of 3 shards missing: 1") && err.contains("--array=1"),
        "{err}"
    );
    assert!(
        !shards.join("sweep.csv").exists(),
        "no table while a shard is missing"
    );
    let (ok, _, err) = run(xtask()
        .args(sweep)
        .args(["--shard", "1/3", "--out"])
        .arg(shards.join("sweep.csv")));
    assert!(ok, "{err}");
    let (ok, stdout, err) = run(xtask().args(["sweep", "merge"]).arg(&shards));
    assert!(ok, "{err}");
    assert!(stdout.contains("merged 3 shards"), "{stdout}");
    assert_eq!(
        fs::read(shards.join("sweep.csv")).unwrap(),
        fs::read(out.join("whole.csv")).unwrap()
    );
    verify(&shards, "sweep.manifest.json").unwrap();
    verify(&shards, "sweep.shard-1-of-3.manifest.json").unwrap();
    fs::remove_dir_all(&out).ok();
}

#[test]
fn a_shard_killed_while_it_runs_is_named_missing_and_its_rerun_merges() {
    let out = scratch("killed-shard");
    let sweep = |shard: &str| {
        let mut c = xtask();
        c.args([
            "sweep",
            "--vary",
            "inner.kappa_e_m=0.8:0.9",
            "--n",
            "400",
            "--t-final",
            "0.5",
            "--threads",
            "1",
            "--shard",
            shard,
            "--out",
        ])
        .arg(out.join("sweep.csv"));
        c
    };
    let (ok, _, err) = run(&mut sweep("0/2"));
    assert!(ok, "{err}");
    // Shard 1 killed as soon as its rows are streaming into the hidden temporary.
    let mut child = sweep("1/2")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if listing(&out)
            .iter()
            .any(|n| n.starts_with(".sweep.shard-1-of-2.csv.tmp-"))
        {
            break;
        }
        assert!(child.try_wait().unwrap().is_none(), "the shard ended first");
        assert!(start.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(1));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!out.join("sweep.shard-1-of-2.csv").exists());
    let (ok, _, err) = run(xtask().args(["sweep", "merge"]).arg(&out));
    assert!(!ok);
    assert!(err.contains("1 of 2 shards missing: 1"), "{err}");
    let (ok, _, err) = run(&mut sweep("1/2"));
    assert!(ok, "{err}");
    let (ok, stdout, err) = run(xtask().args(["sweep", "merge"]).arg(&out));
    assert!(ok, "{err}");
    assert!(stdout.contains("(400 variants)"), "{stdout}");
    fs::remove_dir_all(&out).ok();
}

const PANDA_ADAPTIVE: &str = include_str!("../../crates/hri-arm/scenarios/panda-adaptive.toml");

/// `--study panda`: both runs, the ratio printed, every planned file written and listed in the
/// manifest; an arm scenario file runs the same way; mixing planar and arm files, `--check`
/// and `--study` with `--config` are refused before anything is written.
#[test]
fn the_panda_study_runs_with_its_table_traces_and_figures() {
    let dir = scratch("panda");
    let out = dir.join("out");
    let (ok, stdout, stderr) = run(xtask()
        .args([
            "reproduce",
            "--study",
            "panda",
            "--t-final",
            "2",
            "--set",
            "inner.kappa_e_m=0.25",
            "--out",
        ])
        .arg(&out));
    assert!(ok, "{stdout}\n{stderr}");
    assert!(stdout.contains("C adaptive / fixed (panda):"), "{stdout}");
    assert!(stdout.contains("accuracy `panda-adaptive`"), "{stdout}");
    let files = listing(&out);
    for f in [
        "panda-adaptive.csv",
        "panda-fixed.csv",
        "panda-adaptive_path.png",
        "panda-fixed_impedance.svg",
        "panda-adaptive_model_error.png",
        "panda-adaptive_positions.svg",
        "panda_force_comparison.png",
        "summary.json",
        "manifest.json",
    ] {
        assert!(files.contains(&f.to_string()), "{f} missing from {files:?}");
    }
    verify(&out, "manifest.json").unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(
        summary["ratio_adaptive_over_fixed"]["panda"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert_eq!(summary["scenarios"][0]["inner"]["kappa_e_m"], 0.25);
    assert_eq!(
        summary["runs"][1]["metrics"]["final_b_r"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    let header = fs::read_to_string(out.join("panda-adaptive.csv")).unwrap();
    assert!(header.lines().next().unwrap().contains("x3 [m]"));

    // An arm scenario file.
    let file = dir.join("mine.toml");
    fs::write(
        &file,
        PANDA_ADAPTIVE.replace("name = \"panda-adaptive\"", "name = \"mine\""),
    )
    .unwrap();
    let (ok, stdout, stderr) = run(xtask()
        .args([
            "reproduce",
            "--t-final",
            "1",
            "--no-plots",
            "--no-accuracy-check",
            "--config",
        ])
        .arg(&file)
        .arg("--out")
        .arg(dir.join("mine")));
    assert!(ok, "{stdout}\n{stderr}");
    assert_eq!(
        listing(&dir.join("mine")),
        [
            ".manifest.json.lock",
            "manifest.json",
            "mine.csv",
            "replay.html",
            "summary.json"
        ]
    );

    // Refusals, before anything is written.
    let planar = scenario_file(
        &dir,
        "planar.toml",
        "name = \"paper-fixed\"",
        "name = \"planar\"",
    );
    for (args, says) in [
        (
            vec![
                "--config".into(),
                file.display().to_string(),
                "--config".into(),
                planar.display().to_string(),
            ],
            "mix the planar arm",
        ),
        (
            vec!["--study".into(), "panda".into(), "--check".into()],
            "--check",
        ),
        (
            vec![
                "--study".into(),
                "ur5".into(),
                "--config".into(),
                file.display().to_string(),
            ],
            "drop --config",
        ),
        (vec!["--study".into(), "kuka".into()], "kuka"),
    ] {
        let refused = dir.join("refused");
        let (ok, _, stderr) = run(xtask()
            .arg("reproduce")
            .args(&args)
            .arg("--out")
            .arg(&refused));
        assert!(!ok && stderr.contains(says), "{args:?}: {stderr}");
        assert!(
            listing(&refused).is_empty(),
            "{args:?} wrote {:?}",
            listing(&refused)
        );
    }
}

/// Refused with a message that says what to do, and nothing written: the cases of the second
/// hostile-input trial, each with a variation beside it.
#[test]
fn hostile_inputs_are_refused_with_what_to_do() {
    let base = scratch("hostile");
    let sweep_base = ["sweep", "--n", "2", "--t-final", "0.2"];
    // (arguments, environment, what the message must name)
    type Case<'a> = (Vec<String>, Vec<(&'a str, &'a str)>, &'a [&'a str]);
    let cases: Vec<Case> = vec![
        // A choice, a switch or a list of names cannot be drawn from a range.
        (
            args(&[&sweep_base[..], &["--vary", "inner.law=0.8:2"]].concat()),
            vec![],
            &["`inner.law` is a choice", "--grid"],
        ),
        (
            args(&[&sweep_base[..], &["--vary", "inner.network.inputs=0:1"]].concat()),
            vec![],
            &["a list of names", "--set"],
        ),
        // Half a Slurm job array, and a step of 0.
        (
            args(&[&sweep_base[..], &["--vary", "inner.k1=5:10"]].concat()),
            vec![("SLURM_ARRAY_TASK_ID", "2")],
            &["SLURM_ARRAY_TASK_COUNT is not", "--shard I/N"],
        ),
        (
            args(&[&sweep_base[..], &["--vary", "inner.k1=5:10"]].concat()),
            vec![
                ("SLURM_ARRAY_TASK_ID", "2"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_STEP", "0"),
            ],
            &["SLURM_ARRAY_TASK_STEP=0"],
        ),
        // An unknown name in a list, named with the valid ones.
        (
            args(&[
                "reproduce",
                "--set",
                "inner.network.inputs=[\"e1\", \"bogus\"]",
            ]),
            vec![],
            &["unknown variant `bogus`", "`xr_ddot`"],
        ),
        // The 3-D inputs.
        (
            args(&[
                "reproduce",
                "--study",
                "panda",
                "--set",
                "desired.in_plane_x=[1, 0, 1]",
            ]),
            vec![],
            &["parallel to `desired.normal`", "[1.0, 0.0, 1.0]"],
        ),
        (
            args(&[
                "reproduce",
                "--study",
                "ur5",
                "--set",
                "robot.ik.max_iterations=0",
            ]),
            vec![],
            &["`robot.ik.max_iterations` must be at least 1, got 0"],
        ),
        (
            args(&[
                "reproduce",
                "--study",
                "panda",
                "--set",
                "robot.posture.posture_rad=[0, 0, 0, -0.01, 0, 1.5, 0]",
            ]),
            vec![],
            &["posture_rad[3]", "panda_joint4", "outside its limits"],
        ),
        (
            args(&[
                "reproduce",
                "--study",
                "panda",
                "--set",
                "robot.posture.stiffness_nm_per_rad=1e300",
            ]),
            vec![],
            &[
                "robot.posture.stiffness_nm_per_rad",
                "lower the gains or the step",
            ],
        ),
        (
            args(&[
                "reproduce",
                "--study",
                "ur5",
                "--set",
                "desired.angular_rate_rad_s=1e6",
            ]),
            vec![],
            &["desired.angular_rate_rad_s", "is beyond 100"],
        ),
        (
            args(&["reproduce", "--set", "desired.angular_rate_rad_s=-2e3"]),
            vec![],
            &["desired.angular_rate_rad_s", "is beyond 100"],
        ),
    ];
    for (i, (extra, env, needles)) in cases.into_iter().enumerate() {
        let out = base.join(format!("out-{i}"));
        let mut cmd = xtask();
        cmd.args(&extra).arg("--out").arg(out.join("o.csv"));
        if extra[0] == "reproduce" {
            cmd.args(["--no-plots", "--t-final", "0.2"]);
        }
        for (k, v) in &env {
            cmd.env(k, v);
        }
        let (ok, _, err) = run(&mut cmd);
        assert!(!ok, "{extra:?}: accepted");
        for n in needles {
            assert!(err.contains(n), "{extra:?}: {err:?} does not name {n:?}");
        }
        // Said once, not once per layer of the error.
        assert_eq!(
            err.matches(needles[0]).count(),
            1,
            "{extra:?}: said twice: {err}"
        );
        assert!(
            listing(&out).is_empty(),
            "{extra:?} wrote {:?}",
            listing(&out)
        );
    }
    // A type error is said once.
    let (ok, _, err) = run(xtask()
        .args(sweep_base)
        .args([
            "--set",
            "inner.k1=true",
            "--vary",
            "inner.kappa_e_m=0.8:0.9",
            "--out",
        ])
        .arg(base.join("t.csv")));
    assert!(!ok);
    assert_eq!(err.matches("invalid type").count(), 1, "{err}");
    // The benchmark summary may not overwrite one of criterion's results it reads.
    let est = base
        .join("criterion")
        .join("b")
        .join("new")
        .join("estimates.json");
    let (ok, _, err) = run(xtask().args(["bench", "--summary-only", "--out"]).arg(&est));
    assert!(!ok);
    assert!(err.contains("a file criterion writes"), "{err}");
    assert!(!est.exists());
    // verify of a directory that is not there says so.
    let (ok, _, err) = run(xtask().arg("verify").arg(base.join("nosuch")));
    assert!(!ok);
    assert!(err.contains("no such directory"), "{err}");
    // --help says what a scalar does to an array.
    let (_, help, _) = run(xtask().args(["reproduce", "--help"]));
    assert!(help.contains("sets every element"), "{help}");
    let (_, help, _) = run(xtask().args(["sweep", "--help"]));
    assert!(help.contains("sets every element"), "{help}");
    fs::remove_dir_all(&base).ok();
}

fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// A direction the user can write is the direction it names: the Panda study with its plane's
/// normal written `[1e200, 0, 1e200]` is the study with `[1, 0, 1]`.
#[test]
fn a_normal_of_any_scale_is_the_plane_it_names() {
    let base = scratch("normal");
    let c = |out: &str, set: &[&str]| {
        let mut cmd = xtask();
        cmd.args([
            "reproduce",
            "--study",
            "panda",
            "--t-final",
            "0.3",
            "--no-plots",
            "--no-accuracy-check",
        ]);
        for s in set {
            cmd.args(["--set", s]);
        }
        let (ok, _, err) = run(cmd.arg("--out").arg(base.join(out)));
        assert!(ok, "{set:?}: {err}");
        let summary: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(base.join(out).join("summary.json")).unwrap())
                .unwrap();
        (
            summary["runs"][1]["metrics"]["cost_c_n2s"]
                .as_f64()
                .unwrap(),
            fs::read(base.join(out).join("panda-adaptive.csv")).unwrap(),
        )
    };
    let want = c("plain", &[]);
    assert_eq!(c("huge", &["desired.normal=[1e200, 0, 1e200]"]), want);
    assert_eq!(c("tiny", &["desired.normal=[1e-300, 0, 1e-300]"]), want);
    fs::remove_dir_all(&base).ok();
}

/// A merge refuses to write over what it reads, and a shard changed after it was written is
/// named; a run that stopped at a fault is reported by verify and marked in its figures.
#[test]
fn merge_and_verify_say_what_is_wrong() {
    let dir = scratch("merge-verify");
    let shards = dir.join("shards");
    let sweep = |i: u64| {
        run(xtask()
            .args([
                "sweep",
                "--vary",
                "inner.kappa_e_m=0.8:0.9",
                "--n",
                "6",
                "--t-final",
                "0.2",
                "--threads",
                "1",
                "--shard",
                &format!("{i}/3"),
                "--out",
            ])
            .arg(shards.join("sw.csv")))
    };
    for i in 0..3 {
        let (ok, _, err) = sweep(i);
        assert!(ok, "{err}");
    }
    let shard0 = shards.join("sw.shard-0-of-3.csv");
    let before = fs::read(&shard0).unwrap();
    for out in ["sw.shard-0-of-3.csv", "sw.shard-2-of-3.manifest.json"] {
        let (ok, _, err) = run(xtask()
            .args(["sweep", "merge"])
            .arg(&shards)
            .arg("--out")
            .arg(shards.join(out)));
        assert!(!ok, "{out}: merged over an input");
        assert!(err.contains("one of this run's inputs"), "{err}");
    }
    assert_eq!(fs::read(&shard0).unwrap(), before, "the input was touched");
    verify(&shards, "sw.shard-0-of-3.manifest.json").unwrap();
    // A row edited after the shard was written: named, nothing merged.
    let text = String::from_utf8(before.clone()).unwrap();
    let edited = text.replacen(",true,", ",false,", 1);
    assert_ne!(edited, text);
    fs::write(&shard0, edited).unwrap();
    let (ok, _, err) = run(xtask().args(["sweep", "merge"]).arg(&shards));
    assert!(!ok);
    assert!(
        err.contains("sw.shard-0-of-3.csv") && err.contains("changed after it was written"),
        "{err}"
    );
    assert!(!shards.join("sw.csv").exists());
    fs::write(&shard0, &before).unwrap();
    let (ok, _, err) = run(xtask().args(["sweep", "merge"]).arg(&shards));
    assert!(ok, "{err}");

    // A run that stops at its start: its files are whole, verify says the run is not.
    let cfg = stiff_scenario(&dir);
    let out = dir.join("stopped");
    let (ok, _, err) = run(xtask()
        .args([
            "reproduce",
            "--t-final",
            "0.2",
            "--no-accuracy-check",
            "--config",
        ])
        .arg(&cfg)
        .arg("--out")
        .arg(&out));
    assert!(!ok, "a stopped run exits non-zero");
    assert!(err.contains("at the start of the run"), "{err}");
    let (ok, _, err) = run(xtask().arg("verify").arg(&out));
    assert!(!ok, "verify passed a stopped run");
    assert!(
        err.contains("incomplete: run `stiff` stopped at t ="),
        "{err}"
    );
    let m = verify(&out, "manifest.json").unwrap();
    assert_eq!(m.incomplete.len(), 1);
    let svg = fs::read_to_string(out.join("stiff_positions.svg")).unwrap();
    assert!(svg.contains("STOPPED at t ="), "the figure carries no mark");
    // A complete run passes.
    let (ok, _, err) = quick_run(&dir.join("complete"));
    assert!(ok, "{err}");
    let (ok, _, err) = run(xtask().arg("verify").arg(dir.join("complete")));
    assert!(ok, "{err}");
    fs::remove_dir_all(&dir).ok();
}

/// A pair whose runs did not both complete gets no ratio: `C` over different spans does not
/// compare. The table says why, the summary holds `null` and the reason; the stopped run gets no
/// accuracy check.
#[test]
fn a_pair_with_a_stopped_run_gets_no_ratio_and_says_why() {
    let dir = scratch("withheld");
    let fixed = dir.join("fixed.toml");
    fs::write(
        &fixed,
        PAPER_FIXED.replacen("ks = [200.0, 200.0]", "ks = [1e9, 1e9]", 1),
    )
    .unwrap();
    let adaptive = dir.join("adaptive.toml");
    fs::write(
        &adaptive,
        include_str!("../../crates/hri-scenarios/scenarios/paper-adaptive.toml"),
    )
    .unwrap();
    let out = dir.join("out");
    let (ok, stdout, err) = run(xtask()
        .args(["reproduce", "--t-final", "0.2", "--no-plots"])
        .arg("--config")
        .arg(&fixed)
        .arg("--config")
        .arg(&adaptive)
        .arg("--out")
        .arg(&out));
    assert!(!ok, "a stopped run exits non-zero");
    assert!(
        stdout.contains("C adaptive / fixed (paper): not given")
            && stdout.contains("paper-fixed, STOPPED at t ="),
        "{stdout}\n{err}"
    );
    assert!(!stdout.contains("ratio C_adaptive / C_fixed ="), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["ratio_adaptive_over_fixed"].is_null(), "{summary}");
    assert!(
        summary["ratio_withheld"]
            .as_str()
            .is_some_and(|w| w.contains("paper-fixed, STOPPED")),
        "{summary}"
    );
    // The stopped run gets no DOPRI5 check (nothing to compare over its span).
    let checks = summary["accuracy_check"].as_array().unwrap();
    assert_eq!(checks.len(), 1, "{summary}");
    assert_eq!(checks[0]["scenario"], "paper-adaptive");
    assert!(err.contains("run `paper-fixed` stopped at t ="), "{err}");
    fs::remove_dir_all(&dir).ok();
}

/// A sweep of an arm scenario in 3-D runs as a planar one does: its table has the three axes'
/// figures, and its shards merge into the unsharded table byte for byte.
#[test]
fn an_arm_scenario_sweeps_and_its_shards_merge() {
    let base = scratch("arm-sweep");
    let arm = base.join("arm.toml");
    fs::write(&arm, PANDA_ADAPTIVE).unwrap();
    let table = sweeps_and_merges(&base, &arm, "inner.kappa_e_m=0.05:0.2", 2);
    assert!(
        table.lines().next().unwrap().contains("final_b_r3"),
        "{table}"
    );
}

/// A sweep of 3 variants of the scenario `file` drawing `vary`, whole and in `shards` shards
/// merged: both tables equal, every run completed. The table.
fn sweeps_and_merges(base: &Path, file: &Path, vary: &str, shards: usize) -> String {
    let sweep = |extra: &[&str], out: &Path| {
        let (ok, _, stderr) = run(xtask()
            .args(["sweep", "--n", "3", "--t-final", "0.2", "--vary"])
            .arg(vary)
            .arg("--config")
            .arg(file)
            .args(extra)
            .arg("--out")
            .arg(out));
        assert!(ok, "{stderr}");
    };
    let whole = base.join("whole.csv");
    sweep(&[], &whole);
    let table = fs::read_to_string(&whole).unwrap();
    let header = table.lines().next().unwrap();
    let path = vary.split('=').next().unwrap();
    assert!(header.contains(path), "{header}");
    assert_eq!(table.lines().count(), 4, "{table}");
    assert!(
        table.lines().skip(1).all(|r| r.contains(",true,")),
        "{table}"
    );
    let dir = base.join("shards");
    fs::create_dir_all(&dir).unwrap();
    for i in 0..shards {
        sweep(
            &["--shard", &format!("{i}/{shards}")],
            &dir.join("whole.csv"),
        );
    }
    let merged = base.join("merged.csv");
    let (ok, _, stderr) = run(xtask()
        .args(["sweep", "merge"])
        .arg(&dir)
        .arg("--out")
        .arg(&merged));
    assert!(ok, "{stderr}");
    assert_eq!(fs::read_to_string(&merged).unwrap(), table);
    table
}

/// The scenario's `C` of each run in a summary, by name.
fn costs(summary: &Path) -> Vec<(String, f64)> {
    let v: serde_json::Value = serde_json::from_str(&fs::read_to_string(summary).unwrap()).unwrap();
    v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["name"].as_str().unwrap().to_owned(),
                r["metrics"]["cost_c_n2s"].as_f64().unwrap(),
            )
        })
        .collect()
}

/// A URDF path with a newline in it: the scenario files written beside the results keep it
/// inside their header comment (escaped), and rerun from `--config`.
#[test]
fn a_newline_in_the_urdf_path_stays_in_the_comment() {
    let base = scratch("newline");
    let dir = base.join("two\nlines");
    fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("arm3.urdf");
    fs::write(&urdf, hri_tests::serial_arm_urdf(3)).unwrap();
    let out = base.join("out");
    let quick = ["--t-final", "1", "--no-accuracy-check", "--no-plots"];
    let (ok, _, stderr) = run(xtask()
        .args(["reproduce", "--urdf"])
        .arg(&urdf)
        .args(["--end-link", "tool", "--name", "nl", "--out"])
        .arg(&out)
        .args(quick));
    assert!(ok, "{stderr}");
    let text = fs::read_to_string(out.join("nl-fixed.toml")).unwrap();
    let header: Vec<&str> = text.lines().take_while(|l| !l.is_empty()).collect();
    assert!(header.iter().all(|l| l.starts_with('#')), "{header:?}");
    assert!(header[0].contains("two\\nlines"), "{header:?}");
    let (ok, _, stderr) = run(xtask()
        .args(["reproduce", "--config"])
        .arg(out.join("nl-fixed.toml"))
        .arg("--out")
        .arg(base.join("again"))
        .args(quick));
    assert!(ok, "{stderr}");
    let (ok, _, stderr) = run(xtask().arg("verify").arg(&out));
    assert!(ok, "{stderr}");
    fs::remove_dir_all(&base).ok();
}

/// The scenario files of a derived study record the URDF's SHA-256: rerun on the file edited
/// since, or swapped for another with `--set robot.urdf=...`, they are refused naming the
/// field and what to do; the unchanged file reruns.
#[test]
fn a_derived_study_refuses_an_edited_or_swapped_urdf() {
    let base = scratch("provenance");
    let urdf = base.join("arm3.urdf");
    fs::write(&urdf, hri_tests::serial_arm_urdf(3)).unwrap();
    let other = base.join("arm3b.urdf");
    fs::write(
        &other,
        hri_tests::serial_arm_urdf(3).replacen("<robot", "<!-- another arm -->\n<robot", 1),
    )
    .unwrap();
    let out = base.join("out");
    let quick = ["--t-final", "1", "--no-accuracy-check", "--no-plots"];
    let (ok, _, stderr) = run(xtask()
        .args(["reproduce", "--urdf"])
        .arg(&urdf)
        .args(["--end-link", "tool", "--name", "pv", "--out"])
        .arg(&out)
        .args(quick));
    assert!(ok, "{stderr}");
    let written = fs::read_to_string(out.join("pv-fixed.toml")).unwrap();
    assert!(written.contains("urdf_sha256 = "), "{written}");
    let rerun = |extra: &[&str], to: &str| {
        run(xtask()
            .args(["reproduce", "--config"])
            .arg(out.join("pv-fixed.toml"))
            .arg("--out")
            .arg(base.join(to))
            .args(quick)
            .args(extra))
    };
    let (ok, _, stderr) = rerun(&[], "same");
    assert!(ok, "{stderr}");
    let set = format!("robot.urdf=\"{}\"", other.display());
    let (ok, _, stderr) = rerun(&["--set", &set], "swapped");
    assert!(!ok);
    assert!(
        stderr.contains("robot.urdf_sha256") && stderr.contains("changed since"),
        "{stderr}"
    );
    // The manifest recorded the URDF the run read: verify names it once it is edited.
    let m = verify(&out, "manifest.json").unwrap();
    assert_eq!(m.inputs.len(), 1, "{:?}", m.inputs);
    fs::write(
        &urdf,
        format!("{}\n<!-- edited -->\n", hri_tests::serial_arm_urdf(3)),
    )
    .unwrap();
    let (ok, _, stderr) = run(xtask().arg("verify").arg(&out));
    assert!(!ok);
    assert!(
        stderr.contains("arm3.urdf") && stderr.contains("changed after the run"),
        "{stderr}"
    );
    let (ok, _, stderr) = rerun(&[], "edited");
    assert!(!ok);
    assert!(stderr.contains("remove robot.urdf_sha256"), "{stderr}");
    fs::remove_dir_all(&base).ok();
}

#[test]
fn your_own_arm_is_studied_in_one_command_and_its_files_rerun_it() {
    let base = scratch("own-arm");
    let urdf = base.join("arm5.urdf");
    fs::write(&urdf, hri_tests::serial_arm_urdf(5)).unwrap();
    let out = base.join("out");
    let (ok, stdout, stderr) = run(xtask()
        .args(["reproduce", "--urdf"])
        .arg(&urdf)
        .args([
            "--end-link",
            "tool",
            "--t-final",
            "2",
            "--no-accuracy-check",
            "--no-plots",
            "--name",
            "mine",
            "--out",
        ])
        .arg(&out));
    assert!(ok, "{stderr}");
    // What it chose is said.
    for said in [
        "5 joints",
        "robot.start_posture_rad",
        "desired",
        "inner.kappa_e_m",
        "robot.posture",
        "C adaptive / fixed (mine)",
    ] {
        assert!(stdout.contains(said), "{said}: {stdout}");
    }
    let files = listing(&out);
    for f in [
        "mine-adaptive.toml",
        "mine-fixed.toml",
        "mine-adaptive.csv",
        "summary.json",
        "manifest.json",
    ] {
        assert!(files.contains(&f.to_string()), "{f}: {files:?}");
    }
    // The written pair reruns the same study from --config; the manifest lists it.
    let manifest = fs::read_to_string(out.join("manifest.json")).unwrap();
    assert!(manifest.contains("mine-fixed.toml"), "{manifest}");
    let again = base.join("again");
    let (ok, _, stderr) = run(xtask()
        .args(["reproduce", "--no-accuracy-check", "--no-plots", "--config"])
        .arg(out.join("mine-fixed.toml"))
        .arg("--config")
        .arg(out.join("mine-adaptive.toml"))
        .arg("--out")
        .arg(&again));
    assert!(ok, "{stderr}");
    assert_eq!(
        costs(&out.join("summary.json")),
        costs(&again.join("summary.json"))
    );
    assert_eq!(
        fs::read(out.join("mine-adaptive.csv")).unwrap(),
        fs::read(again.join("mine-adaptive.csv")).unwrap()
    );
}

#[test]
fn what_the_one_command_study_cannot_do_names_the_flag_to_add() {
    let base = scratch("own-arm-errors");
    let panda =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates/hri-urdf/robots/panda/panda.urdf");
    let kinova = hri_tests::robot("kinova.urdf");
    let long_name = "n".repeat(56);
    let cases: Vec<(Vec<String>, &str)> = vec![
        // A name with no room for `-adaptive` (55 characters at most).
        (
            args(&[
                "--urdf",
                panda.to_str().unwrap(),
                "--end-link",
                "panda_link8",
                "--name",
                &long_name,
            ]),
            "--name NAME",
        ),
        // A branch not locked: the Panda's fingers.
        (
            args(&[
                "--urdf",
                panda.to_str().unwrap(),
                "--end-link",
                "panda_hand_tcp",
            ]),
            "--locked JOINT=VALUE",
        ),
        // Too few joints.
        (
            args(&[
                "--urdf",
                panda.to_str().unwrap(),
                "--end-link",
                "panda_link2",
            ]),
            "--end-link LINK",
        ),
        // An unreachable path: the Kinova arm's mid-range posture stands straight up.
        (
            args(&[
                "--urdf",
                kinova.to_str().unwrap(),
                "--end-link",
                "j2s6s200_end_effector",
            ]),
            "--start-posture",
        ),
        // A start outside the limits.
        (
            args(&[
                "--urdf",
                kinova.to_str().unwrap(),
                "--end-link",
                "j2s6s200_end_effector",
                "--start-posture",
                "0,0.1,1.3,0,2,0",
            ]),
            "j2s6s200_joint_2",
        ),
        (
            args(&[
                "--urdf",
                kinova.to_str().unwrap(),
                "--end-link",
                "j2s6s200_end_effector",
                "--start-posture",
                "0,2.9",
            ]),
            "6 joints",
        ),
        (args(&["--urdf", kinova.to_str().unwrap()]), "--end-link"),
        (
            args(&[
                "--urdf",
                kinova.to_str().unwrap(),
                "--end-link",
                "x",
                "--tool-offset",
                "1,2",
            ]),
            "three numbers",
        ),
        (
            args(&[
                "--urdf",
                kinova.to_str().unwrap(),
                "--end-link",
                "x",
                "--locked",
                "j1",
            ]),
            "JOINT=VALUE",
        ),
        (
            args(&[
                "--urdf",
                kinova.to_str().unwrap(),
                "--end-link",
                "x",
                "--start-posture",
                "0,nan",
            ]),
            "not finite",
        ),
        (
            args(&["--urdf", "/no/such/arm.urdf", "--end-link", "tool"]),
            "/no/such/arm.urdf",
        ),
        (
            args(&[
                "--urdf",
                kinova.to_str().unwrap(),
                "--end-link",
                "x",
                "--study",
                "panda",
            ]),
            "drop --config and --study",
        ),
    ];
    for (i, (a, says)) in cases.iter().enumerate() {
        let out = base.join(format!("out{i}"));
        let (ok, _, stderr) = run(xtask().arg("reproduce").args(a).arg("--out").arg(&out));
        assert!(!ok, "{a:?} was accepted");
        assert!(
            stderr.contains(says),
            "{a:?}: expected {says:?} in {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(listing(&out).is_empty(), "{a:?} wrote {:?}", listing(&out));
    }
}

#[test]
fn a_urdf_arm_scenario_sweeps_and_its_shards_merge() {
    let base = scratch("urdf-sweep");
    // The scenario names its arm relative to itself.
    fs::create_dir_all(base.join("robots")).unwrap();
    fs::write(base.join("robots/arm4.urdf"), hri_tests::serial_arm_urdf(4)).unwrap();
    let d = hri_arm::study_of(&hri_arm::ArmStudyOptions::new(
        base.join("robots/arm4.urdf"),
        "tool",
    ))
    .unwrap();
    let mut c = d.adaptive;
    c.robot.urdf = Some("robots/arm4.urdf".into());
    let file = base.join("arm4.toml");
    fs::write(&file, c.to_toml()).unwrap();
    sweeps_and_merges(&base, &file, "robot.posture.stiffness_nm_per_rad=0.5:4", 3);
}

/// The pose study (beyond the paper) through `reproduce`: the shipped Panda pair with its
/// orientation figures, the torque's C apart in the table and the summary; pose and position
/// scenarios are not mixed in one run, and `--check` of a pose study takes its canonical runs.
#[test]
fn the_pose_study_runs_with_its_orientation_figures_and_both_costs() {
    let dir = scratch("pose");
    let out = dir.join("out");
    let (ok, stdout, stderr) = run(xtask()
        .args([
            "reproduce",
            "--study",
            "panda-pose",
            "--t-final",
            "2",
            "--out",
        ])
        .arg(&out));
    assert!(ok, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("C adaptive / fixed (panda-pose): force"),
        "{stdout}"
    );
    assert!(
        stdout.contains("C adaptive / fixed (panda-pose): torque"),
        "{stdout}"
    );
    let files = listing(&out);
    for f in [
        "panda-pose-adaptive.csv",
        "panda-pose-adaptive_orientation_error.png",
        "panda-pose-fixed_rotational_impedance.svg",
        "panda-pose_torque_comparison.png",
        "panda-pose_force_comparison.svg",
        "panda-pose-adaptive_path.png",
    ] {
        assert!(files.contains(&f.to_string()), "{f} missing from {files:?}");
    }
    verify(&out, "manifest.json").unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let torque = summary["runs"][0]["metrics"]["orientation"]["cost_torque_n2m2s"]
        .as_f64()
        .unwrap();
    assert!(torque > 0.0, "{summary}");
    assert!(summary["ratio_torque_adaptive_over_fixed"]["panda-pose"].is_f64());
    assert!(
        summary["accuracy_check"][0]["torque"]["rel_diff"]
            .as_f64()
            .unwrap()
            < 1e-4
    );
    let trace = fs::read_to_string(out.join("panda-pose-fixed.csv")).unwrap();
    let header = trace.lines().next().unwrap();
    assert!(header.contains("orientation_margin") && header.contains("cost_torque"));

    // A pose scenario and a position scenario in one run: refused, both named.
    let pose = dir.join("pose.toml");
    fs::write(&pose, hri_arm::PANDA_POSE_ADAPTIVE_TOML).unwrap();
    let point = dir.join("point.toml");
    fs::write(&point, PANDA_ADAPTIVE).unwrap();
    let (ok, _, stderr) = run(xtask()
        .args(["reproduce", "--no-plots", "--config"])
        .arg(&pose)
        .arg("--config")
        .arg(&point)
        .arg("--out")
        .arg(dir.join("mixed")));
    assert!(!ok);
    assert!(
        stderr.contains("mix")
            && stderr.contains("panda-pose-adaptive")
            && stderr.contains("panda-adaptive"),
        "{stderr}"
    );
    // --check of a pose study compares the canonical runs only.
    let (ok, _, stderr) = run(xtask()
        .args([
            "reproduce",
            "--study",
            "panda-pose",
            "--check",
            "--t-final",
            "2",
            "--out",
        ])
        .arg(dir.join("check")));
    assert!(
        !ok && stderr.contains("--check of a pose study"),
        "{stderr}"
    );
    // --pose derives from a URDF only.
    let (ok, _, stderr) = run(xtask().args(["reproduce", "--pose"]));
    assert!(!ok && stderr.contains("--urdf"), "{stderr}");
}

/// A pose scenario sweeps (its new fields vary like any other) and its table carries the
/// orientation's figures beside the position's.
#[test]
fn a_pose_scenario_sweeps_with_the_orientations_figures() {
    let base = scratch("pose-sweep");
    let pose = base.join("pose.toml");
    fs::write(&pose, hri_arm::PANDA_POSE_ADAPTIVE_TOML).unwrap();
    let table = sweeps_and_merges(&base, &pose, "inner.kappa_o_rad=0.3:0.6", 2);
    let header = table.lines().next().unwrap();
    for c in [
        "final_b_r6",
        "cost_torque_n2m2s",
        "max_e1_o_rad",
        "min_barrier_margin_o_rad",
    ] {
        assert!(header.contains(c), "{c} missing: {header}");
    }
}

/// `bench --against-pinocchio` without Pinocchio's wheel says how to install it and measures
/// nothing, successfully (CI has no `pin`).
#[test]
fn the_pinocchio_comparison_without_pin_says_how_to_get_it() {
    let (ok, stdout, stderr) = run(xtask()
        .args(["bench", "--against-pinocchio"])
        .env("PYTHON", "/nonexistent/python3"));
    assert!(ok, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("pip install pin cmeel-eigen==3.4.1")
            && stdout.contains("Nothing was measured"),
        "{stdout}"
    );
}

/// A scenario with `[sensing]` runs beside its exact-force twin: both C and their ratio in the
/// terminal and in `summary.json`, with the estimate's figures.
#[test]
fn a_measured_force_run_is_reported_beside_the_exact_force() {
    let dir = scratch("sensing");
    let text = PAPER_FIXED.replacen(
        "loop = { kind = \"continuous\" }",
        "loop = { kind = \"sampled\", rate_hz = 1000.0 }",
        1,
    ) + "\n[sensing]\nkind = \"wrench_sensor\"\nnoise_sd_n = 0.5\nbias = { kind = \"zero_at\", t_s = 0.0 }\n";
    assert!(
        text.contains("kind = \"sampled\""),
        "fixture's loop line changed"
    );
    let file = dir.join("measured.toml");
    fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let (ok, stdout, stderr) = run(xtask()
        .args(["reproduce", "--t-final", "2", "--no-plots", "--config"])
        .arg(&file)
        .arg("--out")
        .arg(&out));
    assert!(ok, "{stdout}\n{stderr}");
    assert!(
        stdout.contains("measured force (paper-fixed, wrench_sensor)"),
        "{stdout}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let check = &summary["sensing_check"][0];
    let ratio = check["ratio_over_exact"].as_f64().unwrap();
    let (c, exact) = (
        check["cost_c_n2s"].as_f64().unwrap(),
        check["cost_c_exact_n2s"].as_f64().unwrap(),
    );
    assert!((ratio - c / exact).abs() < 1e-12 && ratio != 1.0, "{check}");
    assert!(check["estimate"]["rms_error_n"].as_f64().unwrap() > 0.1);
    assert_eq!(
        summary["runs"][0]["metrics"]["sensing"]["kind"],
        "wrench_sensor"
    );
}

/// Every study run writes `replay.html`, one self-contained file listed in the manifest, with
/// each run in it; `--no-replay` writes none; a run stopped at a fault is in it, marked.
#[test]
fn a_study_writes_its_replay_and_no_replay_skips_it() {
    let dir = scratch("replay");
    let out = dir.join("with");
    let (ok, stdout, err) = quick_run(&out);
    assert!(ok, "{err}");
    assert!(stdout.contains("replay: "), "{stdout}");
    let m = verify(&out, "manifest.json").unwrap();
    assert!(m.files.iter().any(|f| f.name == "replay.html"));
    let html = fs::read_to_string(out.join("replay.html")).unwrap();
    assert!(html.starts_with("<!doctype html>") && html.ends_with("</html>\n"));
    let scene = html.split("id=\"scene\">").nth(1).unwrap();
    let scene: serde_json::Value = serde_json::from_str(
        &scene
            .split("</script>")
            .next()
            .unwrap()
            .replace("<\\/", "</"),
    )
    .unwrap();
    assert_eq!(scene["title"], "paper");
    assert_eq!(scene["planar"], true);
    let cases = scene["cases"].as_array().unwrap();
    let names: Vec<&str> = cases.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["paper-fixed", "paper-adaptive"]);
    assert_eq!(cases[0]["role"], "ghost");
    assert_eq!(cases[1]["role"], "primary");
    assert_eq!(cases[1]["frames"], 101);
    // Base, elbow, tip.
    assert_eq!(cases[1]["points"], 3);
    assert!(cases.iter().all(|c| c["stopped"].is_null()));

    let out = dir.join("without");
    let (ok, _, err) = run(short_reproduce().arg("--no-replay").arg("--out").arg(&out));
    assert!(ok, "{err}");
    assert!(!listing(&out).contains(&"replay.html".to_string()));

    // A run that stops at its start is still replayed, up to its fault and marked there.
    let cfg = stiff_scenario(&dir);
    let out = dir.join("stopped");
    let (ok, _, _) = run(short_reproduce()
        .arg("--config")
        .arg(&cfg)
        .arg("--out")
        .arg(&out));
    assert!(!ok);
    let html = fs::read_to_string(out.join("replay.html")).unwrap();
    assert!(
        html.contains("\"stopped\":{\"message\":"),
        "no stop in the replay"
    );
    fs::remove_dir_all(&dir).ok();
}

/// In a real browser (where Chromium is installed; `.ci/run` installs it): the replay of the
/// planar study and of a Panda run that stops at a joint limit load without an error, draw,
/// change between two instants, move the panel's cursor and mark the stops; the screenshots
/// are listed in the manifest.
#[test]
fn the_replay_shows_in_a_real_browser() {
    let has_chromium = std::env::var_os("CHROMIUM").is_some()
        || std::env::split_paths(&std::env::var_os("PATH").unwrap_or_default())
            .any(|d| d.join("chromium").is_file() || d.join("chromium-browser").is_file());
    if !has_chromium {
        eprintln!("no Chromium here: the browser check is .ci/run's (it installs one)");
        return;
    }
    let dir = scratch("browser");
    let urdf = dir.join("arm4.urdf");
    fs::create_dir_all(&dir).unwrap();
    fs::write(&urdf, hri_tests::serial_arm_urdf_with_visuals(4)).unwrap();
    let urdf = urdf.display().to_string();
    for (name, args) in [
        ("planar", vec!["--t-final", "4"]),
        (
            "primitives",
            vec!["--urdf", &urdf, "--end-link", "tool", "--t-final", "2"],
        ),
        (
            "stopped",
            vec![
                "--study",
                "panda",
                "--set",
                "desired.radius_m=0.8",
                "--t-final",
                "5",
            ],
        ),
    ] {
        let out = dir.join(name);
        let (_, stdout, err) = run(xtask()
            .arg("reproduce")
            .args(&args)
            .args(["--no-plots", "--no-accuracy-check", "--replay-screenshots"])
            .arg("--out")
            .arg(&out));
        assert!(
            stdout.contains("loads without error at both instants"),
            "{name}: {stdout}\n{err}"
        );
        if name == "stopped" {
            assert!(stdout.contains("2 stop(s) marked"), "{stdout}");
        }
        // The description's box, four cylinders and a sphere on the adaptive run's arm, the
        // same but the base's box on the fixed run's ghost.
        let solids = if name == "primitives" { 11 } else { 0 };
        assert!(
            stdout.contains(&format!(", {solids} solids of the description")),
            "{name}: {stdout}"
        );
        let m = verify(&out, "manifest.json").unwrap();
        let files: Vec<&str> = m.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(
            files
                .iter()
                .filter(|f| f.starts_with("replay_t") && f.ends_with(".png"))
                .count(),
            2,
            "{name}: {files:?}"
        );
    }
    fs::remove_dir_all(&dir).ok();
}
