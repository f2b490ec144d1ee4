#![no_main]
//! See `hri_fuzz::cascade_step`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| hri_fuzz::cascade_step(data));
