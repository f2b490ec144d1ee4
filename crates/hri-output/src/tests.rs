use super::*;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A fresh directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("hri-output-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

/// The names in `dir`, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_failed_write_leaves_the_old_file_and_no_temporary() {
    let d = scratch("failed-write");
    let p = d.join("table.csv");
    let r = write_atomic(&p, |w| w.write_all(b"old\n")).unwrap();
    assert_eq!(r.bytes, 4);
    assert_eq!(r.name, "table.csv");
    let e = write_atomic(&p, |w| {
        w.write_all(b"half of the new")?;
        Err(io::Error::other("the content writer failed"))
    })
    .unwrap_err();
    assert!(matches!(e, OutputError::Io { op: "writing", .. }), "{e}");
    assert_eq!(fs::read_to_string(&p).unwrap(), "old\n");
    assert_eq!(listing(&d), ["table.csv"]);
}

#[test]
fn the_checksum_is_the_sha256_of_the_bytes_written() {
    let d = scratch("checksum");
    let r = write_atomic(&d.join("abc.txt"), |w| w.write_all(b"abc")).unwrap();
    // FIPS 180-2, appendix B.1.
    assert_eq!(
        r.sha256,
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    );
    let v = write_atomic_via(&d.join("abc.bin"), |tmp| fs::write(tmp, b"abc")).unwrap();
    assert_eq!((v.bytes, v.sha256), (r.bytes, r.sha256));
}

#[test]
fn a_directory_under_an_output_name_is_refused_before_the_work() {
    let d = scratch("not-a-file");
    fs::create_dir_all(d.join("fig.png")).unwrap();
    let e = RunOutputs::begin(&d, "manifest.json", &["a.csv", "fig.png"]).unwrap_err();
    assert!(
        matches!(&e, OutputError::NotAFile { path } if path.ends_with("fig.png")),
        "{e}"
    );
    let e = write_atomic(&d.join("fig.png"), |w| w.write_all(b"x")).unwrap_err();
    assert!(matches!(e, OutputError::NotAFile { .. }), "{e}");
}

#[test]
fn names_must_be_plain_and_given_once() {
    let d = scratch("names");
    for bad in ["", ".", "..", "../x.csv", "a/b.csv", ".hidden", "a\\b"] {
        let e = RunOutputs::begin(&d, "manifest.json", &[bad]).unwrap_err();
        assert!(matches!(e, OutputError::BadName { .. }), "{bad:?}: {e}");
    }
    let e = RunOutputs::begin(&d, "manifest.json", &["a.csv", "b.csv", "A.CSV"]).unwrap_err();
    assert!(
        matches!(&e, OutputError::Duplicate { name, first } if name == "A.CSV" && first == "a.csv"),
        "{e}"
    );
    let e = RunOutputs::begin(&d, "manifest.json", &["manifest.json"]).unwrap_err();
    assert!(matches!(e, OutputError::Duplicate { .. }), "{e}");
    let out = RunOutputs::begin(&d, "manifest.json", &["a.csv"]).unwrap();
    out.write("a.csv", |w| w.write_all(b"1")).unwrap();
    let e = out.write("a.csv", |w| w.write_all(b"2")).unwrap_err();
    assert!(matches!(e, OutputError::Duplicate { .. }), "{e}");
    let e = out
        .write("manifest.json", |w| w.write_all(b"{}"))
        .unwrap_err();
    assert!(matches!(e, OutputError::Duplicate { .. }), "{e}");
    assert_eq!(fs::read_to_string(d.join("a.csv")).unwrap(), "1");
}

#[test]
fn a_second_run_into_the_same_outputs_is_refused_until_the_first_ends() {
    let d = scratch("lock");
    let first = RunOutputs::begin(&d, "manifest.json", &["a.csv"]).unwrap();
    let e = RunOutputs::begin(&d, "manifest.json", &["a.csv"]).unwrap_err();
    assert!(
        matches!(&e, OutputError::InUse { lock, .. } if lock.ends_with(".manifest.json.lock")),
        "{e}"
    );
    assert!(e.to_string().contains("another run"), "{e}");
    // Another manifest in the same directory is another set of outputs.
    let other = RunOutputs::begin(&d, "sweep.manifest.json", &["sweep.csv"]).unwrap();
    drop(other);
    drop(first);
    RunOutputs::begin(&d, "manifest.json", &["a.csv"]).unwrap();
}

#[test]
fn the_manifest_is_written_last_and_lists_every_file() {
    let d = scratch("manifest");
    let out = RunOutputs::begin(&d, "manifest.json", &["a.csv", "b.png"]).unwrap();
    out.write("a.csv", |w| w.write_all(b"t,x\n0,1\n")).unwrap();
    // No manifest while the run is going.
    assert!(matches!(
        verify(&d, "manifest.json"),
        Err(OutputError::NoManifest { .. })
    ));
    out.write_via("b.png", |tmp| {
        assert_eq!(tmp.extension().unwrap(), "png");
        fs::write(tmp, b"not really a png")
    })
    .unwrap();
    let path = out.finish("test", "9.9.9").unwrap();
    assert_eq!(path, d.join("manifest.json"));
    let m = verify(&d, "manifest.json").unwrap();
    assert_eq!((m.tool.as_str(), m.version.as_str()), ("test", "9.9.9"));
    assert_eq!(
        m.files.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(),
        ["a.csv", "b.png"]
    );
    assert_eq!(m.files[0].bytes, 8);
    assert!(m.started_unix_s <= m.finished_unix_s && m.started_unix_s > 1.0e9);
    assert_eq!(
        listing(&d),
        [".manifest.json.lock", "a.csv", "b.png", "manifest.json"]
    );

    // A changed file is found, by size and by content.
    fs::write(d.join("a.csv"), b"t,x\n0,2\n").unwrap();
    let e = verify(&d, "manifest.json").unwrap_err();
    assert!(
        matches!(
            e,
            OutputError::Changed {
                what: "SHA-256",
                ..
            }
        ),
        "{e}"
    );
    fs::write(d.join("a.csv"), b"t,x\n").unwrap();
    let e = verify(&d, "manifest.json").unwrap_err();
    assert!(
        matches!(e, OutputError::Changed { what: "size", .. }),
        "{e}"
    );

    // The next run removes the old manifest first: until it finishes, the directory holds no
    // finished run, and the earlier files are recognisably not of it.
    let out = RunOutputs::begin(&d, "manifest.json", &["a.csv"]).unwrap();
    assert!(!d.join("manifest.json").exists());
    out.write("a.csv", |w| w.write_all(b"new")).unwrap();
    out.finish("test", "9.9.9").unwrap();
    let m = verify(&d, "manifest.json").unwrap();
    assert_eq!(m.files.len(), 1);
    assert!(
        d.join("b.png").exists(),
        "an earlier run's file is kept, and not listed"
    );
}

#[test]
fn a_single_file_output_has_its_own_manifest() {
    let d = scratch("single");
    let (out, name) = RunOutputs::single(&d.join("sweep.csv")).unwrap();
    assert_eq!(name, "sweep.csv");
    out.write(&name, |w| w.write_all(b"index\n")).unwrap();
    out.finish("test", "1").unwrap();
    verify(&d, "sweep.manifest.json").unwrap();
}

#[test]
fn a_stale_file_under_another_name_is_removed() {
    let d = scratch("stale");
    fs::write(d.join("run.incomplete.csv"), b"partial").unwrap();
    let out = RunOutputs::begin(&d, "manifest.json", &["run.csv"]).unwrap();
    out.remove_stale("run.incomplete.csv").unwrap();
    out.remove_stale("never-there.csv").unwrap();
    assert!(!d.join("run.incomplete.csv").exists());
}

/// The environment variable that makes [`child_writes_until_killed`] do its work.
const CHILD_DIR: &str = "HRI_OUTPUT_TEST_CHILD_DIR";

/// Not a test on its own: the child process of
/// [`a_killed_writer_leaves_the_old_file_the_lock_free_and_its_temporary_cleaned`]. It takes the
/// outputs' lock, writes `table.csv` whole once, then starts writing it again and never ends.
#[test]
#[ignore = "the child process of a test; does nothing unless started by it"]
fn child_writes_until_killed() {
    let Some(dir) = std::env::var_os(CHILD_DIR) else {
        return;
    };
    let dir = PathBuf::from(dir);
    let out = RunOutputs::begin(&dir, "manifest.json", &["table.csv"]).unwrap();
    out.write("table.csv", |w| w.write_all(b"complete\n"))
        .unwrap();
    write_atomic(&dir.join("table.csv"), |w| {
        loop {
            w.write_all(b"0123456789,0123456789,0123456789\n")?;
            w.flush()?;
            std::thread::sleep(Duration::from_millis(1));
        }
    })
    .unwrap();
}

#[test]
fn a_killed_writer_leaves_the_old_file_the_lock_free_and_its_temporary_cleaned() {
    let d = scratch("killed");
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "tests::child_writes_until_killed",
            "--ignored",
            "--nocapture",
        ])
        .env(CHILD_DIR, &d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the child is in the middle of its second write: a temporary with content.
    let start = Instant::now();
    let temp = loop {
        let found = listing(&d)
            .into_iter()
            .find(|n| n.starts_with(".table.csv.tmp-"));
        if let Some(t) = found.filter(|t| fs::metadata(d.join(t)).is_ok_and(|m| m.len() > 100)) {
            break t;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the child ended ({status}) before it was killed");
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the child never started its second write"
        );
        std::thread::sleep(Duration::from_millis(2));
    };
    // While it lives, its outputs are locked.
    let e = RunOutputs::begin(&d, "manifest.json", &["table.csv"]).unwrap_err();
    assert!(matches!(e, OutputError::InUse { .. }), "{e}");
    child.kill().unwrap();
    child.wait().unwrap();
    // The final name holds the whole first version; the partial one is only a temporary.
    assert_eq!(
        fs::read_to_string(d.join("table.csv")).unwrap(),
        "complete\n"
    );
    assert!(d.join(&temp).exists());
    assert!(
        !d.join("manifest.json").exists(),
        "the killed run never finished"
    );
    // The OS released the lock with the process; the next run cleans the temporary up.
    let next = RunOutputs::begin(&d, "manifest.json", &["table.csv"]).unwrap();
    assert!(!d.join(&temp).exists());
    drop(next);
    assert_eq!(listing(&d), [".manifest.json.lock", "table.csv"]);
}

/// A manifest made by hand, not by a run: `files` as given.
fn hand_made(dir: &Path, files: &[(&str, &[u8])]) {
    let records: Vec<FileRecord> = files
        .iter()
        .map(|(name, content)| FileRecord {
            name: (*name).into(),
            bytes: content.len() as u64,
            sha256: sha256_hex(content),
        })
        .collect();
    let m = Manifest {
        tool: "hand".into(),
        version: "0".into(),
        command: vec![],
        started_unix_s: 0.0,
        finished_unix_s: 0.0,
        files: records,
        incomplete: vec![],
        inputs: vec![],
    };
    fs::write(
        dir.join("manifest.json"),
        serde_json::to_string(&m).unwrap(),
    )
    .unwrap();
}

#[test]
fn verify_takes_only_plain_names_inside_the_directory_and_at_least_one() {
    let root = scratch("verify-entries");
    let d = root.join("run");
    fs::create_dir_all(&d).unwrap();
    fs::write(root.join("elsewhere.csv"), b"x\n").unwrap();
    let outside = root.join("elsewhere.csv");
    let outside = outside.to_str().unwrap();
    for bad in ["../elsewhere.csv", outside, "sub/../../elsewhere.csv", "."] {
        hand_made(&d, &[(bad, b"x\n")]);
        let e = verify(&d, "manifest.json").unwrap_err();
        assert!(
            matches!(&e, OutputError::BadEntry { name, .. } if name == bad),
            "{bad}: {e}"
        );
    }
    // The same file twice, and the manifest listing itself.
    fs::write(d.join("a.csv"), b"a\n").unwrap();
    hand_made(&d, &[("a.csv", b"a\n"), ("a.csv", b"a\n")]);
    assert!(matches!(
        verify(&d, "manifest.json"),
        Err(OutputError::BadEntry { .. })
    ));
    hand_made(&d, &[]);
    let e = verify(&d, "manifest.json").unwrap_err();
    assert!(matches!(e, OutputError::EmptyManifest { .. }), "{e}");
    assert!(e.to_string().contains("lists no files"), "{e}");
    hand_made(&d, &[("a.csv", b"a\n")]);
    assert_eq!(verify(&d, "manifest.json").unwrap().files.len(), 1);
    // A directory that is not there is said to be missing, not unfinished.
    let e = verify(&root.join("nosuch"), "manifest.json").unwrap_err();
    assert!(matches!(e, OutputError::NoDirectory { .. }), "{e}");
    assert!(e.to_string().contains("no such directory"), "{e}");
    // A file where the directory should be is not a directory either.
    let e = verify(&d.join("a.csv"), "manifest.json").unwrap_err();
    assert!(matches!(e, OutputError::NoDirectory { .. }), "{e}");
    // A manifest name that is a path is refused too.
    assert!(matches!(
        verify(&d, "../manifest.json"),
        Err(OutputError::BadName { .. })
    ));
}

#[test]
fn an_output_that_is_an_input_is_refused_before_anything_is_touched() {
    let d = scratch("inputs");
    let input = d.join("shard.csv");
    fs::write(&input, b"rows\n").unwrap();
    fs::write(d.join("shard.manifest.json"), b"{}").unwrap();
    // By the same path, by another spelling of it, and through the manifest's name.
    let other_spelling = d.join(".").join("shard.csv");
    for (out, inputs) in [
        (input.clone(), vec![input.as_path()]),
        (other_spelling.clone(), vec![input.as_path()]),
        (input.clone(), vec![other_spelling.as_path()]),
        (
            d.join("shard.csv"),
            vec![d.join("shard.manifest.json").as_path()],
        ),
    ] {
        let e = RunOutputs::single_reading(&out, &inputs).unwrap_err();
        assert!(matches!(e, OutputError::OverwritesInput { .. }), "{e}");
        assert!(e.to_string().contains("one of this run's inputs"), "{e}");
    }
    // Nothing was touched: the input's manifest is still there.
    assert_eq!(fs::read(&input).unwrap(), b"rows\n");
    assert!(d.join("shard.manifest.json").exists());
    // Another file beside the inputs is fine.
    let (out, _) = RunOutputs::single_reading(&d.join("table.csv"), &[input.as_path()]).unwrap();
    drop(out);
    let e = RunOutputs::begin_reading(&d, "manifest.json", &["shard.csv"], &[input.as_path()])
        .unwrap_err();
    assert!(matches!(e, OutputError::OverwritesInput { .. }), "{e}");
}

/// The files a run read are recorded with their digests; `verify` names one changed since,
/// passes one that is unchanged, and does not check one that is gone (results moved away).
#[test]
fn the_inputs_are_recorded_and_verify_names_one_changed_since() {
    let d = scratch("input-records");
    let input = d.join("scenario.toml");
    fs::write(&input, b"name = \"a\"\n").unwrap();
    let out = d.join("out");
    let run = |dir: &Path| {
        let o = RunOutputs::begin_reading(
            dir,
            "manifest.json",
            &["t.csv"],
            &[input.as_path(), d.as_path()],
        )
        .unwrap();
        o.write("t.csv", |w| w.write_all(b"t\n")).unwrap();
        o.finish("test", "0").unwrap();
    };
    run(&out);
    let m = verify(&out, "manifest.json").unwrap();
    // The directory among the inputs is not recorded; the file is, with its digest.
    assert_eq!(m.inputs.len(), 1);
    assert_eq!(m.inputs[0].sha256, sha256_hex(b"name = \"a\"\n"));
    fs::write(&input, b"name = \"b\"\n").unwrap();
    let e = verify(&out, "manifest.json").unwrap_err();
    assert!(matches!(e, OutputError::InputChanged { .. }), "{e}");
    assert!(
        e.to_string().contains("scenario.toml") && e.to_string().contains("changed after the run"),
        "{e}"
    );
    fs::remove_file(&input).unwrap();
    assert!(verify(&out, "manifest.json").is_ok());
}

#[test]
fn a_run_marked_incomplete_says_so_in_its_manifest() {
    let d = scratch("incomplete");
    let out = RunOutputs::begin(&d, "manifest.json", &["t.csv"]).unwrap();
    out.write("t.csv", |w| w.write_all(b"t\n0\n")).unwrap();
    out.mark_incomplete("run `x` stopped at t = 0.5 s");
    out.finish("test", "0").unwrap();
    let m = verify(&d, "manifest.json").unwrap();
    assert_eq!(m.incomplete, ["run `x` stopped at t = 0.5 s"]);
    // A complete run's manifest has no such entry, and an older manifest without the field
    // still reads.
    let out = RunOutputs::begin(&d, "manifest.json", &["t.csv"]).unwrap();
    out.write("t.csv", |w| w.write_all(b"t\n0\n")).unwrap();
    out.finish("test", "0").unwrap();
    let text = fs::read_to_string(d.join("manifest.json")).unwrap();
    assert!(!text.contains("incomplete"), "{text}");
    assert!(verify(&d, "manifest.json").unwrap().incomplete.is_empty());
}
