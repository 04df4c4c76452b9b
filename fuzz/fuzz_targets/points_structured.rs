#![no_main]
//! Valid-looking files with hostile values: see `handeye_fuzz::structured::points_structured`.

libfuzzer_sys::fuzz_target!(|data: &[u8]| handeye_fuzz::structured::points_structured(data));
