//! Shards merged are the unsharded table byte for byte, and a directory that is not the complete
//! set of one sweep is refused with each problem named.

use hri_sweep::{MergeError, Shard, ShardProblem, ShardSet, SweepError, SweepInput, SweepSpec};
use std::fs;
use std::path::{Path, PathBuf};

/// A small sweep: 2 grid values × 5 draws of 0.3 s, one invalid grid point (‖e1(0)‖ > κ_e).
fn small(seed: u64) -> SweepSpec {
    SweepInput {
        t_final_s: Some(0.3),
        grid: vec!["initial.x_m=[1.1, 0.6],[0.6, 0.5]".into()],
        vary: vec![
            "inner.kappa_e_m=0.8:0.95".into(),
            "outer.mode.eta=0.1:0.9".into(),
        ],
        n: Some(5),
        seed,
        ..SweepInput::default()
    }
    .build()
    .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hri-sweep-shards-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

fn table(spec: &SweepSpec) -> Vec<u8> {
    let mut out = Vec::new();
    spec.write(None, &mut out, &|| {}).unwrap();
    out
}

/// Write every shard of `count` into `dir`, as `sweep.shard-I-of-N.csv`.
fn write_shards(spec: &SweepSpec, dir: &Path, count: u64) {
    for i in 0..count {
        let s = Shard::new(i, count).unwrap();
        let mut out = Vec::new();
        let summary = spec.write(Some(s), &mut out, &|| {}).unwrap();
        assert_eq!(summary.rows, s.rows(spec.len()));
        fs::write(dir.join(s.file_name("sweep", "csv")), out).unwrap();
    }
}

fn merged(dir: &Path) -> Result<Vec<u8>, MergeError> {
    let set = ShardSet::scan(dir)?;
    let mut out = Vec::new();
    set.write(&mut out)?;
    Ok(out)
}

fn problems(dir: &Path) -> Vec<ShardProblem> {
    match ShardSet::scan(dir) {
        Err(MergeError::Problems { problems }) => problems,
        other => panic!("expected problems, got {other:?}"),
    }
}

#[test]
fn shards_merged_are_the_unsharded_table_byte_for_byte() {
    let spec = small(3);
    let whole = table(&spec);
    let text = String::from_utf8(whole.clone()).unwrap();
    assert_eq!(text.lines().count(), 11, "{text}");
    // The invalid grid point is five rows with the reason, the other five completed.
    assert_eq!(text.matches(",true,").count(), 5, "{text}");
    assert_eq!(text.matches(",false,").count(), 5, "{text}");
    // 13 shards of 10 variants: the last three are empty and still part of the set.
    for count in [1, 3, 7, 13] {
        let dir = scratch(&format!("n{count}"));
        write_shards(&spec, &dir, count);
        let set = ShardSet::scan(&dir).unwrap();
        assert_eq!(
            (set.shards(), set.variants(), set.sweep(), set.stem()),
            (count, 10, spec.hash(), "sweep")
        );
        assert_eq!(merged(&dir).unwrap(), whole, "{count} shards");
        fs::remove_dir_all(&dir).ok();
    }
}

#[test]
fn a_variant_depends_on_its_index_and_the_seed_alone() {
    let spec = small(3);
    let longer = SweepInput {
        n: Some(500_000),
        ..spec.input().clone()
    }
    .build()
    .unwrap();
    assert_eq!(longer.len(), 1_000_000);
    assert_ne!(longer.hash(), spec.hash());
    // The draws of variant k are the same whatever the number of draws (within the first grid
    // point) and whichever variants were built before.
    for k in [4, 2, 0] {
        assert_eq!(spec.variant(k).unwrap(), longer.variant(k).unwrap());
    }
    let last = longer.variant(999_999).unwrap();
    assert_eq!(last.config.name, "variant-999999");
    assert_eq!(last.values[0], longer.dims()[0].clone().grid_value(1));
    assert!(matches!(
        longer.variant(1_000_000),
        Err(SweepError::NoSuchVariant { k: 1_000_000, .. })
    ));
    // Another seed, other draws; the same seed, the same hash.
    assert_ne!(small(4).variant(0).unwrap(), spec.variant(0).unwrap());
    assert_ne!(small(4).hash(), spec.hash());
    assert_eq!(small(3).hash(), spec.hash());
}

trait GridValue {
    fn grid_value(self, i: usize) -> hri_scenarios::toml::Value;
}

impl GridValue for hri_sweep::Dim {
    fn grid_value(self, i: usize) -> hri_scenarios::toml::Value {
        match self {
            hri_sweep::Dim::Grid { values, .. } => values[i].clone(),
            d => panic!("not a grid: {d:?}"),
        }
    }
}

#[test]
fn a_gap_a_duplicate_and_a_foreign_shard_are_refused_by_name() {
    let spec = small(3);
    let dir = scratch("refused");
    write_shards(&spec, &dir, 3);
    // A gap: the rerun hint names it.
    fs::rename(
        dir.join("sweep.shard-1-of-3.csv"),
        dir.join("kept-aside.csv.bak"),
    )
    .unwrap();
    let p = problems(&dir);
    assert_eq!(
        p,
        [ShardProblem::Missing {
            shards: vec![1],
            count: 3
        }]
    );
    let e = ShardSet::scan(&dir).unwrap_err().to_string();
    assert!(
        e.contains("1 of 3 shards missing: 1") && e.contains("--array=1"),
        "{e}"
    );
    fs::rename(
        dir.join("kept-aside.csv.bak"),
        dir.join("sweep.shard-1-of-3.csv"),
    )
    .unwrap();
    assert!(merged(&dir).is_ok());
    // A duplicate: the same shard under another stem.
    fs::copy(
        dir.join("sweep.shard-2-of-3.csv"),
        dir.join("again.shard-2-of-3.csv"),
    )
    .unwrap();
    assert_eq!(
        problems(&dir),
        [ShardProblem::Duplicate {
            shard: Shard::new(2, 3).unwrap(),
            first: dir.join("again.shard-2-of-3.csv"),
            second: dir.join("sweep.shard-2-of-3.csv"),
        }]
    );
    fs::remove_file(dir.join("again.shard-2-of-3.csv")).unwrap();
    // A shard of another sweep (another seed), and one of another shard count.
    let other = small(4);
    let mut out = Vec::new();
    other
        .write(Some(Shard::new(0, 3).unwrap()), &mut out, &|| {})
        .unwrap();
    fs::write(dir.join("other.shard-0-of-3.csv"), out).unwrap();
    let mut out = Vec::new();
    spec.write(Some(Shard::new(0, 4).unwrap()), &mut out, &|| {})
        .unwrap();
    fs::write(dir.join("sweep.shard-0-of-4.csv"), out).unwrap();
    let p = problems(&dir);
    assert_eq!(p.len(), 2, "{p:?}");
    assert!(p.contains(&ShardProblem::Foreign {
        path: dir.join("other.shard-0-of-3.csv"),
        sweep: other.hash().into(),
        expected: spec.hash().into(),
    }));
    assert!(p.contains(&ShardProblem::OtherCount {
        path: dir.join("sweep.shard-0-of-4.csv"),
        shard: Shard::new(0, 4).unwrap(),
        expected: 3,
    }));
    let e = ShardSet::scan(&dir).unwrap_err().to_string();
    assert!(
        e.contains("other.shard-0-of-3.csv") && e.contains("another sweep"),
        "{e}"
    );
    fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_shard_cut_short_is_named_wherever_it_was_cut() {
    let spec = small(3);
    let dir = scratch("cut");
    write_shards(&spec, &dir, 2);
    let path = dir.join("sweep.shard-1-of-2.csv");
    let whole = fs::read(&path).unwrap();
    let text = String::from_utf8(whole.clone()).unwrap();
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    assert_eq!(lines.len(), 2 + 5 + 1);
    // After two rows (at a row's end), in the middle of the third, and just before the closing
    // line.
    let at = |n: usize| lines[..n].concat().len();
    for (cut, rows) in [(at(4), 2), (at(4) + 10, 2), (at(7), 5)] {
        fs::write(&path, &whole[..cut]).unwrap();
        assert_eq!(
            problems(&dir),
            [ShardProblem::CutShort {
                path: path.clone(),
                shard: Shard::new(1, 2).unwrap(),
                rows,
                expected: 5,
            }],
            "cut at byte {cut}"
        );
    }
    let e = ShardSet::scan(&dir).unwrap_err().to_string();
    assert!(
        e.contains("sweep.shard-1-of-2.csv") && e.contains("cut short"),
        "{e}"
    );
    // Cut within its first line: not a shard file at all, named so.
    fs::write(&path, &whole[..20]).unwrap();
    assert!(matches!(
        &problems(&dir)[..],
        [ShardProblem::Malformed { path: p, .. }, ShardProblem::Missing { shards, .. }]
            if p == &path && shards == &[1]
    ));
    // A row edited out of order.
    let swapped = text.replacen("\n3,", "\n5,", 1);
    fs::write(&path, swapped).unwrap();
    let e = ShardSet::scan(&dir).unwrap_err().to_string();
    assert!(e.contains("expected the row of variant 3"), "{e}");
    fs::write(&path, &whole).unwrap();
    assert_eq!(merged(&dir).unwrap(), table(&spec));
    fs::remove_dir_all(&dir).ok();
    let empty = scratch("empty");
    assert!(matches!(
        ShardSet::scan(&empty),
        Err(MergeError::NoShards { .. })
    ));
}

#[test]
fn a_slurm_array_task_gives_its_shard() {
    let env = |vars: &'static [(&'static str, &'static str)]| {
        move |name: &str| {
            vars.iter()
                .find(|(n, _)| *n == name)
                .map(|(_, v)| v.to_string())
        }
    };
    let shard = |vars| Shard::from_slurm(env(vars));
    assert_eq!(shard(&[]).unwrap(), None);
    assert_eq!(
        shard(&[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "7")
        ])
        .unwrap(),
        Some(Shard::new(4, 7).unwrap())
    );
    // --array=1-7
    assert_eq!(
        shard(&[
            ("SLURM_ARRAY_TASK_ID", "7"),
            ("SLURM_ARRAY_TASK_COUNT", "7"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
        ])
        .unwrap(),
        Some(Shard::new(6, 7).unwrap())
    );
    // --array=0-12:2
    assert_eq!(
        shard(&[
            ("SLURM_ARRAY_TASK_ID", "12"),
            ("SLURM_ARRAY_TASK_COUNT", "7"),
            ("SLURM_ARRAY_TASK_MIN", "0"),
            ("SLURM_ARRAY_TASK_STEP", "2"),
        ])
        .unwrap(),
        Some(Shard::new(6, 7).unwrap())
    );
    for (vars, name) in [
        (
            &[
                ("SLURM_ARRAY_TASK_ID", "x"),
                ("SLURM_ARRAY_TASK_COUNT", "7"),
            ][..],
            "SLURM_ARRAY_TASK_ID=x",
        ),
        (
            &[
                ("SLURM_ARRAY_TASK_ID", "9"),
                ("SLURM_ARRAY_TASK_COUNT", "3"),
            ][..],
            "SLURM_ARRAY_TASK_ID=9",
        ),
        (
            &[
                ("SLURM_ARRAY_TASK_ID", "3"),
                ("SLURM_ARRAY_TASK_COUNT", "7"),
                ("SLURM_ARRAY_TASK_STEP", "2"),
            ][..],
            "SLURM_ARRAY_TASK_ID=3",
        ),
        // Half a job array is refused, not run as the whole sweep in every task.
        (
            &[("SLURM_ARRAY_TASK_ID", "3")][..],
            "SLURM_ARRAY_TASK_ID=3 is set but SLURM_ARRAY_TASK_COUNT is not",
        ),
        (
            &[
                ("SLURM_ARRAY_TASK_COUNT", "8"),
                ("SLURM_ARRAY_TASK_MIN", "0"),
            ][..],
            "SLURM_ARRAY_TASK_COUNT=8 is set but SLURM_ARRAY_TASK_ID is not",
        ),
        // A step of 0 is not taken as 1.
        (
            &[
                ("SLURM_ARRAY_TASK_ID", "0"),
                ("SLURM_ARRAY_TASK_COUNT", "4"),
                ("SLURM_ARRAY_TASK_STEP", "0"),
            ][..],
            "SLURM_ARRAY_TASK_STEP=0",
        ),
    ] {
        let leaked: &'static [(&'static str, &'static str)] = vars;
        let e = shard(leaked).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
    assert_eq!(Shard::parse("2/5").unwrap().to_string(), "2/5");
    assert_eq!(
        Shard::new(3, 12).unwrap().file_name("s", "csv"),
        "s.shard-03-of-12.csv"
    );
    for bad in ["5/5", "1", "a/3", "0/0", "-1/3"] {
        assert!(
            matches!(Shard::parse(bad), Err(SweepError::Shard { .. })),
            "{bad}"
        );
    }
}

#[test]
fn the_least_cost_is_that_of_a_completed_variant() {
    let spec = small(3);
    let mut out = Vec::new();
    let summary = spec.write(None, &mut out, &|| {}).unwrap();
    let text = String::from_utf8(out).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = |name| header.iter().position(|c| *c == name).unwrap();
    let costs: Vec<(u64, f64, bool)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[col("cost_c_n2s")].parse().unwrap(),
                f[col("completed")] == "true",
            )
        })
        .collect();
    let best = costs
        .iter()
        .filter(|c| c.2)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert_eq!(summary.least_cost, Some((best.1, best.0)));
    assert_eq!(
        (summary.completed, summary.invalid, summary.stopped),
        (5, 5, 0)
    );
    assert!(summary.first_error.unwrap().contains("kappa_e_m"));
}

/// The lines of a shard file, and the file with `edit` applied to its lines (the closing line
/// kept as written).
fn edited(path: &Path, edit: impl FnOnce(&mut Vec<String>)) {
    let text = fs::read_to_string(path).unwrap();
    let mut lines: Vec<String> = text.split_inclusive('\n').map(String::from).collect();
    edit(&mut lines);
    fs::write(path, lines.concat()).unwrap();
}

fn changed(dir: &Path) -> String {
    match &problems(dir)[..] {
        [ShardProblem::Changed { problem, .. }] => problem.clone(),
        other => panic!("expected one changed shard, got {other:?}"),
    }
}

#[test]
fn a_shard_changed_after_it_was_written_is_named() {
    let spec = small(3);
    let dir = scratch("changed");
    write_shards(&spec, &dir, 2);
    let path = dir.join("sweep.shard-1-of-2.csv");
    let whole = fs::read(&path).unwrap();
    // Rows 1, 3, 5, 7, 9 on lines 3 to 7, the closing line on 8.
    // The last row lost, the closing line kept: rows removed, not "no closing line".
    edited(&path, |l| {
        l.remove(6);
    });
    let p = changed(&dir);
    assert!(p.contains("4 rows, its closing line recorded 5"), "{p}");
    let e = ShardSet::scan(&dir).unwrap_err().to_string();
    assert!(
        e.contains("changed after it was written") && !e.contains("no closing line"),
        "{e}"
    );
    // A row in the middle lost: the gap is named.
    fs::write(&path, &whole).unwrap();
    edited(&path, |l| {
        l.remove(3);
    });
    let p = changed(&dir);
    assert!(p.contains("holds variant 5 where variant 3 belongs"), "{p}");
    // Two rows lost, and the closing line's count edited to match: the gap still shows.
    fs::write(&path, &whole).unwrap();
    edited(&path, |l| {
        l.remove(4);
        l.remove(4);
        let last = l.len() - 1;
        l[last] = l[last].replace("rows=5", "rows=3");
    });
    let p = changed(&dir);
    assert!(p.contains("where variant 5 belongs"), "{p}");
    // A figure edited in a row: the digest of the closing line no longer matches.
    fs::write(&path, &whole).unwrap();
    edited(&path, |l| {
        let i = l[4].rfind(",true,").or(l[4].rfind(",false,")).unwrap();
        let (a, b) = l[4].split_at(i + 1);
        // The next cell after `completed`, a number, given another first digit.
        let mut cells: Vec<String> = b.split(',').map(String::from).collect();
        cells[1] = format!("9{}", cells[1]);
        l[4] = format!("{a}{}", cells.join(","));
    });
    let p = changed(&dir);
    assert!(p.contains("a row was edited"), "{p}");
    // Restored, it merges again.
    fs::write(&path, &whole).unwrap();
    assert_eq!(merged(&dir).unwrap(), table(&spec));
    fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_shard_is_held_against_its_manifest_when_one_is_beside_it() {
    let spec = small(3);
    let dir = scratch("manifest");
    for i in 0..2 {
        let s = Shard::new(i, 2).unwrap();
        let path = dir.join(s.file_name("sweep", "csv"));
        let (outputs, name) = hri_output::RunOutputs::single(&path).unwrap();
        outputs
            .write(&name, |w| spec.write(Some(s), w, &|| {}).map(|_| ()))
            .unwrap();
        outputs.finish("test", "0").unwrap();
    }
    assert_eq!(merged(&dir).unwrap(), table(&spec));
    // Edited with its closing line's digest made to match (by a tool that rewrote the file):
    // the manifest, written when the shard was, still holds the file's own SHA-256.
    let path = dir.join("sweep.shard-0-of-2.csv");
    let text = fs::read_to_string(&path).unwrap();
    let body_end = text.rfind("# end ").unwrap();
    let body = text[..body_end].replacen(",variant-00002,", ",variant-0000X,", 1);
    assert_ne!(body, text[..body_end]);
    let digest = hri_output::sha256_hex(body.as_bytes());
    let closing = text[body_end..]
        .split("sha256=")
        .next()
        .unwrap()
        .to_string();
    fs::write(&path, format!("{body}{closing}sha256={digest}\n")).unwrap();
    match &problems(&dir)[..] {
        [
            ShardProblem::Unverified {
                path: p, problem, ..
            },
        ] => {
            assert_eq!(p, &path);
            assert!(problem.contains("SHA-256"), "{problem}");
        }
        other => panic!("{other:?}"),
    }
    let e = ShardSet::scan(&dir).unwrap_err().to_string();
    assert!(e.contains("does not match its manifest"), "{e}");
    fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_value_that_is_not_a_number_is_not_drawn_and_errors_are_said_once() {
    let input = |vary: &str| SweepInput {
        vary: vec![vary.into()],
        n: Some(2),
        ..SweepInput::default()
    };
    for (vary, what) in [
        ("inner.law=0.8:2", "a choice"),
        ("outer.mode.kind=0:1", "a choice"),
        ("inner.network.inputs=0:1", "a list of names"),
    ] {
        let e = input(vary).build().unwrap_err();
        assert!(
            matches!(&e, SweepError::NotDrawable { what: w, .. } if w.starts_with(what)),
            "{vary}: {e:?}"
        );
        assert!(
            e.to_string().contains("cannot be drawn from a range"),
            "{e}"
        );
    }
    // The scenario's reason is the source's, not repeated by the sweep's own text.
    let e = SweepInput {
        set: vec!["inner.k1=true".into()],
        ..input("inner.kappa_e_m=0.8:0.9")
    }
    .build()
    .unwrap_err();
    let whole = hri_config::chain(&e);
    assert_eq!(whole.matches("invalid type").count(), 1, "{whole}");
    assert!(whole.starts_with("--set: `inner.k1` = true"), "{whole}");
}
