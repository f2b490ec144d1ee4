//! Every input kept in `regressions/<target>/` (inputs the fuzzer found, copied there by
//! `cargo xtask fuzz`, and hand-made ones at the edges), and the seeds the targets start from,
//! through the fuzz targets' properties: on stable, in `cargo test`.

use std::path::Path;

fn replay(dir: &Path, property: fn(&[u8])) -> usize {
    let mut n = 0;
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    for f in files {
        let data = std::fs::read(&f).unwrap();
        let caught = std::panic::catch_unwind(|| property(&data));
        assert!(
            caught.is_ok(),
            "{} fails its target's property",
            f.display()
        );
        n += 1;
    }
    n
}

fn here(rel: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

#[test]
fn scenario_toml_regressions_and_seeds() {
    assert!(replay(&here("regressions/scenario_toml"), hri_fuzz::scenario_toml) >= 1);
    assert!(replay(&here("../hri-scenarios/scenarios"), hri_fuzz::scenario_toml) >= 2);
}

#[test]
fn cascade_step_regressions() {
    assert!(replay(&here("regressions/cascade_step"), hri_fuzz::cascade_step) >= 1);
}

#[test]
fn urdf_regressions_and_seeds() {
    assert!(replay(&here("regressions/urdf"), hri_fuzz::urdf) >= 2);
    assert!(replay(&here("../hri-urdf/robots/panda"), hri_fuzz::urdf) >= 1);
    assert!(replay(&here("../hri-urdf/robots/ur5"), hri_fuzz::urdf) >= 1);
}
