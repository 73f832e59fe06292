//! Dense output: the trajectory between its nodes follows its own transcription.

use dcm_planner::plan::Integrator;
use dcm_planner::{Planner, Trajectory, scenarios};

fn planned(integrator: Integrator) -> Trajectory {
    let mut plan = scenarios::paper_stairs();
    plan.integrator = integrator;
    Planner::default().plan(&plan).unwrap()
}

#[test]
fn samples_at_the_nodes_are_the_nodes() {
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let t = planned(integrator);
        for node in &t.nodes {
            let s = t.sample(node.t);
            assert_eq!(s.contacts, node.contacts);
            for (a, b) in s
                .dcm
                .iter()
                .chain(&s.com)
                .chain(&s.vrp)
                .chain(&s.dcm_ref)
                .zip(
                    node.dcm
                        .iter()
                        .chain(&node.com)
                        .chain(&node.vrp)
                        .chain(&node.dcm_ref),
                )
            {
                assert!((a - b).abs() <= 1e-12, "{integrator:?} at {}", node.t);
            }
            assert!((s.omega - node.omega).abs() <= 1e-12);
        }
        // Before t₀ and after t_N the ends hold.
        let last = t.nodes.last().unwrap();
        assert_eq!(t.sample(last.t + 1.0).dcm, last.dcm);
        assert_eq!(t.sample(-1.0).dcm, t.nodes[0].dcm);
    }
}

/// Times inside intervals, away from the nodes.
fn inside(t: &Trajectory) -> Vec<f64> {
    let mut out = Vec::new();
    for w in t.nodes.windows(2) {
        for f in [0.137, 0.5, 0.861] {
            out.push(w[0].t + f * (w[1].t - w[0].t));
        }
    }
    out
}

#[test]
fn the_exact_integrator_between_nodes_solves_the_dcm_dynamics() {
    let t = planned(Integrator::Exact);
    let mut worst = 0.0f64;
    for time in inside(&t) {
        let s = t.sample(time);
        // ξ̇ by central differences, Richardson-extrapolated (error O(h⁴)).
        let d = |h: f64| -> [f64; 3] {
            let (p, m) = (t.sample(time + h).dcm, t.sample(time - h).dcm);
            std::array::from_fn(|i| (p[i] - m[i]) / (2.0 * h))
        };
        let (d1, d2) = (d(1e-4), d(5e-5));
        for i in 0..3 {
            let derivative = (4.0 * d2[i] - d1[i]) / 3.0;
            let model = (s.omega - s.omega_dot / s.omega) * (s.dcm[i] - s.vrp[i]);
            worst = worst.max((derivative - model).abs());
        }
        // Inputs held, ω linear.
        let k = t.nodes.partition_point(|n| n.t <= time) - 1;
        let a = &t.nodes[k];
        assert_eq!((s.vrp, s.ecmp, s.omega_dot), (a.vrp, a.ecmp, a.omega_dot));
        assert!((s.omega - (a.omega + (time - a.t) * a.omega_dot)).abs() <= 1e-12);
    }
    assert!(worst <= 1e-9, "ODE residual {worst:e}");
    // And the end of an interval meets the next node (the defect the NLP closed).
    for w in t.nodes.windows(2) {
        let s = t.sample(w[1].t - 1e-7);
        for i in 0..3 {
            assert!((s.dcm[i] - w[1].dcm[i]).abs() < 1e-6);
        }
    }
}

#[test]
fn the_euler_integrator_between_nodes_interpolates_the_dcm() {
    let t = planned(Integrator::Euler);
    for time in inside(&t) {
        let s = t.sample(time);
        let k = t.nodes.partition_point(|n| n.t <= time) - 1;
        let (a, b) = (&t.nodes[k], &t.nodes[k + 1]);
        let f = (time - a.t) / (b.t - a.t);
        for i in 0..3 {
            assert!((s.dcm[i] - (a.dcm[i] + f * (b.dcm[i] - a.dcm[i]))).abs() <= 1e-12);
            assert!((s.com_velocity[i] - s.omega * (s.dcm[i] - s.com[i])).abs() <= 1e-12);
        }
        assert_eq!(s.contacts, a.contacts);
        // The CoM moves on towards the next node's.
        let near = t.sample(b.t - 1e-7);
        assert!((near.com[0] - b.com[0]).abs() < 1e-7);
    }
}

#[test]
fn the_dcm_rate_is_the_dense_outputs_own_derivative() {
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let t = planned(integrator);
        let mut worst = 0.0f64;
        for time in inside(&t) {
            let rate = t.dcm_rate(time);
            let (p, m) = (t.sample(time + 1e-5).dcm, t.sample(time - 1e-5).dcm);
            for i in 0..3 {
                // Central differences: exact for the Euler line, O(h²) for the exact curve.
                worst = worst.max((rate[i] - (p[i] - m[i]) / 2e-5).abs());
            }
        }
        assert!(worst <= 1e-6, "{integrator:?}: {worst:e}");
        // At a node, the interval that starts there (within the round-off `sample` snaps
        // by): for Euler the slope to the next node, which differs from the last interval's.
        for k in [0, 7, t.nodes.len() - 2] {
            let (a, b) = (&t.nodes[k], &t.nodes[k + 1]);
            let rate = t.dcm_rate(a.t - 1e-10);
            let slope = (b.dcm[0] - a.dcm[0]) / (b.t - a.t);
            match integrator {
                Integrator::Euler => assert!((rate[0] - slope).abs() <= 1e-12),
                Integrator::Exact => {
                    let model = (a.omega - a.omega_dot / a.omega) * (a.dcm[0] - a.vrp[0]);
                    assert!((rate[0] - model).abs() <= 1e-9);
                }
                other => panic!("no check for {other:?}"),
            }
        }
        // After the end the output holds node N.
        let last = t.nodes.last().unwrap();
        assert_eq!(t.dcm_rate(last.t), [0.0; 3]);
        assert_eq!(t.dcm_rate(last.t + 1.0), [0.0; 3]);
    }
}

#[test]
fn sampling_into_a_node_is_sampling_and_reuses_its_storage() {
    for integrator in [Integrator::Euler, Integrator::Exact] {
        let t = planned(integrator);
        let mut out = t.sample(0.0);
        let mut buffers = None;
        for j in 0..=4500 {
            let time = -0.2 + j as f64 * 1e-3;
            t.sample_into(time, &mut out);
            assert_eq!(out, t.sample(time), "{integrator:?} at {time}");
            // With as many contacts as before, the same buffers hold them.
            let now = (out.contacts.len(), out.contacts.as_ptr());
            if let Some((len, ptr)) = buffers
                && len == now.0
            {
                assert_eq!(ptr, now.1, "{integrator:?} at {time}: reallocated");
            }
            buffers = Some(now);
        }
    }
}
