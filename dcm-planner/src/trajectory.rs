//! The planned trajectory, node by node, with the CoM it implies.

use crate::ipopt::{LinearSolver, Status};
use crate::plan::Integrator;
use crate::reference::DcmReference;
use crate::swing::{FootState, SwingFeet};
use std::time::Duration;

/// One node `k` of the trajectory. At `k = N` the inputs and contacts repeat
/// those of `N − 1`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryNode {
    /// `t_k`.
    pub t: f64,
    /// `ξ_k`.
    pub dcm: [f64; 3],
    /// `ξ*(t_k)`.
    pub dcm_ref: [f64; 3],
    /// `ω_k`.
    pub omega: f64,
    /// `ω̇_k = u_k`.
    pub omega_dot: f64,
    /// `r_k`.
    pub vrp: [f64; 3],
    /// `e_k = r_k − (0, 0, g/(ω_k² − u_k))`.
    pub ecmp: [f64; 3],
    /// CoM `x(t_k)`.
    pub com: [f64; 3],
    /// `ẋ(t_k) = ω_k (ξ_k − x(t_k))`.
    pub com_velocity: [f64; 3],
    /// Names of the feet on the ground throughout interval `k`, sorted.
    pub contacts: Vec<String>,
}

/// The node's 3-vectors as nalgebra vectors, for controllers that do vector maths.
///
/// ```
/// # use dcm_planner::{Planner, scenarios};
/// let t = Planner::default().plan(&scenarios::standing_still()).unwrap();
/// let n = &t.nodes[3];
/// let lever = n.com_vector() - n.ecmp_vector();
/// assert!(lever.z > 0.5);
/// ```
impl TrajectoryNode {
    /// `ξ_k`.
    pub fn dcm_vector(&self) -> nalgebra::Vector3<f64> {
        self.dcm.into()
    }
    /// `ξ*(t_k)`.
    pub fn dcm_ref_vector(&self) -> nalgebra::Vector3<f64> {
        self.dcm_ref.into()
    }
    /// `r_k`.
    pub fn vrp_vector(&self) -> nalgebra::Vector3<f64> {
        self.vrp.into()
    }
    /// `e_k`.
    pub fn ecmp_vector(&self) -> nalgebra::Vector3<f64> {
        self.ecmp.into()
    }
    /// The CoM.
    pub fn com_vector(&self) -> nalgebra::Vector3<f64> {
        self.com.into()
    }
    /// The CoM's velocity.
    pub fn com_velocity_vector(&self) -> nalgebra::Vector3<f64> {
        self.com_velocity.into()
    }
}

/// How the solve went.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
pub struct SolveReport {
    /// Ipopt's final status.
    pub status: Status,
    /// Objective `H` at the solution.
    pub objective: f64,
    /// Ipopt iterations.
    pub iterations: usize,
    /// `N + 1`.
    pub nodes: usize,
    /// Validation and transcription.
    pub setup_time: Duration,
    /// Inside Ipopt (including callbacks).
    pub solve_time: Duration,
    /// In the NLP's callbacks.
    pub callback_time: Duration,
    /// The whole `plan` call.
    pub total_time: Duration,
    /// Largest violation found by the independent check.
    pub max_violation: f64,
    /// The linear solver whose solution this is.
    pub linear_solver: LinearSolver,
    /// The status of a native solve that failed as a linear-solver failure would, after
    /// which MUMPS solved the plan.
    pub fallback_from: Option<Status>,
}

/// A planned trajectory.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Nodes `k = 0..=N`.
    pub nodes: Vec<TrajectoryNode>,
    /// The solve's report.
    pub report: SolveReport,
    /// The integrator between nodes, for [`Trajectory::sample`].
    pub integrator: Integrator,
    /// The DCM reference `ξ*`, for [`Trajectory::sample`].
    pub reference: DcmReference,
    /// Every foot over the plan's whole horizon, for [`Trajectory::foot_at`].
    pub feet: SwingFeet,
}

/// Figures that tell whether a trajectory is plausible for a legged robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plausibility {
    /// `[min, max]` of `ω` over the nodes, 1/s.
    pub omega_range: [f64; 2],
    /// The largest `‖(x_k − e_k)_xy‖ / (x_k − e_k)_z` over `k = 0..N−1`: the friction
    /// coefficient the contact force needs, since it points from the eCMP to the CoM
    /// (infinite where the CoM is not above the eCMP).
    pub friction_ratio_max: f64,
    /// `[min, max]` of the CoM's height above the eCMP, which lies on the support, m.
    pub com_height_above_support: [f64; 2],
    /// With `integrator: euler`, the largest relative error of one Euler step against the
    /// continuous model on the planned inputs: `|f − (1 + δt (ω − ω̇/ω))| / f` with
    /// `f = (ω_k/ω_{k+1}) e^{ω_k δt + ω̇ δt²/2}` the DCM's exact growth over the interval
    /// (0 for the exact integrator).
    pub euler_model_error: f64,
}

/// Friction coefficients above this are beyond rubber soles on most floors.
pub(crate) const PLAUSIBLE_FRICTION: f64 = 1.0;
/// Pendulum frequencies outside this range (1/s) mean a CoM height far from a robot's
/// (`ω = √(g/z)`: 1 ↔ 9.8 m, 20 ↔ 2.5 cm).
pub(crate) const PLAUSIBLE_OMEGA: [f64; 2] = [1.0, 20.0];
/// CoM heights above the support (m) outside this range are not a legged robot's.
pub(crate) const PLAUSIBLE_COM_HEIGHT: [f64; 2] = [0.05, 3.0];
/// Above this [`Plausibility::euler_model_error`] a robot, whose DCM follows the continuous
/// model, may not track the Euler plan: in simulation, walks at `sampling_time: 0.2` (an
/// error of 21 %) fell in 11 of 20 random plans with replanning, and none at 0.15 (14 %) or
/// below; the paper's 0.1 s is 7 %. With `integrator: exact` none fell.
pub(crate) const PLAUSIBLE_EULER_ERROR: f64 = 0.15;

impl Plausibility {
    /// What looks implausible, and why; empty when nothing does.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let [wl, wh] = self.omega_range;
        if wl < PLAUSIBLE_OMEGA[0] || wh > PLAUSIBLE_OMEGA[1] {
            out.push(format!(
                "ω ranges over [{wl:.3}, {wh:.3}] 1/s, outside [{}, {}]: ω = √(g/z) there means a CoM height no robot has (bound it with limits.omega)",
                PLAUSIBLE_OMEGA[0], PLAUSIBLE_OMEGA[1]
            ));
        }
        if self.friction_ratio_max.is_nan() || self.friction_ratio_max > PLAUSIBLE_FRICTION {
            out.push(format!(
                "the contact force needs a friction coefficient of {:.2} (above {PLAUSIBLE_FRICTION}): the feet would slip",
                self.friction_ratio_max
            ));
        }
        let [hl, hh] = self.com_height_above_support;
        if hl < PLAUSIBLE_COM_HEIGHT[0] || hh > PLAUSIBLE_COM_HEIGHT[1] {
            out.push(format!(
                "the CoM stands [{hl:.3}, {hh:.3}] m above the support, outside [{}, {}] m",
                PLAUSIBLE_COM_HEIGHT[0], PLAUSIBLE_COM_HEIGHT[1]
            ));
        }
        if self.euler_model_error > PLAUSIBLE_EULER_ERROR {
            out.push(format!(
                "each Euler step misses the continuous model's DCM growth by up to {:.0} % (above {:.0} %): a robot may not follow this plan; use `integrator: exact` or a shorter sampling_time",
                100.0 * self.euler_model_error,
                100.0 * PLAUSIBLE_EULER_ERROR
            ));
        }
        out
    }
}

/// Fewest sub-steps per interval for the CoM.
const COM_MIN_SUBSTEPS: usize = 64;
/// Largest `ω·h` of a sub-step: with `ω` frozen at the sub-step's midpoint the error is
/// second order in `h·ω̇`, about 1e-8 m for walking plans (the dense output must hold 1e-6).
const COM_MAX_OMEGA_STEP: f64 = 0.02;
/// Cap on sub-steps per interval (reached only at `ω·δt` above 2e3, where the scheme stays
/// stable and the CoM simply follows the DCM).
const COM_MAX_SUBSTEPS: usize = 100_000;

/// Integrates `ẋ = ω(ξ − x)` from `x(t₀) = com0` with `ξ`, `ω` linear between nodes.
///
/// Each sub-step solves the equation exactly for `ξ` linear and `ω` frozen at the
/// sub-step's midpoint, `x(h) = x₀ e^{−ωh} + a (1 − e^{−ωh}) + b (h − (1 − e^{−ωh})/ω)`,
/// so the scheme is stable for any `ω·δt` (an explicit Runge–Kutta step is not once
/// `ω·δt` passes ~2.8) and the result stays finite and between the DCM's values.
pub fn integrate_com(
    times: &[f64],
    dcm: &[[f64; 3]],
    omega: &[f64],
    com0: [f64; 3],
) -> Vec<[f64; 3]> {
    let mut com = Vec::with_capacity(times.len());
    let mut x = com0;
    com.push(x);
    for k in 0..times.len().saturating_sub(1) {
        x = com_step(
            [times[k], times[k + 1]],
            [dcm[k], dcm[k + 1]],
            [omega[k], omega[k + 1]],
            x,
        );
        com.push(x);
    }
    com
}

/// `out = node.clone()`, reusing `out`'s contact names (a derived `clone_from` would not).
fn copy_node(node: &TrajectoryNode, out: &mut TrajectoryNode) {
    let TrajectoryNode {
        t,
        dcm,
        dcm_ref,
        omega,
        omega_dot,
        vrp,
        ecmp,
        com,
        com_velocity,
        contacts,
    } = node;
    (out.t, out.dcm, out.dcm_ref, out.omega, out.omega_dot) =
        (*t, *dcm, *dcm_ref, *omega, *omega_dot);
    (out.vrp, out.ecmp, out.com, out.com_velocity) = (*vrp, *ecmp, *com, *com_velocity);
    out.contacts.clone_from(contacts);
}

/// One interval of [`integrate_com`]: the CoM at `times[1]` from `x` at `times[0]`.
fn com_step(times: [f64; 2], dcm: [[f64; 3]; 2], omega: [f64; 2], mut x: [f64; 3]) -> [f64; 3] {
    let dt = times[1] - times[0];
    let stiffness = omega[0].abs().max(omega[1].abs()) * dt;
    let steps = ((stiffness / COM_MAX_OMEGA_STEP).ceil() as usize)
        .clamp(COM_MIN_SUBSTEPS, COM_MAX_SUBSTEPS);
    let h = dt / steps as f64;
    let slope: [f64; 3] = std::array::from_fn(|i| (dcm[1][i] - dcm[0][i]) / dt);
    for j in 0..steps {
        let s = j as f64 * h;
        let w = omega[0] + (s + h / 2.0) / dt * (omega[1] - omega[0]);
        let decayed = -(-w * h).exp_m1(); // 1 − e^{−ωh}, exact for small ωh
        x = std::array::from_fn(|i| {
            let a = dcm[0][i] + slope[i] * s;
            x[i] * (1.0 - decayed) + a * decayed + slope[i] * (h - decayed / w)
        });
    }
    x
}

impl Trajectory {
    /// The state at any time `t`: between nodes `t_k ≤ t < t_{k+1}`
    /// (`τ = t − t_k`) the transcription's own model with the inputs held — `r = r_k`,
    /// `ω̇ = u_k`, `e = e_k`, `ω(t) = ω_k + τ u_k`, and `ξ` linear between `ξ_k` and
    /// `ξ_{k+1}` (Euler) or `ξ(t) = r_k + (ξ_k − r_k)(ω_k/ω(t)) exp(ω_k τ + u_k τ²/2)`
    /// (exact); the CoM integrated from node `k` as the nodes' is, `ẋ = ω(ξ − x)` with `ξ`
    /// and `ω` linear, and its velocity `ω(t)(ξ(t) − x(t))`; the contacts of interval `k`.
    /// At a node it is the node; before `t₀` node 0 and after `t_N` node `N`. A NaN `t`
    /// is no time at all: every number of the node is NaN, and it has no contacts.
    pub fn sample(&self, t: f64) -> TrajectoryNode {
        let mut node = self.nodes[0].clone();
        self.sample_into(t, &mut node);
        node
    }

    /// [`Trajectory::sample`] into `out`, reusing its storage: no allocation once `out` has
    /// held a node with as many contacts (a control loop sampling at every tick).
    pub fn sample_into(&self, t: f64, out: &mut TrajectoryNode) {
        let nodes = &self.nodes;
        let last = nodes.len() - 1;
        if t.is_nan() {
            *out = TrajectoryNode {
                t,
                dcm: [f64::NAN; 3],
                dcm_ref: [f64::NAN; 3],
                omega: f64::NAN,
                omega_dot: f64::NAN,
                vrp: [f64::NAN; 3],
                ecmp: [f64::NAN; 3],
                com: [f64::NAN; 3],
                com_velocity: [f64::NAN; 3],
                contacts: Vec::new(),
            };
            return;
        }
        if last == 0 || t <= nodes[0].t {
            copy_node(&nodes[0], out);
            return;
        }
        if t >= nodes[last].t {
            copy_node(&nodes[last], out);
            return;
        }
        let k = nodes.partition_point(|n| n.t <= t) - 1;
        let (a, b) = (&nodes[k], &nodes[k + 1]);
        let tau = t - a.t;
        // Within round-off of a node (`t₀ + j/rate` against `t₀ + k·δt`): that node, so that
        // its contacts are the ones of the interval that starts there.
        for node in [a, b] {
            if (node.t - t).abs() <= 1e-9 {
                copy_node(node, out);
                out.t = t;
                return;
            }
        }
        let u = a.omega_dot;
        let omega = a.omega + tau * u;
        let dcm = self.dcm_between(k, tau);
        // The CoM from node k to t, with ξ and ω linear between nodes k and k + 1 as the
        // nodes' own CoM: the same integrator over the part of the interval.
        let s = tau / (b.t - a.t);
        let dcm_linear: [f64; 3] = std::array::from_fn(|i| a.dcm[i] + s * (b.dcm[i] - a.dcm[i]));
        let omega_linear = a.omega + s * (b.omega - a.omega);
        let com = com_step(
            [a.t, t],
            [a.dcm, dcm_linear],
            [a.omega, omega_linear],
            a.com,
        );
        out.t = t;
        out.dcm = dcm;
        out.dcm_ref = self.reference.position(t);
        out.omega = omega;
        out.omega_dot = u;
        out.vrp = a.vrp;
        out.ecmp = a.ecmp;
        out.com = com;
        out.com_velocity = std::array::from_fn(|i| omega * (dcm[i] - com[i]));
        out.contacts.clone_from(&a.contacts);
    }

    /// The DCM `τ` after node `k` (`0 ≤ τ < δt`), by the transcription's own model.
    fn dcm_between(&self, k: usize, tau: f64) -> [f64; 3] {
        let (a, b) = (&self.nodes[k], &self.nodes[k + 1]);
        match self.integrator {
            Integrator::Euler => {
                let s = tau / (b.t - a.t);
                std::array::from_fn(|i| a.dcm[i] + s * (b.dcm[i] - a.dcm[i]))
            }
            Integrator::Exact => {
                let omega = a.omega + tau * a.omega_dot;
                let growth =
                    (a.omega / omega) * (a.omega * tau + 0.5 * a.omega_dot * tau * tau).exp();
                std::array::from_fn(|i| a.vrp[i] + (a.dcm[i] - a.vrp[i]) * growth)
            }
        }
    }

    /// The time derivative of the dense output's DCM at `t`: the slope
    /// `(ξ_{k+1} − ξ_k)/δt` of the line between nodes (Euler), or
    /// `(ω(t) − u_k/ω(t))(ξ(t) − r_k)` (exact), on the interval that starts at or before `t`;
    /// zero after `t_N`, where the output holds node `N`. A controller that feeds it forward
    /// steers the robot through the plan's own nodes whichever integrator made them.
    pub fn dcm_rate(&self, t: f64) -> [f64; 3] {
        let nodes = &self.nodes;
        let last = nodes.len() - 1;
        if t.is_nan() {
            return [f64::NAN; 3];
        }
        if last == 0 || t >= nodes[last].t - 1e-9 {
            return [0.0; 3];
        }
        // The interval starting at the node at or before `t` (within the same round-off
        // `sample` snaps by), interval 0 before `t₀`.
        let k = (nodes.partition_point(|n| n.t <= t + 1e-9).max(1) - 1).min(last - 1);
        let (a, b) = (&nodes[k], &nodes[k + 1]);
        match self.integrator {
            Integrator::Euler => std::array::from_fn(|i| (b.dcm[i] - a.dcm[i]) / (b.t - a.t)),
            Integrator::Exact => {
                let tau = (t - a.t).max(0.0);
                let dcm = self.dcm_between(k, tau);
                let w = a.omega + tau * a.omega_dot;
                std::array::from_fn(|i| (w - a.omega_dot / w) * (dcm[i] - a.vrp[i]))
            }
        }
    }

    /// Why this trajectory could not have come from a solve (no node, node times not finite
    /// and increasing, a number not finite, a reference that is no spline), if it could not:
    /// for a trajectory read back from bytes (a pickle), before it is sampled.
    pub fn inconsistency(&self) -> Option<String> {
        if self.nodes.is_empty() {
            return Some("the trajectory has no node".into());
        }
        if self.nodes.iter().any(|n| !n.t.is_finite())
            || self.nodes.windows(2).any(|w| w[0].t >= w[1].t)
        {
            return Some("the trajectory's node times are not finite and increasing".into());
        }
        for (k, n) in self.nodes.iter().enumerate() {
            let numbers = [n.dcm, n.dcm_ref, n.vrp, n.ecmp, n.com, n.com_velocity];
            let finite = numbers
                .iter()
                .flatten()
                .chain([&n.omega, &n.omega_dot, &n.t]);
            if !finite.into_iter().all(|v| v.is_finite()) {
                return Some(format!("node {k} holds a number that is not finite"));
            }
        }
        self.reference.inconsistency()
    }

    /// The state of foot `foot` (in the plan's order of feet: [`Trajectory::foot_name`]) at
    /// `t`: at its contact and at rest on the ground, swinging between contacts. No allocation.
    ///
    /// # Panics
    /// If `foot` is not below [`Trajectory::foot_count`].
    pub fn foot_at(&self, foot: usize, t: f64) -> FootState {
        self.feet.at(foot, t)
    }

    /// How many feet the plan has.
    pub fn foot_count(&self) -> usize {
        self.feet.len()
    }

    /// The name of foot `foot` (`None` past the last).
    pub fn foot_name(&self, foot: usize) -> Option<&str> {
        self.feet.name(foot)
    }

    /// The plausibility figures of the trajectory.
    pub fn plausibility(&self) -> Plausibility {
        let fold = |values: &mut dyn Iterator<Item = f64>| {
            values.fold([f64::INFINITY, f64::NEG_INFINITY], |[l, h], v| {
                [l.min(v), h.max(v)]
            })
        };
        let inputs = &self.nodes[..self.nodes.len().saturating_sub(1)];
        let friction_ratio_max = inputs
            .iter()
            .map(|n| {
                let d: [f64; 3] = std::array::from_fn(|i| n.com[i] - n.ecmp[i]);
                if d[2] > 0.0 {
                    d[0].hypot(d[1]) / d[2]
                } else {
                    f64::INFINITY
                }
            })
            .fold(0.0, f64::max);
        let euler_model_error = match self.integrator {
            Integrator::Exact => 0.0,
            Integrator::Euler => self
                .nodes
                .windows(2)
                .map(|w| {
                    let (a, dt) = (&w[0], w[1].t - w[0].t);
                    let next = a.omega + dt * a.omega_dot;
                    let exact =
                        (a.omega / next) * (a.omega * dt + 0.5 * a.omega_dot * dt * dt).exp();
                    let euler = 1.0 + dt * (a.omega - a.omega_dot / a.omega);
                    ((exact - euler) / exact).abs()
                })
                .fold(0.0, f64::max),
        };
        Plausibility {
            omega_range: fold(&mut self.nodes.iter().map(|n| n.omega)),
            friction_ratio_max,
            com_height_above_support: fold(&mut inputs.iter().map(|n| n.com[2] - n.ecmp[2])),
            euler_model_error,
        }
    }
}
