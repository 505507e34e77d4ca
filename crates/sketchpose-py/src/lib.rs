//! PyO3 bindings for sketchpose-core: thin, typed, errors mapped to exceptions.
//! Exposed to Python as `sketchpose._native` and re-exported by `sketchpose`.

mod bench;
mod errors;
mod numerics;
mod panics;
mod plausibility;
mod skeleton;
mod solve;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    panics::install_hook();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("PRIOR_J_PER_NAT", sketchpose_core::PRIOR_J_PER_NAT)?;
    m.add("MARK_MARGIN", sketchpose_core::MARK_MARGIN)?;
    m.add("MAX_IMAGE_SIDE_PX", sketchpose_core::MAX_IMAGE_SIDE_PX)?;
    m.add_class::<skeleton::PySkeleton>()?;
    m.add_function(wrap_pyfunction!(solve::solve, m)?)?;
    m.add_function(wrap_pyfunction!(solve::solve_frames, m)?)?;
    m.add_function(wrap_pyfunction!(bench::solve_chain, m)?)?;
    m.add_function(wrap_pyfunction!(bench::project_limits, m)?)?;
    m.add_function(wrap_pyfunction!(plausibility::plausibility, m)?)?;
    m.add_function(wrap_pyfunction!(numerics::limit_admits, m)?)?;
    m.add_function(wrap_pyfunction!(numerics::rotation_between, m)?)?;
    m.add_function(wrap_pyfunction!(numerics::forward_kinematics, m)?)?;
    Ok(())
}
