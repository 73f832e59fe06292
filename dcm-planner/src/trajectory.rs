//! The planned trajectory, node by node, with the CoM it implies.

use crate::ipopt::Status;
use crate::plan::Plan;
use crate::planner::Transcription;
use std::time::Duration;

/// One node `k` of the trajectory (spec §3). At `k = N` the inputs and contacts repeat
/// those of `N − 1`.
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
    /// Names of the feet in contact at `t_k`, sorted.
    pub contacts: Vec<String>,
}

/// How the solve went.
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
}

/// A planned trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Nodes `k = 0..=N`.
    pub nodes: Vec<TrajectoryNode>,
    /// The solve's report.
    pub report: SolveReport,
}

/// RK4 sub-steps per interval for the CoM: with `ω δt ≤ 1` the error is far below 1e-9 m.
const COM_SUBSTEPS: usize = 64;

/// Integrates `ẋ = ω(ξ − x)` from `x(t₀) = com0` with `ξ`, `ω` linear between nodes.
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
        let dt = times[k + 1] - times[k];
        let h = dt / COM_SUBSTEPS as f64;
        let f = |s: f64, x: [f64; 3]| -> [f64; 3] {
            let a = s / dt;
            let w = omega[k] + a * (omega[k + 1] - omega[k]);
            std::array::from_fn(|i| w * (dcm[k][i] + a * (dcm[k + 1][i] - dcm[k][i]) - x[i]))
        };
        for j in 0..COM_SUBSTEPS {
            let s = j as f64 * h;
            let k1 = f(s, x);
            let k2 = f(s + h / 2.0, std::array::from_fn(|i| x[i] + h / 2.0 * k1[i]));
            let k3 = f(s + h / 2.0, std::array::from_fn(|i| x[i] + h / 2.0 * k2[i]));
            let k4 = f(s + h, std::array::from_fn(|i| x[i] + h * k3[i]));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        com.push(x);
    }
    com
}

impl Trajectory {
    /// Reads the trajectory out of an NLP solution `x`.
    pub fn from_solution(plan: &Plan, t: &Transcription, x: &[f64], report: SolveReport) -> Self {
        let (l, n) = (t.layout, t.grid.intervals);
        let times: Vec<f64> = (0..=n).map(|k| t.grid.time(k)).collect();
        let dcm: Vec<[f64; 3]> = (0..=n)
            .map(|k| [x[l.dcm(k)], x[l.dcm(k) + 1], x[l.dcm(k) + 2]])
            .collect();
        let omega: Vec<f64> = (0..=n).map(|k| x[l.omega(k)]).collect();
        let com = integrate_com(&times, &dcm, &omega, plan.initial_dcm().expect("validated"));
        let nodes = (0..=n)
            .map(|k| {
                let ki = k.min(n - 1);
                let u = x[l.omega_dot(ki)];
                let vrp = [x[l.vrp(ki)], x[l.vrp(ki) + 1], x[l.vrp(ki) + 2]];
                let w_in = omega[ki];
                let ecmp = [vrp[0], vrp[1], vrp[2] - plan.gravity / (w_in * w_in - u)];
                let contacts = plan
                    .active_contacts(times[ki])
                    .iter()
                    .map(|(name, _)| name.to_string())
                    .collect();
                TrajectoryNode {
                    t: times[k],
                    dcm: dcm[k],
                    dcm_ref: t.reference_at_nodes[k],
                    omega: omega[k],
                    omega_dot: u,
                    vrp,
                    ecmp,
                    com: com[k],
                    com_velocity: std::array::from_fn(|i| omega[k] * (dcm[k][i] - com[k][i])),
                    contacts,
                }
            })
            .collect();
        Self { nodes, report }
    }
}
