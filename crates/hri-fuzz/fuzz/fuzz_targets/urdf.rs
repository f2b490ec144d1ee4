#![no_main]
//! See `hri_fuzz::urdf`.
libfuzzer_sys::fuzz_target!(|data: &[u8]| hri_fuzz::urdf(data));
