#![no_main]
//! Raw bytes through every parser of its kind: see `handeye_fuzz::checks::camera`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| handeye_fuzz::checks::camera(data));
