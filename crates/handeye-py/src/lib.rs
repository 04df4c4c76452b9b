//! The Python package `handeye` (module `handeye._handeye`): the library's functions and
//! results as Python objects, and OpenCV-compatible hand-eye functions. Every function parses
//! its arguments, makes one library call and converts the library's result (docs/python.md).

mod arrays;
mod chain;
mod compat;
mod errors;
mod measure;
#[macro_use]
mod results;
mod transform;
mod workflows;

use pyo3::prelude::*;

#[pymodule]
fn _handeye(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add("DegenerateError", py.get_type::<errors::DegenerateError>())?;
    m.add("InconsistentError", py.get_type::<errors::InconsistentError>())?;
    compat::add_constants(m)?;
    m.add_function(wrap_pyfunction!(compat::calibrate_hand_eye, m)?)?;
    m.add_function(wrap_pyfunction!(compat::calibrate_robot_world_hand_eye, m)?)?;
    m.add_function(wrap_pyfunction!(workflows::solve_axxb, m)?)?;
    m.add_function(wrap_pyfunction!(workflows::solve_axyb, m)?)?;
    m.add_function(wrap_pyfunction!(workflows::run, m)?)?;
    m.add_function(wrap_pyfunction!(workflows::report, m)?)?;
    m.add_function(wrap_pyfunction!(workflows::detect, m)?)?;
    m.add_function(wrap_pyfunction!(workflows::calibrate_camera, m)?)?;
    m.add_function(wrap_pyfunction!(chain::static_chain, m)?)?;
    m.add_function(wrap_pyfunction!(chain::average, m)?)?;
    m.add_function(wrap_pyfunction!(measure::fit, m)?)?;
    m.add_function(wrap_pyfunction!(measure::block_frame, m)?)?;
    m.add_function(wrap_pyfunction!(measure::flange_frame, m)?)?;
    m.add_function(wrap_pyfunction!(measure::register, m)?)?;
    m.add_function(wrap_pyfunction!(measure::board_frame, m)?)?;
    m.add_class::<transform::Transform>()?;
    m.add_class::<results::Fit>()?;
    m.add_class::<results::BlockFrame>()?;
    m.add_class::<results::FlangeFrame>()?;
    m.add_class::<results::Registration>()?;
    m.add_class::<results::StaticChain>()?;
    m.add_class::<results::Average>()?;
    m.add_class::<results::HandEyeResult>()?;
    m.add_class::<results::RunResult>()?;
    m.add_class::<results::CameraCalibration>()?;
    m.add_class::<workflows::Detection>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
