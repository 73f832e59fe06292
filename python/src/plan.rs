//! `Plan`: a footstep plan, validated, read from a file, YAML text or a dict.

use crate::{convert, errors};
use planner::plan::DEFAULT_MAX_NODES;
use planner::plan_file::{self, PlanFileError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple, PyType};
use std::path::PathBuf;
use std::sync::Arc;

/// A footstep plan, validated as the command validates it.
#[pyclass(module = "dcm_planner", name = "Plan", frozen)]
#[derive(Clone)]
pub struct Plan {
    pub(crate) inner: Arc<planner::plan::Plan>,
    /// What messages call it: the file, `<string>` or `<dict>`.
    pub(crate) name: String,
}

impl Plan {
    pub(crate) fn new(inner: planner::plan::Plan, name: String) -> Self {
        Self {
            inner: Arc::new(inner),
            name,
        }
    }
}

/// A plan where one is expected: a `Plan`, a path to a plan file (`str` or `os.PathLike`),
/// or a dict of the YAML schema.
pub(crate) fn any_plan(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Plan> {
    if let Ok(plan) = obj.cast::<Plan>() {
        return Ok(plan.get().clone());
    }
    if obj.is_instance_of::<PyDict>() {
        return Plan::from_dict(py, obj);
    }
    if let Ok(path) = obj.extract::<PathBuf>() {
        return Plan::load(py, path);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "plan: expected a Plan, a path to a plan file or a dict, got {}",
        obj.get_type().name()?
    )))
}

fn loaded(
    py: Python<'_>,
    result: Result<planner::plan::Plan, PlanFileError>,
    name: String,
) -> PyResult<Plan> {
    let plan = result
        .map(|p| Plan::new(p, name))
        .map_err(|e| errors::invalid_plan_file(py, &e))?;
    errors::warn(py, &plan.name, &plan.inner.plausibility_warnings())?;
    Ok(plan)
}

#[pymethods]
impl Plan {
    /// Reads and validates the plan file at `path` (YAML).
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let name = path.display().to_string();
        loaded(py, plan_file::load(&path, DEFAULT_MAX_NODES), name)
    }

    /// Parses and validates a plan from YAML text.
    #[staticmethod]
    fn from_yaml(py: Python<'_>, text: &str) -> PyResult<Self> {
        loaded(
            py,
            plan_file::parse(text, "<string>", DEFAULT_MAX_NODES),
            "<string>".into(),
        )
    }

    /// Reads and validates a plan from the YAML schema as dicts, lists and numbers.
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let value = convert::value(d, "", 0)?;
        loaded(
            py,
            plan_file::from_value(&value, "<dict>", DEFAULT_MAX_NODES),
            "<dict>".into(),
        )
    }

    /// The plan as the YAML schema's dicts, lists and numbers (`Plan.from_dict` reads it
    /// back to the same plan).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::python(py, &plan_file::to_value(&self.inner))
    }

    /// The plan as YAML text (`Plan.from_yaml` reads it back to the same plan).
    fn to_yaml(&self) -> String {
        plan_file::to_value(&self.inner).to_yaml()
    }

    /// What messages call the plan: its file, `<string>` or `<dict>`.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// Nominal CoM height `z₀`, m.
    #[getter]
    fn com_height(&self) -> f64 {
        self.inner.com_height
    }

    /// Sampling time `δt`, s.
    #[getter]
    fn sampling_time(&self) -> f64 {
        self.inner.sampling_time
    }

    /// `"euler"` or `"exact"`.
    #[getter]
    fn integrator(&self) -> &'static str {
        crate::integrator_name(self.inner.integrator)
    }

    /// The grid's start `t₀` and end `T`, s.
    #[getter]
    fn horizon(&self) -> (f64, f64) {
        let g = self.inner.grid().expect("a validated plan has a grid");
        (g.start, g.end)
    }

    /// Nodes `N + 1` of the grid.
    #[getter]
    fn nodes(&self) -> usize {
        self.inner
            .grid()
            .expect("a validated plan has a grid")
            .intervals
            + 1
    }

    /// Every contact's footprint: a list of dicts with `foot`, `index` (within the foot),
    /// `activation`, `deactivation` and `corners` (the sole's corners in the world frame,
    /// `(n, 3)`).
    fn footprints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for foot in &self.inner.feet {
            let sole = foot.sole.as_ref().unwrap_or(&self.inner.sole);
            for (i, c) in foot.contacts.iter().enumerate() {
                let d = PyDict::new(py);
                d.set_item("foot", &foot.name)?;
                d.set_item("index", i)?;
                d.set_item("activation", c.activation)?;
                d.set_item("deactivation", c.deactivation)?;
                d.set_item(
                    "position",
                    numpy::PyArray1::from_vec(py, c.position.to_vec()),
                )?;
                d.set_item("corners", convert::rows3(py, c.sole_corners(sole))?)?;
                list.append(d)?;
            }
        }
        Ok(list)
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Plan>()
            .is_ok_and(|o| *o.get().inner == *self.inner)
    }

    fn __repr__(&self) -> String {
        let (start, end) = self.horizon();
        format!(
            "Plan({:?}, {} nodes over [{start}, {end}] s, {} feet)",
            self.name,
            self.nodes(),
            self.inner.feet.len()
        )
    }

    /// Pickles as its YAML text and name.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let me = slf.get();
        let args = PyTuple::new(slf.py(), [me.to_yaml(), me.name.clone()])?;
        Ok((slf.get_type().getattr("_from_state")?, args))
    }

    #[classmethod]
    fn _from_state(
        _cls: &Bound<'_, PyType>,
        py: Python<'_>,
        yaml: &str,
        name: String,
    ) -> PyResult<Self> {
        loaded(py, plan_file::parse(yaml, &name, DEFAULT_MAX_NODES), name)
    }
}
