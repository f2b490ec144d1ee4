//! The shared library's SONAME on Linux: `libhri.so.MAJOR` from 1.0 on, `libhri.so.0.MINOR`
//! before (where a minor version may change the ABI), so that a program linked against one
//! version does not load an incompatible one. `cargo xtask install-c` installs the library
//! under its full version with the SONAME's link beside it.

fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let major = std::env::var("CARGO_PKG_VERSION_MAJOR").unwrap_or_default();
    let minor = std::env::var("CARGO_PKG_VERSION_MINOR").unwrap_or_default();
    if os == "linux" {
        let soname = if major == "0" {
            format!("libhri.so.0.{minor}")
        } else {
            format!("libhri.so.{major}")
        };
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,{soname}");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
