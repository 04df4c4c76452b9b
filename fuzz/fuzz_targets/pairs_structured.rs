#![no_main]
//! Valid-looking files with hostile values: see `handeye_fuzz::structured::pairs_structured`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| handeye_fuzz::structured::pairs_structured(data));
