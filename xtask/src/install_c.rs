//! `cargo xtask install-c --prefix P`: the C library installed as a C or C++ stack expects one
//! (**beyond the paper**). Builds `crates/hri-c` in release and puts under `P`:
//!
//! ```text
//! include/hri.h
//! lib/libhri.a                          the static library (link also -lm -lpthread -ldl)
//! lib/libhri.so.X.Y.Z                   the shared library, SONAME libhri.so.0.Y (0.x) / .X
//! lib/libhri.so.0.Y -> libhri.so.X.Y.Z  the SONAME's link; lib/libhri.so -> it, for -lhri
//! lib/pkgconfig/hri.pc                  pkg-config --cflags --libs hri (--static: the extra libs)
//! lib/cmake/hri/hriConfig.cmake         find_package(hri): hri::hri (shared), hri::hri_static
//! lib/cmake/hri/hriConfigVersion.cmake  the version check of find_package(hri 0.1)
//! ```
//!
//! The files are written under the prefix's own paths (no temporary, no manifest: an install
//! tree is the user's, and a second install overwrites it in place).

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};
use std::process::Command;

/// The library's version: the crate's (`HRI_VERSION` in the header is the same number).
fn version() -> Result<(u32, u32, u32)> {
    let text = std::fs::read_to_string("crates/hri-c/Cargo.toml")
        .context("reading crates/hri-c/Cargo.toml (run from the repository's root)")?;
    let v = text
        .lines()
        .find_map(|l| l.strip_prefix("version = \""))
        .and_then(|l| l.strip_suffix('"'))
        .context("no version in crates/hri-c/Cargo.toml")?;
    let parts: Vec<u32> = v.split('.').map(str::parse).collect::<Result<_, _>>()?;
    match parts[..] {
        [a, b, c] => Ok((a, b, c)),
        _ => bail!("version {v} of crates/hri-c is not MAJOR.MINOR.PATCH"),
    }
}

/// The SONAME `build.rs` gives the shared library.
fn soname((major, minor, _): (u32, u32, u32)) -> String {
    if major == 0 {
        format!("libhri.so.0.{minor}")
    } else {
        format!("libhri.so.{major}")
    }
}

/// Build the release library and install it under `prefix`.
pub fn run(prefix: &Path) -> Result<()> {
    let status = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .args([
            "build",
            "--release",
            "--manifest-path",
            "crates/hri-c/Cargo.toml",
        ])
        .status()
        .context("running cargo build for crates/hri-c")?;
    if !status.success() {
        bail!("cargo build --release --manifest-path crates/hri-c/Cargo.toml failed");
    }
    let v = version()?;
    let full = format!("libhri.so.{}.{}.{}", v.0, v.1, v.2);
    let prefix = std::path::absolute(prefix)?;
    let (include, lib) = (prefix.join("include"), prefix.join("lib"));
    for d in [
        &include,
        &lib.join("pkgconfig"),
        &lib.join("cmake").join("hri"),
    ] {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    let built = Path::new("crates/hri-c/target/release");
    copy(
        Path::new("crates/hri-c/include/hri.h"),
        &include.join("hri.h"),
    )?;
    copy(&built.join("libhri.a"), &lib.join("libhri.a"))?;
    copy(&built.join("libhri.so"), &lib.join(&full))?;
    link(&full, &lib.join(soname(v)))?;
    link(&soname(v), &lib.join("libhri.so"))?;
    let version = format!("{}.{}.{}", v.0, v.1, v.2);
    write(
        &lib.join("pkgconfig/hri.pc"),
        &pkg_config(&prefix, &version),
    )?;
    write(
        &lib.join("cmake/hri/hriConfig.cmake"),
        &cmake_config(&full, &soname(v)),
    )?;
    write(
        &lib.join("cmake/hri/hriConfigVersion.cmake"),
        &cmake_version(&version, v.0, v.1),
    )?;
    println!(
        "installed hri {version} into {} (include/hri.h, lib/libhri.a, lib/{full} with SONAME {}, \
         lib/pkgconfig/hri.pc, lib/cmake/hri)",
        prefix.display(),
        soname(v)
    );
    Ok(())
}

fn copy(from: &Path, to: &PathBuf) -> Result<()> {
    std::fs::copy(from, to)
        .map(|_| ())
        .with_context(|| format!("copying {} to {}", from.display(), to.display()))
}

/// A relative symbolic link `at -> target` (replacing what is there).
fn link(target: &str, at: &Path) -> Result<()> {
    if at.symlink_metadata().is_ok() {
        std::fs::remove_file(at).with_context(|| format!("replacing {}", at.display()))?;
    }
    std::os::unix::fs::symlink(target, at)
        .with_context(|| format!("linking {} -> {target}", at.display()))
}

fn write(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

/// `hri.pc`: the shared library by default, the static one's system libraries as private.
fn pkg_config(prefix: &Path, version: &str) -> String {
    format!(
        "prefix={}\nincludedir=${{prefix}}/include\nlibdir=${{prefix}}/lib\n\n\
         Name: hri\nDescription: Neuro-adaptive impedance control for pHRI: the supervised \
         cascade and an arm's model (C ABI)\nVersion: {version}\n\
         Cflags: -I${{includedir}}\nLibs: -L${{libdir}} -lhri\nLibs.private: -lm -lpthread -ldl\n",
        prefix.display()
    )
}

/// `hriConfig.cmake`: imported targets found relative to the file, so the prefix can move.
fn cmake_config(shared: &str, soname: &str) -> String {
    format!(
        r#"# find_package(hri): the C ABI of hri-impedance (`cargo xtask install-c`).
#   hri::hri         the shared library
#   hri::hri_static  the static library, with the system libraries it needs
get_filename_component(_hri_prefix "${{CMAKE_CURRENT_LIST_DIR}}/../../.." ABSOLUTE)
if(NOT TARGET hri::hri)
  add_library(hri::hri SHARED IMPORTED)
  set_target_properties(hri::hri PROPERTIES
    IMPORTED_LOCATION "${{_hri_prefix}}/lib/{shared}"
    IMPORTED_SONAME "{soname}"
    INTERFACE_INCLUDE_DIRECTORIES "${{_hri_prefix}}/include")
endif()
if(NOT TARGET hri::hri_static)
  add_library(hri::hri_static STATIC IMPORTED)
  set_target_properties(hri::hri_static PROPERTIES
    IMPORTED_LOCATION "${{_hri_prefix}}/lib/libhri.a"
    INTERFACE_INCLUDE_DIRECTORIES "${{_hri_prefix}}/include"
    INTERFACE_LINK_LIBRARIES "m;pthread;dl")
endif()
unset(_hri_prefix)
"#
    )
}

/// `hriConfigVersion.cmake`: compatible within the same minor version before 1.0, within the
/// same major version after (as the SONAME).
fn cmake_version(version: &str, major: u32, minor: u32) -> String {
    let same = if major == 0 {
        format!("PACKAGE_FIND_VERSION_MAJOR EQUAL 0 AND PACKAGE_FIND_VERSION_MINOR EQUAL {minor}")
    } else {
        format!("PACKAGE_FIND_VERSION_MAJOR EQUAL {major}")
    };
    format!(
        r#"set(PACKAGE_VERSION "{version}")
if(PACKAGE_FIND_VERSION VERSION_GREATER PACKAGE_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
elseif({same})
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
  if(PACKAGE_FIND_VERSION STREQUAL PACKAGE_VERSION)
    set(PACKAGE_VERSION_EXACT TRUE)
  endif()
else()
  set(PACKAGE_VERSION_COMPATIBLE FALSE)
endif()
"#
    )
}
