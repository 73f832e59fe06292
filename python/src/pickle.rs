//! The pickled state of a trajectory or a simulation: a format version, its plan (YAML text
//! and name) and the library's value, in postcard's binary encoding (every number exact).

use crate::plan::Plan;
use planner::plan::DEFAULT_MAX_NODES;
use planner::plan_file;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use serde::{Serialize, de::DeserializeOwned};

/// Bumped whenever the pickled types change.
const FORMAT: u32 = 1;

/// `value` with the plan it belongs to, as bytes.
pub fn dump<T: Serialize>(plan: &Plan, value: &T) -> PyResult<Vec<u8>> {
    let yaml = plan_file::to_value(&plan.inner).to_yaml();
    postcard::to_stdvec(&(FORMAT, yaml, &plan.name, value))
        .map_err(|e| PyValueError::new_err(format!("cannot pickle: {e}")))
}

/// What [`dump`] wrote.
pub fn load<T: DeserializeOwned>(bytes: &[u8]) -> PyResult<(Plan, T)> {
    let bad =
        |why: String| PyValueError::new_err(format!("not a pickled dcm_planner object: {why}"));
    let (format, yaml, name, value): (u32, String, String, T) =
        postcard::from_bytes(bytes).map_err(|e| bad(e.to_string()))?;
    if format != FORMAT {
        return Err(bad(format!("format {format}, this version reads {FORMAT}")));
    }
    let plan = plan_file::parse(&yaml, &name, DEFAULT_MAX_NODES).map_err(|e| bad(e.to_string()))?;
    Ok((Plan::new(plan, name), value))
}
