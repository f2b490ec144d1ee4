//! `cargo xtask bench --against-pinocchio`: the chain's algorithms beside Pinocchio's C++ on the
//! Panda, the UR5 and the UR5's first three joints, in one run. Builds `crates/hri-benches/pinocchio/bench.cpp` against the `pin` wheel's
//! headers (once, into `target/pinocchio-bench`), builds the project's
//! `examples/chain_timing.rs`, runs the two in turn for a number of rounds, both pinned to one
//! processor (the same distribution of random states, min ns per call), and prints each algorithm's ratio. Without
//! `pin` it says how to install it and stops, successfully.

use anyhow::{Context, Result, bail};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The algorithms both sides time, in their order.
const ALGORITHMS: [&str; 4] = ["rnea", "crba", "aba", "jacobian6"];

/// What each side's Pinocchio counterpart is called in the table.
fn pinocchio_name(algorithm: &str) -> &'static str {
    match algorithm {
        "rnea" => "rnea",
        "crba" => "crba",
        "aba" => "aba",
        _ => "computeJointJacobians + getFrameJacobian (LOCAL_WORLD_ALIGNED)",
    }
}

/// `name min median` lines, the least `min` of each name.
fn parse(text: &str, into: &mut BTreeMap<String, f64>) {
    for line in text.lines() {
        let mut w = line.split_whitespace();
        if let (Some(name), Some(min)) = (w.next(), w.next().and_then(|m| m.parse::<f64>().ok()))
            && ALGORITHMS.contains(&name)
        {
            let e = into.entry(name.to_string()).or_insert(f64::INFINITY);
            *e = e.min(min);
        }
    }
}

fn output(cmd: &mut Command, what: &str) -> Result<String> {
    let out = cmd.output().with_context(|| format!("running {what}"))?;
    if !out.status.success() {
        bail!(
            "{what} failed ({}): {}{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The Python with Pinocchio's wheel, or `None` (with what to do said).
fn python_with_pin() -> Option<String> {
    let py = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    let ok = Command::new(&py)
        .args(["-c", "import pinocchio, cmeel"])
        .output()
        .is_ok_and(|o| o.status.success());
    if ok {
        Some(py)
    } else {
        println!(
            "Pinocchio is not installed for `{py}`: `{py} -m pip install pin cmeel-eigen==3.4.1` \
             (or set PYTHON to a Python that has it), then rerun `cargo xtask bench \
             --against-pinocchio`. Nothing was measured."
        );
        None
    }
}

/// Build Pinocchio's side into `out` unless it is there and newer than its sources.
fn build_pinocchio(root: &Path, py: &str, out: &Path) -> Result<PathBuf> {
    let src = root.join("crates/hri-benches/pinocchio");
    let bench = out.join("bench");
    let newest_source = ["bench.cpp", "build.sh", "export_model.py"]
        .iter()
        .filter_map(|f| {
            std::fs::metadata(src.join(f))
                .and_then(|m| m.modified())
                .ok()
        })
        .max();
    let built = std::fs::metadata(&bench).and_then(|m| m.modified()).ok();
    if built.is_some() && built >= newest_source {
        return Ok(bench);
    }
    println!("building Pinocchio's side (header-only, -O3 -march=native; a few minutes) ...");
    output(
        Command::new("bash")
            .arg(src.join("build.sh"))
            .env("PYTHON", py)
            .env("URDF", root.join("crates/hri-urdf/robots/panda/panda.urdf"))
            .env("TIP", "panda_hand_tcp")
            .env("FRAME", "panda_hand_tcp")
            .env("OUT", out),
        "crates/hri-benches/pinocchio/build.sh",
    )?;
    Ok(bench)
}

/// The arms compared: the name in the table, `chain_timing`'s name, the URDF (under
/// `crates/hri-urdf/robots`), the tip link (the joints from the root to it kept, the others
/// locked at 0 on both sides) and the tool frame whose Jacobian is timed.
const ARMS: [(&str, &str, &str, &str); 3] = [
    (
        "Panda (7 joints, to panda_hand_tcp)",
        "panda",
        "panda/panda.urdf",
        "panda_hand_tcp",
    ),
    (
        "UR5 (6 joints, to tool0)",
        "ur5",
        "ur5/ur5_robot.urdf",
        "tool0",
    ),
    (
        "the UR5's first three joints (to forearm_link)",
        "ur5-3",
        "ur5/ur5_robot.urdf",
        "forearm_link",
    ),
];

/// Each arm's model as Pinocchio loads it, `out/model-<arm>.txt` (the Panda's is build.sh's).
fn export_models(root: &Path, py: &str, out: &Path) -> Result<Vec<PathBuf>> {
    let script = root.join("crates/hri-benches/pinocchio/export_model.py");
    ARMS.iter()
        .map(|(_, arm, urdf, tip)| {
            let model = out.join(format!("model-{arm}.txt"));
            let urdf = root.join("crates/hri-urdf/robots").join(urdf);
            output(
                Command::new(py)
                    .arg(&script)
                    .arg(&urdf)
                    // The tip, and the tool frame whose Jacobian is timed: the same link.
                    .args([tip, tip])
                    .arg(&model),
                "export_model.py",
            )?;
            Ok(model)
        })
        .collect()
}

/// A command for `program` pinned with `taskset` to one processor, the same for both sides (a
/// machine's cores need not be equally loaded, and a ratio of runs on two of them would measure
/// that too); unpinned, with a note, where `taskset` is missing or refuses.
fn pinned(program: &Path, pin: bool) -> Command {
    if pin {
        let mut c = Command::new("taskset");
        c.args(["-c", PINNED_CPU]).arg(program);
        c
    } else {
        Command::new(program)
    }
}

/// The processor both sides run on.
const PINNED_CPU: &str = "0";

/// Whether `taskset -c PINNED_CPU` runs a program here.
fn can_pin() -> bool {
    let ok = Command::new("taskset")
        .args(["-c", PINNED_CPU, "true"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        println!("taskset is not available: both sides run unpinned");
    }
    ok
}

/// Run the comparison on every arm: `states` random states, `runs` runs each, `rounds` rounds
/// of both sides in turn.
pub fn run(states: usize, runs: usize, rounds: usize) -> Result<()> {
    let Some(py) = python_with_pin() else {
        return Ok(());
    };
    let root = std::env::current_dir()?;
    let out = root.join("target/pinocchio-bench");
    let bench = build_pinocchio(&root, &py, &out)?;
    let models = export_models(&root, &py, &out)?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    output(
        Command::new(&cargo).args([
            "build",
            "--release",
            "-p",
            "hri-benches",
            "--example",
            "chain_timing",
        ]),
        "cargo build --example chain_timing",
    )?;
    let ours = root.join("target/release/examples/chain_timing");
    let (n, r) = (states.to_string(), runs.to_string());
    let pin_cpu = can_pin();
    for ((title, arm, ..), model) in ARMS.iter().zip(&models) {
        let (mut pin, mut us) = (BTreeMap::new(), BTreeMap::new());
        for round in 1..=rounds {
            println!("{title}: round {round} of {rounds} ({states} states, {runs} runs each side)");
            let theirs = pinned(&bench, pin_cpu)
                .arg(model)
                .args([&n, &r])
                .output_of("Pinocchio's bench")?;
            parse(&theirs, &mut pin);
            let mine = pinned(&ours, pin_cpu)
                .args([n.as_str(), r.as_str(), arm])
                .output_of("chain_timing")?;
            parse(&mine, &mut us);
        }
        table(title, rounds, &pin, &us)?;
    }
    Ok(())
}

/// [`output`] as a method.
trait OutputOf {
    fn output_of(&mut self, what: &str) -> Result<String>;
}

impl OutputOf for Command {
    fn output_of(&mut self, what: &str) -> Result<String> {
        output(self, what)
    }
}

/// One arm's table: each algorithm's min ns per call on both sides and their ratio.
fn table(
    title: &str,
    rounds: usize,
    pin: &BTreeMap<String, f64>,
    us: &BTreeMap<String, f64>,
) -> Result<()> {
    println!(
        "\n{title}, min ns per call over {rounds} rounds, {}:",
        chrono_free_date()
    );
    println!("| algorithm | Pinocchio 4.1 (native) | this project | ratio |");
    println!("|---|---|---|---|");
    for a in ALGORITHMS {
        match (pin.get(a).copied(), us.get(a).copied()) {
            (Some(p), Some(o)) => println!(
                "| {a} (Pinocchio: {}) | {p:.0} | {o:.0} | {:.2}× |",
                pinocchio_name(a),
                p / o
            ),
            _ => bail!("no figure of `{a}` from one of the sides"),
        }
    }
    println!();
    Ok(())
}

/// Today's date (UTC) from the system clock, for the table's heading.
fn chrono_free_date() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let days = (secs / 86_400) as i64;
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}
