#![no_main]
//! See `hri_fuzz::scenario_toml`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| hri_fuzz::scenario_toml(data));
