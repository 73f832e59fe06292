//! `Planner`: how to solve, and `plan` itself.

use crate::errors;
use crate::plan::Plan;
use crate::trajectory::Trajectory;
use planner::PlannerSettings;
use planner::ipopt::LinearSolver;
use planner::plan::Integrator;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::time::Duration;

/// How plans are solved: the integrator (overriding the plan's), the sparse linear solver
/// under Ipopt and a wall-time limit per plan. One planner may plan on many threads at once.
#[pyclass(module = "dcm_planner", name = "Planner", frozen)]
pub struct Planner {
    pub(crate) inner: planner::Planner,
    pub(crate) integrator: Option<Integrator>,
    ipopt_log: Option<PathBuf>,
}

/// Ipopt's print level in `ipopt_log`: its usual iteration log.
const IPOPT_LOG_LEVEL: i32 = 5;

/// The names a choice accepts, as its refusals list them.
const INTEGRATORS: &str = "\"euler\", \"exact\" or None";
const LINEAR_SOLVERS: &str = "\"native\" or \"mumps\"";

/// One of `names` as given for argument `arg`: a `str` among them, else refused naming the
/// argument and what it accepts (a `str` not among them: `ValueError`; another type, such as
/// `3`: `TypeError`).
fn choice(
    obj: &Bound<'_, PyAny>,
    arg: &str,
    names: &[&'static str],
    accepted: &str,
) -> PyResult<&'static str> {
    let Ok(text) = obj.cast::<pyo3::types::PyString>() else {
        let shown = obj.repr().map(|r| r.to_string()).unwrap_or_default();
        let kind = obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default();
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{arg}: expected {accepted}, got {shown} ({kind})"
        )));
    };
    let text = text.to_cow()?;
    names
        .iter()
        .copied()
        .find(|n| *n == text)
        .ok_or_else(|| errors::bad_argument(arg, format!("expected {accepted}, got {:?}", &*text)))
}

/// `integrator=` as Python passes it: `"euler"`, `"exact"` or None.
pub(crate) fn integrator_arg(obj: &Bound<'_, PyAny>) -> PyResult<Option<&'static str>> {
    if obj.is_none() {
        return Ok(None);
    }
    choice(obj, "integrator", &["euler", "exact"], INTEGRATORS).map(Some)
}

/// `linear_solver=` as Python passes it: `"native"` or `"mumps"`.
pub(crate) fn linear_solver_arg(obj: &Bound<'_, PyAny>) -> PyResult<&'static str> {
    choice(obj, "linear_solver", &["native", "mumps"], LINEAR_SOLVERS)
}

pub(crate) fn integrator(name: Option<&str>) -> PyResult<Option<Integrator>> {
    match name {
        None => Ok(None),
        Some("euler") => Ok(Some(Integrator::Euler)),
        Some("exact") => Ok(Some(Integrator::Exact)),
        Some(other) => Err(errors::bad_argument(
            "integrator",
            format!("expected {INTEGRATORS}, got {other:?}"),
        )),
    }
}

pub(crate) fn linear_solver(name: &str) -> PyResult<LinearSolver> {
    match name {
        "native" => Ok(LinearSolver::Native),
        "mumps" => Ok(LinearSolver::Mumps),
        other => Err(errors::bad_argument(
            "linear_solver",
            format!("expected {LINEAR_SOLVERS}, got {other:?}"),
        )),
    }
}

/// A time limit in seconds, `None` for none.
pub(crate) fn seconds(name: &str, value: Option<f64>) -> PyResult<Option<Duration>> {
    value
        .map(|s| {
            planner::time_limit::time_limit(s)
                .map_err(|e| errors::bad_argument(name, format!("{e} (or None: no limit)")))
        })
        .transpose()
}

impl Planner {
    /// `plan` with the integrator this planner asks for (under the same name).
    pub(crate) fn plan_for(&self, plan: &Plan) -> Plan {
        match self.integrator {
            Some(i) if i != plan.inner.integrator => {
                let mut p = (*plan.inner).clone();
                p.integrator = i;
                Plan::new(p, plan.name.clone())
            }
            _ => plan.clone(),
        }
    }
}

#[pymethods]
impl Planner {
    /// `integrator`: `"euler"`, `"exact"` or None (the plan's own); `linear_solver`:
    /// `"native"` (ours, lock-free) or `"mumps"` (its solves take turns); `time_limit`:
    /// seconds per plan, or None; `tolerance`: Ipopt's convergence tolerance (default
    /// 1e-8); `max_iterations`: Ipopt's iteration cap (default 100); `ipopt_log`: a file
    /// to write Ipopt's iteration log to (each solve replaces it), or None.
    #[new]
    #[pyo3(signature = (integrator=None, linear_solver="native", time_limit=None, *, tolerance=None, max_iterations=None, ipopt_log=None))]
    fn py_new(
        #[pyo3(from_py_with = integrator_arg)] integrator: Option<&str>,
        #[pyo3(from_py_with = linear_solver_arg)] linear_solver: &str,
        time_limit: Option<f64>,
        tolerance: Option<f64>,
        max_iterations: Option<i64>,
        ipopt_log: Option<PathBuf>,
    ) -> PyResult<Self> {
        let defaults = PlannerSettings::default();
        let mut ipopt = defaults.ipopt.to_builder();
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(errors::bad_argument(
                    "tolerance",
                    format!("expected a number > 0, got {tol}"),
                ));
            }
            ipopt = ipopt.tol(tol);
        }
        if let Some(cap) = max_iterations {
            let cap = i32::try_from(cap).ok().filter(|c| *c >= 1).ok_or_else(|| {
                errors::bad_argument(
                    "max_iterations",
                    format!("expected a whole number from 1 to {}, got {cap}", i32::MAX),
                )
            })?;
            ipopt = ipopt.max_iter(cap);
        }
        if let Some(path) = &ipopt_log {
            ipopt = ipopt.log_file(path, IPOPT_LOG_LEVEL);
        }
        let ipopt = ipopt
            .build()
            .map_err(|e| errors::bad_argument("ipopt_log", e))?;
        let settings = {
            let mut s = defaults;
            s.ipopt = ipopt;
            s.linear_solver = self::linear_solver(linear_solver)?;
            s.time_limit = seconds("time_limit", time_limit)?;
            s
        };
        Ok(Self {
            inner: planner::Planner::new(settings),
            integrator: self::integrator(integrator)?,
            ipopt_log,
        })
    }

    /// Plans `plan` (without the GIL); raises `NoSolution` (or `TimeLimitExceeded`) when
    /// Ipopt finds no trajectory.
    fn plan(&self, py: Python<'_>, plan: &Bound<'_, PyAny>) -> PyResult<Trajectory> {
        let plan = &crate::plan::any_plan(py, plan)?;
        let p = self.plan_for(plan);
        let solved = py.detach(|| self.inner.plan(&p.inner));
        match solved {
            Ok(t) => {
                errors::warn(py, &plan.name, &t.plausibility().warnings())?;
                Ok(Trajectory::new(t, p))
            }
            Err(e) => Err(errors::plan_error(py, &plan.name, &e, false)),
        }
    }

    /// `"euler"`, `"exact"` or None.
    #[getter]
    fn integrator(&self) -> Option<&'static str> {
        self.integrator.map(crate::integrator_name)
    }

    /// `"native"` or `"mumps"`.
    #[getter]
    fn linear_solver(&self) -> &'static str {
        self.inner.settings().linear_solver.name()
    }

    /// Seconds, or None.
    #[getter]
    fn time_limit(&self) -> Option<f64> {
        self.inner.settings().time_limit.map(|d| d.as_secs_f64())
    }

    /// Ipopt's convergence tolerance.
    #[getter]
    fn tolerance(&self) -> f64 {
        self.inner.settings().ipopt.tol()
    }

    /// Ipopt's iteration cap.
    #[getter]
    fn max_iterations(&self) -> i32 {
        self.inner.settings().ipopt.max_iter()
    }

    /// The file Ipopt's log goes to, or None.
    #[getter]
    fn ipopt_log(&self) -> Option<PathBuf> {
        self.ipopt_log.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "Planner(integrator={:?}, linear_solver={:?}, time_limit={:?}, tolerance={:e}, max_iterations={})",
            self.integrator(),
            self.linear_solver(),
            self.time_limit(),
            self.tolerance(),
            self.max_iterations()
        )
    }
}
