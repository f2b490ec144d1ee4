//! The workspace's criterion benchmarks (`benches/`), one target per crate or concern; run them
//! with `cargo xtask bench` (or `cargo bench -p hri-benches --bench NAME`). The figures are in
//! docs/benchmarks.md. This library is empty.
