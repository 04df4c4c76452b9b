//! Fuzz harnesses for every parser of handeye (see docs/checks.md, "Fuzzing"). The targets in
//! `fuzz_targets/` call these functions; `crates/handeye/tests/fuzz_corpus.rs` replays the corpus
//! through the same functions in a normal `cargo test`.

pub mod checks;
pub mod structured;
