//! The pipeline's stages, one module each: a function from the project and the earlier stages'
//! results to its own result (see [`crate::project::run`] for the sequence).

pub mod board;
pub mod common;
pub mod configurations;
pub mod consistency;
pub mod detect;
pub mod flange;
pub mod intrinsics;
pub mod labelling;
pub mod mean;
pub mod verification;
pub mod world;
