//! `Replanner`: a plan held and replanned from measured states.

use crate::plan::Plan;
use crate::planner::{Planner, seconds};
use crate::trajectory::{self, Trajectory};
use crate::{convert, errors};
use planner::Measurement;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Holds a plan and the trajectory in force, and replans from measured states: at any
/// instant (`replan_at`) or at a node (`replan`), warm-started, over the rest of the plan or
/// a receding window (`horizon`).
#[pyclass(module = "dcm_planner", name = "Replanner")]
pub struct Replanner {
    inner: planner::Replanner,
    plan: Plan,
    /// The trajectory in force, as Python sees it.
    current: Py<Trajectory>,
}

impl Replanner {
    fn took_over(
        &mut self,
        py: Python<'_>,
        replanned: Result<planner::Replan, planner::PlanError>,
    ) -> PyResult<Py<Trajectory>> {
        let replan = replanned.map_err(|e| errors::plan_error(py, &self.plan.name, &e, false))?;
        let t = Trajectory::new(replan.trajectory, self.plan.clone());
        self.current = Py::new(py, t)?;
        Ok(self.current.clone_ref(py))
    }
}

#[pymethods]
impl Replanner {
    /// Plans `plan` cold with `planner` (default: `Planner()`) and holds it. `horizon`: the
    /// receding window of every replan, s (None: the rest of the plan); `time_limit`: wall
    /// time per replan, s (a replan past it raises `TimeLimitExceeded` and the plan in force
    /// stays); `max_iterations`: Ipopt iterations per replan; `check`: re-check every replan
    /// independently; `step_adjustment`: replans may move the contacts not yet on the ground
    /// within their boxes (`footholds` says where they are).
    #[new]
    #[pyo3(signature = (plan, planner=None, *, horizon=None, time_limit=None, max_iterations=None, check=true, step_adjustment=false))]
    #[allow(clippy::too_many_arguments)]
    fn py_new(
        py: Python<'_>,
        plan: &Bound<'_, PyAny>,
        planner: Option<&Planner>,
        horizon: Option<f64>,
        time_limit: Option<f64>,
        max_iterations: Option<i64>,
        check: bool,
        step_adjustment: bool,
    ) -> PyResult<Self> {
        let plan = &crate::plan::any_plan(py, plan)?;
        let (solver, p) = match planner {
            Some(pl) => (pl.inner.clone(), pl.plan_for(plan)),
            None => (planner::Planner::default(), plan.clone()),
        };
        let limit = seconds("time_limit", time_limit)?;
        let max_iterations = max_iterations
            .map(|n| convert::count("max_iterations", n, 1))
            .transpose()?;
        let owned = (*p.inner).clone();
        let made = py.detach(move || {
            let mut r = planner::Replanner::new(solver, owned)?;
            r.set_horizon(horizon)?;
            r.set_max_iterations(max_iterations)?;
            r.set_time_limit(limit).expect("checked by `seconds` above");
            r.set_check(check);
            r.set_step_adjustment(step_adjustment);
            Ok::<_, planner::PlanError>(r)
        });
        let inner = made.map_err(|e| match e {
            planner::PlanError::InvalidReplan(m) => errors::bad_argument("horizon", m),
            e => errors::plan_error(py, &plan.name, &e, false),
        })?;
        let first = Trajectory::new(inner.trajectory().clone(), p.clone());
        Ok(Self {
            inner,
            plan: p,
            current: Py::new(py, first)?,
        })
    }

    /// The trajectory in force.
    #[getter]
    fn trajectory(&self, py: Python<'_>) -> Py<Trajectory> {
        self.current.clone_ref(py)
    }

    /// The plan.
    #[getter]
    fn plan(&self) -> Plan {
        self.plan.clone()
    }

    /// The node of the plan's grid the trajectory in force starts at or after.
    #[getter]
    fn first_node(&self) -> usize {
        self.inner.first_node()
    }

    /// Replans at any instant `t` in `[t₀, T)` from the measured CoM `com`, CoM velocity
    /// `com_velocity` (3 numbers each) and `omega` (default: the trajectory in force's `ω`
    /// at `t`), without the GIL. The new trajectory starts at `t` with the measured state;
    /// it is returned and takes over (`trajectory`). On failure the plan in force stays.
    #[pyo3(signature = (t, com, com_velocity, omega=None))]
    fn replan_at(
        &mut self,
        py: Python<'_>,
        t: f64,
        com: &Bound<'_, PyAny>,
        com_velocity: &Bound<'_, PyAny>,
        omega: Option<f64>,
    ) -> PyResult<Py<Trajectory>> {
        let com = convert::vector3(com, "com")?;
        let vel = convert::vector3(com_velocity, "com_velocity")?;
        let inner = &mut self.inner;
        let replanned = py.detach(|| inner.replan(Measurement::at(t, com, vel).omega(omega)));
        self.took_over(py, replanned)
    }

    /// Replans at grid node `k` from the measured DCM `dcm` and `omega`, without the GIL;
    /// the CoM starts where the plan in force has it at node `k`.
    fn replan(
        &mut self,
        py: Python<'_>,
        k: i64,
        dcm: &Bound<'_, PyAny>,
        omega: f64,
    ) -> PyResult<Py<Trajectory>> {
        let k = convert::count("k", k, 0)?;
        let dcm = convert::vector3(dcm, "dcm")?;
        let inner = &mut self.inner;
        let replanned = py.detach(|| inner.replan(Measurement::dcm_at_node(k, dcm).omega(omega)));
        self.took_over(py, replanned)
    }

    /// The state the plan in force asks for at `t` (a float or a 1-D array, as
    /// `Trajectory.sample`): beyond a window's end, the latest plan that reaches the end.
    fn sample<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let first = self.inner.trajectory().nodes[0].clone();
        trajectory::sample(py, t, |t, n| self.inner.sample_into(t, n), &first)
    }

    /// Every foot at `t` as the plan in force has it (a float or a 1-D array, as
    /// `Trajectory.feet`): a foot in the air whose landing a replan moved carries on from
    /// where it was to the new landing.
    fn feet<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        trajectory::feet(py, t, &self.inner.trajectory().feet)
    }

    /// The receding window, s, or None (the rest of the plan).
    #[getter]
    fn get_horizon(&self) -> Option<f64> {
        self.inner.horizon()
    }

    #[setter]
    fn set_horizon(&mut self, horizon: Option<f64>) -> PyResult<()> {
        self.inner
            .set_horizon(horizon)
            .map_err(|e| errors::bad_argument("horizon", e.to_string()))
    }

    /// Whether replans may move the contacts not yet on the ground.
    #[getter]
    fn get_step_adjustment(&self) -> bool {
        self.inner.step_adjustment()
    }

    #[setter]
    fn set_step_adjustment(&mut self, on: bool) {
        self.inner.set_step_adjustment(on);
    }

    /// Every contact of the plan where the plan in force puts it, foot by foot in time
    /// order: a list of dicts `{"foot", "activation", "deactivation", "position"}` (a contact
    /// on the ground stays where it landed; with step timing a replan moves the times of the
    /// contacts not yet on the ground).
    #[getter]
    fn footholds<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .footholds()
            .into_iter()
            .map(|f| {
                let d = PyDict::new(py);
                d.set_item("foot", f.foot)?;
                d.set_item("activation", f.activation)?;
                d.set_item("deactivation", f.deactivation)?;
                d.set_item("position", f.position.to_vec())?;
                Ok(d)
            })
            .collect()
    }

    /// The figures of the latest replan, or None before the first: a `ReplanInfo` with
    /// `outcome` (`"took_over"`, `"not_solved"`, `"time_limit"`, `"verification"`,
    /// `"refused"`, `"internal"`), `status` (a `Status`, or None when Ipopt did not report
    /// one), `iterations` (or None when unknown), `warm` and `seconds`. A failed replan
    /// leaves the plan in force, and says here how it failed.
    #[getter]
    fn last(&self, py: Python<'_>) -> PyResult<Option<ReplanInfo>> {
        self.inner
            .last()
            .map(|info| ReplanInfo::new(py, info))
            .transpose()
    }

    fn __repr__(&self) -> String {
        format!(
            "Replanner({:?}, horizon={:?}, in force: {})",
            self.plan.name,
            self.inner.horizon(),
            self.current.get().__repr__()
        )
    }
}

/// What the latest replan did (`Replanner.last`).
#[pyclass(module = "dcm_planner", name = "ReplanInfo", frozen, get_all)]
pub struct ReplanInfo {
    /// How it ended: `"took_over"`, `"not_solved"`, `"time_limit"`, `"verification"`,
    /// `"refused"` or `"internal"`.
    outcome: &'static str,
    /// Ipopt's status (`dcm_planner.Status`), or None.
    status: Option<Py<PyAny>>,
    /// Ipopt's iterations, or None.
    iterations: Option<usize>,
    /// Whether it started from the plan in force's solution.
    warm: bool,
    /// The whole replan call, s.
    seconds: f64,
}

impl ReplanInfo {
    fn new(py: Python<'_>, info: planner::ReplanInfo) -> PyResult<Self> {
        let status = match info.status {
            Some(s) => Some(crate::status(py, s)?),
            None => None,
        };
        Ok(Self {
            outcome: info.outcome.name(),
            status,
            iterations: info.iterations,
            warm: info.warm,
            seconds: info.time.as_secs_f64(),
        })
    }
}

#[pymethods]
impl ReplanInfo {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let status = match &self.status {
            Some(s) => s.bind(py).str()?.to_string(),
            None => "None".into(),
        };
        Ok(format!(
            "ReplanInfo(outcome={:?}, status={status}, iterations={:?}, warm={}, seconds={:.6})",
            self.outcome,
            self.iterations,
            if self.warm { "True" } else { "False" },
            self.seconds
        ))
    }
}
