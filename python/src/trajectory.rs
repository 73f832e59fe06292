//! `Trajectory`: a planned trajectory as read-only numpy arrays, its dense output, summary
//! and CSV.

use crate::{convert, errors, pickle};
use planner::TrajectoryNode;
use planner::{export, output};
use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyDict, PyList, PyTuple, PyType};
use std::path::PathBuf;

/// A planned trajectory: the nodes `k = 0..N` as read-only arrays named as the CSV's columns
/// (grouped), its dense output (`sample`), summary and CSV.
#[pyclass(module = "dcm_planner", name = "Trajectory", frozen)]
pub struct Trajectory {
    pub(crate) inner: planner::Trajectory,
    /// The plan it was planned for (with the integrator it was planned with).
    pub(crate) plan: crate::plan::Plan,
    arrays: PyOnceLock<Arrays>,
}

/// The node arrays, made on first use.
struct Arrays {
    t: Py<PyAny>,
    dcm: Py<PyAny>,
    dcm_ref: Py<PyAny>,
    vrp: Py<PyAny>,
    ecmp: Py<PyAny>,
    com: Py<PyAny>,
    com_velocity: Py<PyAny>,
    omega: Py<PyAny>,
    omega_dot: Py<PyAny>,
}

/// The states' numbers, grouped as the CSV's columns.
#[derive(Default)]
struct Columns {
    t: Vec<f64>,
    dcm: Vec<[f64; 3]>,
    dcm_ref: Vec<[f64; 3]>,
    vrp: Vec<[f64; 3]>,
    ecmp: Vec<[f64; 3]>,
    com: Vec<[f64; 3]>,
    com_velocity: Vec<[f64; 3]>,
    omega: Vec<f64>,
    omega_dot: Vec<f64>,
    contacts: Vec<String>,
}

impl Columns {
    fn with_capacity(n: usize) -> Self {
        let v3 = || Vec::with_capacity(n);
        Self {
            t: Vec::with_capacity(n),
            dcm: v3(),
            dcm_ref: v3(),
            vrp: v3(),
            ecmp: v3(),
            com: v3(),
            com_velocity: v3(),
            omega: Vec::with_capacity(n),
            omega_dot: Vec::with_capacity(n),
            contacts: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, n: &TrajectoryNode) {
        self.t.push(n.t);
        self.dcm.push(n.dcm);
        self.dcm_ref.push(n.dcm_ref);
        self.vrp.push(n.vrp);
        self.ecmp.push(n.ecmp);
        self.com.push(n.com);
        self.com_velocity.push(n.com_velocity);
        self.omega.push(n.omega);
        self.omega_dot.push(n.omega_dot);
        self.contacts.push(n.contacts.join("+"));
    }

    fn arrays(self, py: Python<'_>) -> PyResult<Arrays> {
        Ok(Arrays {
            t: convert::column(py, self.t)?.unbind(),
            dcm: convert::rows3(py, self.dcm)?.unbind(),
            dcm_ref: convert::rows3(py, self.dcm_ref)?.unbind(),
            vrp: convert::rows3(py, self.vrp)?.unbind(),
            ecmp: convert::rows3(py, self.ecmp)?.unbind(),
            com: convert::rows3(py, self.com)?.unbind(),
            com_velocity: convert::rows3(py, self.com_velocity)?.unbind(),
            omega: convert::column(py, self.omega)?.unbind(),
            omega_dot: convert::column(py, self.omega_dot)?.unbind(),
        })
    }
}

/// One state as a dict: floats and `(3,)` arrays.
fn state<'py>(py: Python<'py>, n: &TrajectoryNode) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let v3 = |v: [f64; 3]| numpy::PyArray1::from_vec(py, v.to_vec());
    d.set_item("t", n.t)?;
    d.set_item("dcm", v3(n.dcm))?;
    d.set_item("dcm_ref", v3(n.dcm_ref))?;
    d.set_item("omega", n.omega)?;
    d.set_item("omega_dot", n.omega_dot)?;
    d.set_item("vrp", v3(n.vrp))?;
    d.set_item("ecmp", v3(n.ecmp))?;
    d.set_item("com", v3(n.com))?;
    d.set_item("com_velocity", v3(n.com_velocity))?;
    d.set_item("contacts", n.contacts.join("+"))?;
    Ok(d)
}

/// Many states as a dict of `(M,)` and `(M, 3)` arrays and a list of contacts.
fn states<'py>(py: Python<'py>, c: Columns) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let contacts = PyList::new(py, &c.contacts)?;
    let a = c.arrays(py)?;
    for (name, value) in [
        ("t", a.t),
        ("dcm", a.dcm),
        ("dcm_ref", a.dcm_ref),
        ("omega", a.omega),
        ("omega_dot", a.omega_dot),
        ("vrp", a.vrp),
        ("ecmp", a.ecmp),
        ("com", a.com),
        ("com_velocity", a.com_velocity),
    ] {
        d.set_item(name, value)?;
    }
    d.set_item("contacts", contacts)?;
    Ok(d)
}

/// Samples `at` times of `sample_into` (without the GIL: a million times take a while).
pub(crate) fn sample<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    sample_into: impl Fn(f64, &mut TrajectoryNode) + Send + Sync,
    first: &TrajectoryNode,
) -> PyResult<Bound<'py, PyDict>> {
    match convert::times(t)? {
        convert::Times::One(t) => {
            let mut node = first.clone();
            sample_into(t, &mut node);
            state(py, &node)
        }
        convert::Times::Many(ts) => {
            let columns = py.detach(|| {
                let mut c = Columns::with_capacity(ts.len());
                let mut node = first.clone();
                for t in ts {
                    sample_into(t, &mut node);
                    c.push(&node);
                }
                c
            });
            states(py, columns)
        }
    }
}

impl Trajectory {
    pub(crate) fn new(inner: planner::Trajectory, plan: crate::plan::Plan) -> Self {
        Self {
            inner,
            plan,
            arrays: PyOnceLock::new(),
        }
    }

    fn arrays(&self, py: Python<'_>) -> PyResult<&Arrays> {
        self.arrays.get_or_try_init(py, || {
            let mut c = Columns::with_capacity(self.inner.nodes.len());
            for n in &self.inner.nodes {
                c.push(n);
            }
            c.arrays(py)
        })
    }

    fn integrator(&self) -> &'static str {
        crate::integrator_name(self.inner.integrator)
    }
}

#[pymethods]
impl Trajectory {
    /// Node times `t_k`, s, `(N+1,)`.
    #[getter]
    fn t(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.t.clone_ref(py))
    }
    /// DCM `ξ`, m, `(N+1, 3)`.
    #[getter]
    fn dcm(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.dcm.clone_ref(py))
    }
    /// DCM reference `ξ*`, m, `(N+1, 3)`.
    #[getter]
    fn dcm_ref(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.dcm_ref.clone_ref(py))
    }
    /// VRP `r` (held over each interval; the last node repeats the last interval's), m,
    /// `(N+1, 3)`.
    #[getter]
    fn vrp(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.vrp.clone_ref(py))
    }
    /// eCMP `e`, m, `(N+1, 3)`.
    #[getter]
    fn ecmp(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.ecmp.clone_ref(py))
    }
    /// CoM, m, `(N+1, 3)`.
    #[getter]
    fn com(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.com.clone_ref(py))
    }
    /// CoM velocity, m/s, `(N+1, 3)`.
    #[getter]
    fn com_velocity(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.com_velocity.clone_ref(py))
    }
    /// Pendulum frequency `ω`, 1/s, `(N+1,)`.
    #[getter]
    fn omega(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.omega.clone_ref(py))
    }
    /// `ω̇ = u`, 1/s², `(N+1,)`.
    #[getter]
    fn omega_dot(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(self.arrays(py)?.omega_dot.clone_ref(py))
    }
    /// The contacts on the ground at each node, as the CSV writes them (`left+right`).
    #[getter]
    fn contacts(&self) -> Vec<String> {
        self.inner
            .nodes
            .iter()
            .map(|n| n.contacts.join("+"))
            .collect()
    }
    /// The plan this trajectory was planned for.
    #[getter]
    fn plan(&self) -> crate::plan::Plan {
        self.plan.clone()
    }
    /// The command's summary (`dcm-plan plan --summary`): status, objective, iterations,
    /// times, plausibility figures, …
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::json(
            py,
            &export::summary_value(
                &self.inner,
                &self.plan.inner,
                &self.plan.name,
                self.integrator(),
            ),
        )
    }

    /// The state at `t` (a float: a dict of floats and `(3,)` arrays) or at every time of a
    /// 1-D array (a dict of `(M,)` and `(M, 3)` arrays): the trajectory's own model between
    /// nodes with the inputs held; before `t₀` and after `T` the first and last nodes.
    fn sample<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        sample(
            py,
            t,
            |t, n| self.inner.sample_into(t, n),
            &self.inner.nodes[0],
        )
    }

    /// Every foot at `t` (a float or a 1-D array, as `sample`): a dict by foot name, in the
    /// plan's order, each a dict of `position` and `velocity` and `acceleration` (m, m/s,
    /// m/s²; `(3,)` or `(M, 3)`), `yaw`, `yaw_rate`, `yaw_acceleration` (rad, rad/s, rad/s²)
    /// and `contact` (on the ground). On the ground a foot stands at its contact at rest;
    /// between contacts it swings as the plan's `swing` settings say.
    fn feet<'py>(&self, py: Python<'py>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        feet(py, t, &self.inner.feet)
    }

    /// One column by its CSV name (`"dcm_x"`, `"com_vel_z"`, `"omega"`, `"contacts"`, …) or
    /// a group (`"dcm"`).
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        if name == "contacts" {
            return Ok(self.contacts().into_pyobject(py)?.into_any().unbind());
        }
        let a = self.arrays(py)?;
        let groups = [
            ("t", &a.t),
            ("dcm", &a.dcm),
            ("dcm_ref", &a.dcm_ref),
            ("vrp", &a.vrp),
            ("ecmp", &a.ecmp),
            ("com", &a.com),
            ("com_velocity", &a.com_velocity),
            ("omega", &a.omega),
            ("omega_dot", &a.omega_dot),
        ];
        convert::csv_column(py, name, &groups, "trajectory")
    }

    /// A single column as an attribute too (`trajectory.dcm_x`).
    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        self.__getitem__(py, name).map_err(|_| {
            PyAttributeError::new_err(format!("'Trajectory' object has no attribute {name:?}"))
        })
    }

    /// Writes the command's CSV (a row per node) to `path`, replacing the file whole: a
    /// failure leaves what was there.
    fn to_csv(&self, path: PathBuf) -> PyResult<()> {
        let bytes = export::csv(&self.inner).map_err(|e| errors::output_error(e.to_string()))?;
        write_file(&path, bytes)
    }

    fn __len__(&self) -> usize {
        self.inner.nodes.len()
    }

    pub(crate) fn __repr__(&self) -> String {
        let r = &self.inner.report;
        let (first, last) = (
            &self.inner.nodes[0],
            &self.inner.nodes[self.inner.nodes.len() - 1],
        );
        format!(
            "Trajectory({} nodes over [{}, {}] s, {}, objective {:.6e}, {} iterations)",
            self.inner.nodes.len(),
            first.t,
            last.t,
            r.status,
            r.objective,
            r.iterations
        )
    }

    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let me = slf.get();
        let bytes = pickle::dump(&me.plan, &me.inner)?;
        let args = PyTuple::new(slf.py(), [PyBytes::new(slf.py(), &bytes)])?;
        Ok((slf.get_type().getattr("_from_state")?, args))
    }

    #[classmethod]
    fn _from_state(_cls: &Bound<'_, PyType>, state: &[u8]) -> PyResult<Self> {
        let (plan, inner): (_, planner::Trajectory) = pickle::load(state)?;
        // A corrupted pickle fails here, not later in `sample`.
        if let Some(why) = inner.inconsistency() {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "not a pickled dcm_planner object: {why}"
            )));
        }
        Ok(Self::new(inner, plan))
    }
}

/// Writes `bytes` to `path` as the command writes its outputs: the folder must exist; a
/// symbolic link is written through, a FIFO or device directly, a regular file replaced
/// atomically.
pub(crate) fn write_file(path: &std::path::Path, bytes: Vec<u8>) -> PyResult<()> {
    output::write("output", path, bytes).map_err(|e| errors::output_error(e.to_string()))
}

/// One foot's states, grouped: positions, yaws, their rates and accelerations, on the ground.
#[derive(Default)]
struct FootColumns {
    position: Vec<[f64; 3]>,
    yaw: Vec<f64>,
    velocity: Vec<[f64; 3]>,
    yaw_rate: Vec<f64>,
    acceleration: Vec<[f64; 3]>,
    yaw_acceleration: Vec<f64>,
    contact: Vec<bool>,
}

impl FootColumns {
    fn with_capacity(n: usize) -> Self {
        Self {
            position: Vec::with_capacity(n),
            yaw: Vec::with_capacity(n),
            velocity: Vec::with_capacity(n),
            yaw_rate: Vec::with_capacity(n),
            acceleration: Vec::with_capacity(n),
            yaw_acceleration: Vec::with_capacity(n),
            contact: Vec::with_capacity(n),
        }
    }

    fn push(&mut self, s: &planner::FootState) {
        self.position.push(s.position);
        self.yaw.push(s.yaw);
        self.velocity.push(s.velocity);
        self.yaw_rate.push(s.yaw_rate);
        self.acceleration.push(s.acceleration);
        self.yaw_acceleration.push(s.yaw_acceleration);
        self.contact.push(s.in_contact);
    }

    fn dict<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("position", convert::rows3(py, self.position)?)?;
        d.set_item("yaw", convert::column(py, self.yaw)?)?;
        d.set_item("velocity", convert::rows3(py, self.velocity)?)?;
        d.set_item("yaw_rate", convert::column(py, self.yaw_rate)?)?;
        d.set_item("acceleration", convert::rows3(py, self.acceleration)?)?;
        d.set_item(
            "yaw_acceleration",
            convert::column(py, self.yaw_acceleration)?,
        )?;
        d.set_item("contact", convert::flags(py, self.contact)?)?;
        Ok(d)
    }
}

/// One foot's state as a dict of floats, `(3,)` arrays and a bool.
fn foot_state<'py>(py: Python<'py>, s: &planner::FootState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let v3 = |v: [f64; 3]| numpy::PyArray1::from_vec(py, v.to_vec());
    d.set_item("position", v3(s.position))?;
    d.set_item("yaw", s.yaw)?;
    d.set_item("velocity", v3(s.velocity))?;
    d.set_item("yaw_rate", s.yaw_rate)?;
    d.set_item("acceleration", v3(s.acceleration))?;
    d.set_item("yaw_acceleration", s.yaw_acceleration)?;
    d.set_item("contact", s.in_contact)?;
    Ok(d)
}

/// Every foot of `feet` at `t` (a float or a 1-D array, as [`sample`]): a dict by foot name,
/// in the plan's order, of [`foot_state`]s or of arrays (without the GIL for many times).
pub(crate) fn feet<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    feet: &planner::SwingFeet,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match convert::times(t)? {
        convert::Times::One(t) => {
            for (f, name) in feet.names().enumerate() {
                d.set_item(name, foot_state(py, &feet.at(f, t))?)?;
            }
        }
        convert::Times::Many(ts) => {
            let columns = py.detach(|| {
                (0..feet.len())
                    .map(|f| {
                        let mut c = FootColumns::with_capacity(ts.len());
                        for &t in &ts {
                            c.push(&feet.at(f, t));
                        }
                        c
                    })
                    .collect::<Vec<_>>()
            });
            for (name, c) in feet.names().zip(columns) {
                d.set_item(name, c.dict(py)?)?;
            }
        }
    }
    Ok(d)
}
