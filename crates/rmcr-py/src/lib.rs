//! The `rmcr` Python module's native part (`rmcr._rmcr`): thin conversions between the
//! library's types and Python/numpy. The library stays free of Python; every physical
//! computation is the library's, reached through one module ([`api`]). The Python package
//! (`python/rmcr/`) re-exports these names and adds the parts written in Python
//! (exceptions, `sweep`'s grid and executor plumbing).

mod api;
mod equilibrium;
mod errors;
mod field;
mod follower;
mod robot;
mod simulation;
mod sweep;

use pyo3::prelude::*;

/// The native module.
#[pymodule]
fn _rmcr(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<robot::Robot>()?;
    m.add_class::<field::Sources>()?;
    m.add_class::<equilibrium::Equilibrium>()?;
    m.add_class::<simulation::Scenario>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<follower::Follower>()?;
    m.add_class::<follower::FollowerState>()?;
    m.add_function(wrap_pyfunction!(field::field, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrium::solve, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrium::_rust_solve_seconds, m)?)?;
    m.add_function(wrap_pyfunction!(simulation::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_check, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_evaluate, m)?)?;
    Ok(())
}
