#![no_main]
//! Raw bytes through every parser of its kind: see `handeye_fuzz::checks::corner_file`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| handeye_fuzz::checks::corner_file(data));
