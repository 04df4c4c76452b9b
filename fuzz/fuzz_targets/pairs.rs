#![no_main]
//! Raw bytes through every parser of its kind: see `handeye_fuzz::checks::pairs`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| handeye_fuzz::checks::pairs(data));
