//! `simulate` and `Simulation`: the planner in a control loop on the simulated robot
//!.

use crate::plan::Plan;
use crate::planner::{integrator, integrator_arg, linear_solver, linear_solver_arg, seconds};
use crate::trajectory::write_file;
use crate::{convert, errors, pickle};
use planner::PlannerSettings;
use planner::export;
use planner::simulation::{Push, SimulationRow, SimulationSettings};
use pyo3::exceptions::{PyAttributeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyTuple, PyType};
use std::path::PathBuf;

/// A simulated walk: a row per control instant as read-only arrays named as the simulation
/// CSV's columns (grouped: `com` is `com_x, com_y, com_z`; `sim["com_x"]` and
/// `sim["lambda"]` give single columns), the command's summary and whether it fell.
#[pyclass(module = "dcm_planner", name = "Simulation", frozen)]
pub struct Simulation {
    inner: planner::simulation::Simulation,
    /// The plan simulated (with the integrator it was simulated with).
    plan: Plan,
    pushes: Vec<(f64, [f64; 3])>,
    arrays: PyOnceLock<Vec<(&'static str, Py<PyAny>)>>,
}

/// A column of 3-vectors: its name and the row's numbers.
type VectorColumn = (&'static str, fn(&SimulationRow) -> [f64; 3]);
/// A column of numbers.
type ScalarColumn = (&'static str, fn(&SimulationRow) -> f64);

/// The grouped columns.
const VECTORS: [VectorColumn; 6] = [
    ("com", |r| r.com.into()),
    ("com_velocity", |r| r.com_velocity.into()),
    ("dcm", |r| r.dcm.into()),
    ("dcm_ref", |r| r.dcm_ref.into()),
    ("ecmp", |r| r.ecmp.into()),
    ("ecmp_commanded", |r| r.ecmp_commanded.into()),
];
const SCALARS: [ScalarColumn; 4] = [
    ("t", |r| r.t),
    ("omega", |r| r.omega),
    ("omega_dot", |r| r.omega_dot),
    ("lambda", |r| r.lambda),
];

impl Simulation {
    fn arrays(&self, py: Python<'_>) -> PyResult<&Vec<(&'static str, Py<PyAny>)>> {
        self.arrays.get_or_try_init(py, || {
            let rows = &self.inner.rows;
            let mut out = Vec::new();
            for (name, f) in SCALARS {
                out.push((
                    name,
                    convert::column(py, rows.iter().map(f).collect())?.unbind(),
                ));
            }
            for (name, f) in VECTORS {
                out.push((
                    name,
                    convert::rows3(py, rows.iter().map(f).collect())?.unbind(),
                ));
            }
            let replans = rows.iter().map(|r| r.replan).collect();
            out.push(("replan", convert::flags(py, replans)?.unbind()));
            Ok(out)
        })
    }

    fn array(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        let found = self.arrays(py)?.iter().find(|(n, _)| *n == name);
        Ok(found.expect("a column of the simulation").1.clone_ref(py))
    }

    /// A foot's column of the CSV (`left_x` … `left_contact`, 1 on the ground and 0 in the
    /// air), if `name` is one.
    fn foot_column(&self, py: Python<'_>, name: &str) -> Option<PyResult<Py<PyAny>>> {
        let (foot, j) = self
            .inner
            .foot_names
            .iter()
            .enumerate()
            .find_map(|(f, foot)| {
                let suffix = name.strip_prefix(foot.as_str())?.strip_prefix('_')?;
                let j = export::FOOT_COLUMNS.iter().position(|c| *c == suffix)?;
                Some((f, j))
            })?;
        let values = self
            .inner
            .rows
            .iter()
            .map(|r| match r.feet.get(foot) {
                Some(s) if j == 11 => f64::from(u8::from(s.in_contact)),
                Some(s) => export::foot_numbers(s)[j],
                None => f64::NAN,
            })
            .collect();
        Some(convert::column(py, values).map(Bound::unbind))
    }
}

#[pymethods]
impl Simulation {
    /// Control instants `t_j`, s, `(M,)`.
    #[getter]
    fn t(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "t")
    }
    /// CoM, m, `(M, 3)`.
    #[getter]
    fn com(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "com")
    }
    /// CoM velocity, m/s, `(M, 3)`.
    #[getter]
    fn com_velocity(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "com_velocity")
    }
    /// Measured DCM `x + v/ω`, m, `(M, 3)`.
    #[getter]
    fn dcm(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "dcm")
    }
    /// The plan in force's DCM, m, `(M, 3)`.
    #[getter]
    fn dcm_ref(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "dcm_ref")
    }
    /// The controller's `ω`, 1/s, `(M,)`.
    #[getter]
    fn omega(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "omega")
    }
    /// The controller's `ω̇`, 1/s², `(M,)`.
    #[getter]
    fn omega_dot(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "omega_dot")
    }
    /// The eCMP applied, m, `(M, 3)`.
    #[getter]
    fn ecmp(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "ecmp")
    }
    /// The eCMP commanded, before it was brought into the support, m, `(M, 3)`.
    #[getter]
    fn ecmp_commanded(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "ecmp_commanded")
    }
    /// The force per unit mass and length `λ` applied, 1/s², `(M,)` (the CSV's `lambda`;
    /// `sim["lambda"]` too).
    #[getter]
    fn lambda_(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "lambda")
    }
    /// Whether a new plan took over at each instant, `(M,)` booleans.
    #[getter]
    fn replan(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.array(py, "replan")
    }
    /// The contacts on the ground at each instant, as the CSV writes them (`left+right`).
    #[getter]
    fn contacts(&self) -> Vec<String> {
        self.inner
            .rows
            .iter()
            .map(|r| r.contacts.join("+"))
            .collect()
    }
    /// Whether the robot fell.
    #[getter]
    fn fell(&self) -> bool {
        self.inner.fell
    }
    /// When it fell, s, or None.
    #[getter]
    fn fell_at(&self) -> Option<f64> {
        self.inner.fell_at
    }
    /// The pushes, as given: `(t, (vx, vy, vz))`.
    #[getter]
    fn pushes(&self) -> Vec<(f64, (f64, f64, f64))> {
        self.pushes
            .iter()
            .map(|(t, v)| (*t, (v[0], v[1], v[2])))
            .collect()
    }
    /// The plan simulated.
    #[getter]
    fn plan(&self) -> Plan {
        self.plan.clone()
    }
    /// The command's summary (`dcm-plan simulate --summary`).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::json(
            py,
            &export::simulation_summary_value(&self.inner, &self.plan.name),
        )
    }

    /// One column by its CSV name (`"com_x"`, `"lambda"`, `"contacts"`, …) or a group
    /// (`"com"`).
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        if name == "contacts" {
            return Ok(self.contacts().into_pyobject(py)?.into_any().unbind());
        }
        if let Some(column) = self.foot_column(py, name) {
            return column;
        }
        let arrays = self.arrays(py)?;
        let groups: Vec<(&str, &Py<PyAny>)> = arrays.iter().map(|(n, a)| (*n, a)).collect();
        convert::csv_column(py, name, &groups, "simulation")
    }

    /// A single column as an attribute too (`sim.com_x`; `getattr(sim, "lambda")`).
    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        self.__getitem__(py, name).map_err(|_| {
            PyAttributeError::new_err(format!("'Simulation' object has no attribute {name:?}"))
        })
    }

    /// Writes the command's simulation CSV to `path`, replacing the file whole.
    fn to_csv(&self, path: PathBuf) -> PyResult<()> {
        let bytes =
            export::simulation_csv(&self.inner).map_err(|e| errors::output_error(e.to_string()))?;
        write_file(&path, bytes)
    }

    fn __len__(&self) -> usize {
        self.inner.rows.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Simulation({:?}, {}, {} rows over {:.3} s, {} replans ({} failed))",
            self.plan.name,
            if self.inner.fell { "fell" } else { "upright" },
            self.inner.rows.len(),
            self.inner.sim_time,
            self.inner.replans,
            self.inner.replan_failures
        )
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let me = slf.get();
        let bytes = pickle::dump(&me.plan, &(&me.inner, &me.pushes))?;
        let args = PyTuple::new(slf.py(), [PyBytes::new(slf.py(), &bytes)])?;
        Ok((slf.get_type().getattr("_from_state")?, args))
    }

    #[classmethod]
    fn _from_state(_cls: &Bound<'_, PyType>, state: &[u8]) -> PyResult<Self> {
        let (plan, (inner, pushes)) = pickle::load(state)?;
        Ok(Self {
            inner,
            plan,
            pushes,
            arrays: PyOnceLock::new(),
        })
    }
}

fn pushes(obj: &Bound<'_, PyAny>) -> PyResult<Vec<(f64, [f64; 3])>> {
    let mut out = Vec::new();
    for (i, item) in obj.try_iter()?.enumerate() {
        let item = item?;
        let bad = || {
            PyTypeError::new_err(format!(
                "pushes[{i}]: expected (t, (vx, vy, vz)), got {}",
                item.repr().map(|r| r.to_string()).unwrap_or_default()
            ))
        };
        let (t, v): (f64, Bound<'_, PyAny>) = item.extract().map_err(|_| bad())?;
        let v = convert::vector3(&v, &format!("pushes[{i}] velocity"))?;
        out.push((t, v.into()));
    }
    Ok(out)
}

/// Simulates a walk of `plan` on the point-mass robot with the planner in the loop (the
/// command's `simulate`), without the GIL. `pushes`: `(t, (vx, vy, vz))` velocity changes
/// of the CoM; `replan`: replan at every node (else track the first plan); `control_rate`,
/// Hz; `settle`: time simulated after the plan's end, s; `integrator`: overrides the plan's;
/// `step_adjustment`: replans may move the next footsteps within their boxes and the feet
/// land where the plan in force puts them (`summary["footholds"]` says where).
/// The keyword-only settings are the command's `--replan-*` flags (`replan_time_limit=None`:
/// no wall-clock deadline, so the outcome does not depend on the machine's load).
#[pyfunction]
#[pyo3(signature = (
    plan, pushes=None, replan=true, control_rate=1000.0, settle=2.0, integrator=None,
    step_adjustment=false, *, linear_solver="native", replan_time_limit=None,
    replan_horizon=None, replan_every=None, replan_max_iterations=None, check_replans=false
))]
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    py: Python<'_>,
    plan: &Bound<'_, PyAny>,
    pushes: Option<&Bound<'_, PyAny>>,
    replan: bool,
    control_rate: f64,
    settle: f64,
    #[pyo3(from_py_with = integrator_arg)] integrator: Option<&str>,
    step_adjustment: bool,
    #[pyo3(from_py_with = linear_solver_arg)] linear_solver: &str,
    replan_time_limit: Option<f64>,
    replan_horizon: Option<f64>,
    replan_every: Option<f64>,
    replan_max_iterations: Option<i64>,
    check_replans: bool,
) -> PyResult<Simulation> {
    let plan = &crate::plan::any_plan(py, plan)?;
    let replan_max_iterations = replan_max_iterations
        .map(|n| convert::count("replan_max_iterations", n, 1))
        .transpose()?;
    let given = match pushes {
        Some(p) => self::pushes(p)?,
        None => Vec::new(),
    };
    let mut p = (*plan.inner).clone();
    if let Some(i) = self::integrator(integrator)? {
        p.integrator = i;
    }
    let settings = {
        let mut s = SimulationSettings::default();
        s.control_rate = control_rate;
        s.settle = settle;
        s.replan = replan;
        s.pushes = given
            .iter()
            .map(|(t, v)| Push {
                t: *t,
                velocity: (*v).into(),
            })
            .collect();
        s.replan_time_limit = seconds("replan_time_limit", replan_time_limit)?;
        s.replan_horizon = replan_horizon;
        s.replan_every = replan_every;
        s.replan_max_iterations = replan_max_iterations;
        s.check_replans = check_replans;
        s.step_adjustment = step_adjustment;
        s
    };
    settings
        .validate(&p)
        .map_err(|e| errors::bad_argument(&e.field, e.message))?;
    let planner = planner::Planner::new({
        let mut s = PlannerSettings::default();
        s.linear_solver = self::linear_solver(linear_solver)?;
        s
    });
    let ran = py.detach(|| planner::simulation::simulate(planner, &p, &settings));
    let inner = ran.map_err(|e| errors::plan_error(py, &plan.name, &e, true))?;
    Ok(Simulation {
        inner,
        plan: Plan::new(p, plan.name.clone()),
        pushes: given,
        arrays: PyOnceLock::new(),
    })
}
