//! The project's invariants, checked by `cargo test`: the dependency rules of
//! docs/architecture.md (read from `cargo metadata` and `cargo tree`), no `unwrap()`/`expect()`
//! in library code without a comment saying why it cannot fail, and the paper's values written
//! once in code and once in the scenario files, equal.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(root());
    c
}

/// The host's target triple, from `rustc -vV`.
fn host_triple() -> String {
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let out = Command::new(rustc).arg("-vV").output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    text.lines()
        .find_map(|l| l.strip_prefix("host: "))
        .unwrap_or_else(|| panic!("no host in `rustc -vV`:\n{text}"))
        .to_string()
}

/// Every workspace package's workspace dependencies of the normal kind (no dev, no build),
/// transitively, on this host (so that no other platform's crates need downloading: the test
/// runs offline).
fn normal_closure() -> BTreeMap<String, BTreeSet<String>> {
    let host = host_triple();
    let out = cargo()
        .args(["metadata", "--format-version", "1", "--offline"])
        .args(["--filter-platform", &host])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let members: BTreeSet<String> = v["workspace_members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m.as_str().unwrap().to_string())
        .collect();
    let name_of: BTreeMap<String, String> = v["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["id"].as_str().unwrap().to_string(),
                p["name"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    // Direct normal dependencies, between any packages.
    let mut direct: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for node in v["resolve"]["nodes"].as_array().unwrap() {
        let id = node["id"].as_str().unwrap().to_string();
        let deps = node["deps"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|d| {
                d["dep_kinds"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|k| k["kind"].is_null())
            })
            .map(|d| d["pkg"].as_str().unwrap().to_string())
            .collect();
        direct.insert(id, deps);
    }
    members
        .iter()
        .map(|m| {
            let mut seen = BTreeSet::new();
            let mut stack = direct[m].clone();
            while let Some(d) = stack.pop() {
                if seen.insert(d.clone()) {
                    stack.extend(direct[&d].iter().cloned());
                }
            }
            let names = seen.iter().map(|d| name_of[d].clone()).collect();
            (name_of[m].clone(), names)
        })
        .collect()
}

#[test]
fn the_dependency_rules_hold() {
    let deps = normal_closure();
    let forbid = |krate: &str, banned: &[&str], why: &str| {
        let have = deps
            .get(krate)
            .unwrap_or_else(|| panic!("no package {krate}"));
        for b in banned {
            assert!(!have.contains(*b), "{krate} depends on {b}: {why}");
        }
    };
    for c in [
        "hri-rbf",
        "hri-blf",
        "hri-impedance",
        "hri-cascade",
        "hri-human",
        "hri-sim",
        "hri-output",
    ] {
        forbid(
            c,
            &["hri-manipulator", "hri-urdf"],
            "the controllers and the tools do not know the robot",
        );
    }
    forbid(
        "hri-sim",
        &[
            "hri-rbf",
            "hri-blf",
            "hri-impedance",
            "hri-cascade",
            "hri-human",
        ],
        "the simulator knows nothing of robots or controllers",
    );
    forbid(
        "hri-cascade",
        &[
            "hri-sim",
            "hri-loop",
            "hri-scenarios",
            "hri-human",
            "hri-output",
        ],
        "the cascade is the controller alone",
    );
    forbid(
        "hri-arm",
        &["hri-scenarios"],
        "a study builds on the closed loop of any study (hri-loop), not on another study",
    );
    forbid(
        "hri-loop",
        &["hri-scenarios", "hri-arm"],
        "the closed loop of any study knows no study",
    );
    for c in ["hri-loop", "hri-scenarios", "hri-sweep"] {
        forbid(
            c,
            &["hri-urdf", "urdf-rs", "hri-arm"],
            "the generic loop, the planar study and the sweeps need no URDF parser (hri-arm loads the bundled arms)",
        );
    }
    // The tools and the plant stand alone: no workspace crate but the shared validation
    // vocabulary, which depends on none.
    let workspace: Vec<&String> = deps.keys().collect();
    let alone: [(&str, &[&str]); 9] = [
        ("hri-config", &[]),
        ("hri-replay", &[]),
        ("hri-so3", &["hri-config"]),
        ("hri-control", &["hri-config"]),
        ("hri-output", &[]),
        ("hri-sim", &[]),
        ("hri-rbf", &["hri-config"]),
        ("hri-manipulator", &["hri-config", "hri-so3"]),
        ("hri-urdf", &["hri-manipulator", "hri-config", "hri-so3"]),
    ];
    for (c, allowed) in alone {
        let inside: Vec<&&String> = workspace
            .iter()
            .filter(|w| deps[c].contains(w.as_str()) && !allowed.contains(&w.as_str()))
            .collect();
        assert!(
            inside.is_empty(),
            "{c} depends on {inside:?}: it stands alone"
        );
    }
    // Rules that must hold under the crate's own features (`cargo metadata` unifies them over
    // the workspace): a robot's control loop compiles no offline fit, files or threads.
    let out = cargo()
        .args([
            "tree",
            "-p",
            "hri-cascade",
            "-e",
            "normal,features",
            "--prefix",
            "none",
            "--offline",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let tree = String::from_utf8_lossy(&out.stdout);
    assert!(
        !tree.contains("hri-rbf feature \"fit\""),
        "hri-cascade enables hri-rbf's offline fit:\n{tree}"
    );
    for banned in ["toml ", "csv ", "rayon ", "plotters "] {
        assert!(
            !tree.lines().any(|l| l.starts_with(banned)),
            "hri-cascade pulls in {banned}:\n{tree}"
        );
    }
}

/// The library sources (not tests, benches or examples) of every crate.
fn library_sources() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs")
                && p.file_name().is_some_and(|n| n != "tests.rs")
            {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    for e in std::fs::read_dir(root().join("crates")).unwrap() {
        let src = e.unwrap().path().join("src");
        if src.is_dir() {
            walk(&src, &mut out);
        }
    }
    out.sort();
    out
}

#[test]
fn library_code_unwraps_only_where_a_comment_says_it_cannot_fail() {
    let mut bad = Vec::new();
    let files = library_sources();
    assert!(files.len() > 20, "found {} sources", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let code = line.trim_start();
            // A test module ends the library part of a file (the project keeps them last).
            if code.starts_with("#[cfg(test)]") {
                break;
            }
            if code.starts_with("//") || !(code.contains(".unwrap()") || code.contains(".expect("))
            {
                continue;
            }
            let said = lines[i.saturating_sub(3)..=i]
                .iter()
                .any(|l| l.contains("//") && l.to_lowercase().contains("cannot fail"));
            if !said {
                bad.push(format!("{}:{}: {}", f.display(), i + 1, code));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "unwrap/expect without a `// ... cannot fail ...` comment:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_paper_values_in_code_equal_the_scenario_files() {
    use hri_scenarios::{HumanConfig, paper_adaptive_config, paper_fixed_config};
    let (a, f) = (paper_adaptive_config(), paper_fixed_config());
    assert_eq!(a.inner, hri_blf::InnerLoopConfig::paper());
    assert_eq!(f.inner, hri_blf::InnerLoopConfig::paper());
    assert_eq!(a.outer, hri_impedance::ImpedanceConfig::paper_adaptive());
    assert_eq!(f.outer, hri_impedance::ImpedanceConfig::paper_fixed());
    assert_eq!(a.robot.arm, hri_manipulator::TwoLinkConfig::paper());
    assert_eq!(f.robot.arm, hri_manipulator::TwoLinkConfig::paper());
    for c in [&a, &f] {
        let HumanConfig::Paper { gains, .. } = c.human else {
            panic!("{}: the paper's human", c.name)
        };
        assert_eq!(gains, hri_human::PaperGains::paper());
    }
    // The two cases differ in their outer loop only (and their names and descriptions).
    let mut g = f.clone();
    g.name = a.name.clone();
    g.description = a.description.clone();
    g.outer = a.outer.clone();
    assert_eq!(g, a);
}

/// `cargo tree`'s features of every package, `name → {features}`, skipping names present in
/// several versions (the lines of features carry no version).
fn tree_features(args: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
    let out = cargo()
        .arg("tree")
        .args(args)
        .args(["-e", "features", "--prefix", "none", "--offline"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let mut versions: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut features: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for line in text.lines() {
        let line = line.trim_end_matches(" (*)");
        let mut words = line.split(' ');
        let (Some(name), Some(second)) = (words.next(), words.next()) else {
            continue;
        };
        if second == "feature" {
            let f = line.split('"').nth(1).unwrap_or("").to_string();
            if !line.ends_with("(command-line)") {
                features.entry(name.to_string()).or_default().insert(f);
            }
        } else if second.starts_with('v') {
            versions
                .entry(name.to_string())
                .or_default()
                .insert(second.to_string());
            features.entry(name.to_string()).or_default();
        }
    }
    features.retain(|name, _| versions.get(name).is_some_and(|v| v.len() == 1));
    features
}

#[test]
fn the_main_job_and_the_tests_build_every_shared_dependency_once() {
    // `cargo xtask reproduce` builds xtask alone, `cargo test --workspace` everything with the
    // dev-dependencies, in the same profile: a shared crate with other features in the second
    // build is compiled twice, with everything above it (docs/architecture.md).
    let main = tree_features(&["-p", "xtask"]);
    let all = tree_features(&["--workspace", "-e", "all"]);
    let differ: Vec<String> = main
        .iter()
        .filter(|(name, _)| !name.starts_with("hri-") && name.as_str() != "xtask")
        .filter_map(|(name, f)| {
            let g = all.get(name)?;
            (f != g).then(|| format!("{name}: main job {f:?}, tests {g:?}"))
        })
        .collect();
    assert!(
        differ.is_empty(),
        "features differ between the two builds (add the tests' features to xtask/Cargo.toml's build-sharing list):\n{}",
        differ.join("\n")
    );
}

/// The names a source refers to as `crate::name` (alone or in `crate::{a, b::c}`), outside
/// comments and before its test module.
fn crate_paths(text: &str) -> Vec<String> {
    let code: String = text
        .lines()
        .take_while(|l| !l.trim_start().starts_with("#[cfg(test)]"))
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n");
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for part in group[..end].split(',') {
                let name = ident(part.trim());
                if !name.is_empty() {
                    out.push(name);
                }
            }
        } else {
            out.push(ident(rest));
        }
    }
    out
}

/// The modules of a crate's `src` (one per file beside `lib.rs`) and the modules each one
/// uses, items re-exported by `lib.rs` (`pub use module::{Item, ...}`) counted as their module.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let modules: BTreeSet<String> = std::fs::read_dir(src)
        .unwrap()
        .filter_map(|e| {
            let p = e.unwrap().path();
            let stem = p.file_stem()?.to_str()?.to_string();
            (p.extension().is_some_and(|x| x == "rs")
                && !["lib", "main", "tests"].contains(&stem.as_str()))
            .then_some(stem)
        })
        .collect();
    let mut owner = BTreeMap::new();
    if let Ok(root) = std::fs::read_to_string(src.join("lib.rs")) {
        for line in root.split("pub use ").skip(1) {
            let Some((module, items)) = line.split_once("::") else {
                continue;
            };
            if !modules.contains(module.trim()) {
                continue;
            }
            let items = items.split(';').next().unwrap_or("");
            for item in items
                .trim_matches(|c| c == '{' || c == '}' || char::is_whitespace(c))
                .split(',')
            {
                let item = item.trim().trim_end_matches('}').trim();
                if !item.is_empty() {
                    owner.insert(item.to_string(), module.trim().to_string());
                }
            }
        }
    }
    let mut graph = BTreeMap::new();
    for m in &modules {
        let text = std::fs::read_to_string(src.join(format!("{m}.rs"))).unwrap();
        let deps: BTreeSet<String> = crate_paths(&text)
            .into_iter()
            .filter_map(|n| {
                if modules.contains(&n) {
                    Some(n)
                } else {
                    owner.get(&n).cloned()
                }
            })
            .filter(|d| d != m)
            .collect();
        graph.insert(m.clone(), deps);
    }
    graph
}

/// A cycle through `start`, if any (depth-first).
fn cycle_from(graph: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    fn go(g: &BTreeMap<String, BTreeSet<String>>, start: &str, path: &mut Vec<String>) -> bool {
        let last = path.last().unwrap().clone();
        for next in g.get(&last).into_iter().flatten() {
            if next == start {
                return true;
            }
            if !path.contains(next) {
                path.push(next.clone());
                if go(g, start, path) {
                    return true;
                }
                path.pop();
            }
        }
        false
    }
    let mut path = vec![start.to_string()];
    go(graph, start, &mut path).then_some(path)
}

#[test]
fn no_module_imports_one_that_imports_it() {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    dirs.push(root().join("xtask/src"));
    dirs.sort();
    let mut cycles = Vec::new();
    for src in &dirs {
        let g = module_graph(src);
        for m in g.keys() {
            if let Some(c) = cycle_from(&g, m) {
                cycles.push(format!("{}: {} → {m}", src.display(), c.join(" → ")));
            }
        }
    }
    // The check sees a cycle when there is one.
    let planted: BTreeMap<String, BTreeSet<String>> = [
        ("a".to_string(), BTreeSet::from(["b".to_string()])),
        ("b".to_string(), BTreeSet::from(["a".to_string()])),
    ]
    .into();
    assert!(cycle_from(&planted, "a").is_some());
    assert!(
        crate_paths("use crate::{a::X, b};\n// crate::c\nlet x = crate::d::Y;") == ["a", "b", "d"]
    );
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

/// The robot's redundancy is the robot's: the closed loop (`hri-loop`) simulates any
/// `Manipulator` and names no posture task or operational-space map, which live with the
/// manipulator (`hri_manipulator::RedundantArm`); a study configures them.
#[test]
fn the_closed_loop_knows_no_posture_task() {
    let src = root().join("crates/hri-loop/src");
    let mut bad = Vec::new();
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        for (i, line) in text.lines().enumerate() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            for word in [
                "PostureTask",
                "PostureConfig",
                "OperationalSpace",
                "RedundantArm",
            ] {
                if code.contains(word) {
                    bad.push(format!("{}:{}: {code}", p.display(), i + 1));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "the loop names the redundancy:\n{}",
        bad.join("\n")
    );
}

/// The code map of docs/architecture.md names every workspace member (and the Python package),
/// each as a bullet of its own: a newcomer finds every crate there.
#[test]
fn the_code_map_names_every_workspace_member() {
    let doc = std::fs::read_to_string(root().join("docs/architecture.md")).unwrap();
    let map = doc
        .split("## Code map")
        .nth(1)
        .and_then(|rest| rest.split("\n## ").next())
        .expect("docs/architecture.md has a `## Code map` section");
    let mut members: Vec<String> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.join("Cargo.toml").exists())
        .map(|p| {
            let manifest = std::fs::read_to_string(p.join("Cargo.toml")).unwrap();
            let table: toml::Table = toml::from_str(&manifest).unwrap();
            table["package"]["name"].as_str().unwrap().to_string()
        })
        .collect();
    members.extend(["xtask".to_string(), "hri-tests".to_string()]);
    assert!(members.len() > 15, "{members:?}");
    let missing: Vec<&String> = members
        .iter()
        .filter(|m| !map.contains(&format!("- **`{m}`**")))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/architecture.md's code map has no bullet for {missing:?}"
    );
}

/// The Python package and the C ABI reach the library through its one boundary: `hri-api` is
/// the only workspace crate among their dependencies (their tests may hold them against the
/// library's crates), and no front end decides which study a file is itself.
#[test]
fn the_front_ends_depend_on_the_boundary_alone() {
    let workspace: Vec<String> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    for front in ["crates/hri-py", "crates/hri-c"] {
        let manifest = std::fs::read_to_string(root().join(front).join("Cargo.toml")).unwrap();
        let table: toml::Table = toml::from_str(&manifest).unwrap();
        let deps: Vec<&String> = table["dependencies"].as_table().unwrap().keys().collect();
        let inside: Vec<&&String> = deps
            .iter()
            .filter(|d| workspace.contains(d) && d.as_str() != "hri-api")
            .collect();
        assert!(
            inside.is_empty(),
            "{front} depends on {inside:?}: only hri-api"
        );
        assert!(deps.iter().any(|d| d.as_str() == "hri-api"), "{front}");
    }
    for dir in ["xtask/src", "crates/hri-py/src", "crates/hri-c/src"] {
        for f in std::fs::read_dir(root().join(dir)).unwrap() {
            let p = f.unwrap().path();
            let text = std::fs::read_to_string(&p).unwrap();
            assert!(
                !text.contains("is_arm_scenario"),
                "{} decides which study a file is: use hri_api::StudyKind",
                p.display()
            );
        }
    }
}
