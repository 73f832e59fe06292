//! The planner in a control loop (spec §8): every bundled scenario walks upright with and
//! without replanning; the applied eCMP stays in the support and the force in its limits;
//! the rows re-integrate to themselves.

use dcm_planner::geometry::SupportRegion;
use dcm_planner::simulation::{FORCE_LIMIT, SimulationSettings, simulate};
use dcm_planner::{Planner, scenarios};

#[test]
fn every_bundled_scenario_stays_upright_with_and_without_replanning() {
    let mut plans = scenarios::all_feasible();
    let trot = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/plans/quadruped_trot.yaml");
    plans.push((
        "quadruped trot",
        dcm_planner::plan_file::load(&trot, 20_001).unwrap(),
    ));
    for (name, plan) in plans {
        for replan in [true, false] {
            // The 30-step walk at a lower control rate, to keep the suite short.
            let control_rate = if name == "long walk" { 200.0 } else { 1000.0 };
            let settings = SimulationSettings {
                replan,
                control_rate,
                ..SimulationSettings::default()
            };
            let sim = simulate(Planner::default(), &plan, &settings).unwrap();
            assert!(!sim.fell, "{name}, replan {replan}");
            assert!(
                sim.max_dcm_error < 0.025,
                "{name}, replan {replan}: DCM error {}",
                sim.max_dcm_error
            );
            assert_eq!(sim.replans > 0, replan, "{name}");
            let g = plan.gravity;
            for (j, row) in sim.rows.iter().enumerate() {
                // The applied eCMP in the support of the contacts on the ground at t_j.
                let grid = plan.grid().unwrap();
                let soles: Vec<Vec<[f64; 3]>> = plan
                    .feet
                    .iter()
                    .flat_map(|f| f.contacts.iter().map(move |c| (f, c)))
                    .filter(|(f, _)| row.contacts.contains(&f.name))
                    .filter(|(_, c)| {
                        (c.activation <= row.t + 1e-9 && row.t < c.deactivation - 1e-9)
                            || (row.t >= grid.end - 1e-9 && c.deactivation >= grid.end - 1e-9)
                    })
                    .map(|(f, c)| c.sole_corners(f.sole.as_ref().unwrap_or(&plan.sole)))
                    .collect();
                let region = SupportRegion::from_soles(&soles).unwrap();
                assert!(
                    region.violation(row.ecmp.into()) <= 1e-7,
                    "{name} row {j}: {:?}",
                    row.ecmp
                );
                let push = row.lambda * (row.com.z - row.ecmp.z);
                assert!(
                    (-1e-9..=FORCE_LIMIT * g + 1e-9).contains(&push),
                    "{name} row {j}: {push}"
                );
            }
            // Row j + 1 is the exact solution of ẍ = λ_j (x − e_j) − g ẑ from row j (no pushes).
            for w in sim.rows.windows(2).step_by(97) {
                let (a, b) = (&w[0], &w[1]);
                let dt = b.t - a.t;
                let s = a.lambda.sqrt();
                for i in 0..3 {
                    let c = if i == 2 { -g } else { 0.0 };
                    let (y0, v0) = (a.com[i] - a.ecmp[i], a.com_velocity[i]);
                    let (y, v) = if a.lambda > 0.0 {
                        let p = -c / a.lambda;
                        (
                            p + (y0 - p) * (s * dt).cosh() + v0 * (s * dt).sinh() / s,
                            (y0 - p) * s * (s * dt).sinh() + v0 * (s * dt).cosh(),
                        )
                    } else {
                        (y0 + v0 * dt + 0.5 * c * dt * dt, v0 + c * dt)
                    };
                    assert!(
                        (b.com[i] - a.ecmp[i] - y).abs() <= 1e-6
                            && (b.com_velocity[i] - v).abs() <= 1e-6,
                        "{name}"
                    );
                }
            }
        }
    }
}

#[test]
fn with_the_planner_in_the_loop_the_robot_recovers_larger_pushes() {
    // The paper's stairs pushed forward at mid single support (1.0 s, and 1.9 s for the
    // second step), with either integrator: same controller and gains, only the replanning
    // differs. The largest pushes recovered (`examples/push_sweep.rs`, steps of 0.01 m/s) are
    // Euler 0.29 / 0.24 at 1.0 s and 0.51 / 0.47 at 1.9 s, exact 0.29 / 0.20 at 1.0 s (with /
    // without replanning); the pushes below keep at least 0.02 m/s from those limits.
    let recovered = |plan: &dcm_planner::plan::Plan, t: f64, v: f64, replan: bool| -> bool {
        let settings = SimulationSettings {
            replan,
            pushes: vec![dcm_planner::simulation::Push {
                t,
                velocity: nalgebra::Vector3::new(v, 0.0, 0.0),
            }],
            ..SimulationSettings::default()
        };
        !simulate(Planner::default(), plan, &settings).unwrap().fell
    };
    let euler = scenarios::paper_stairs();
    assert_eq!(euler.integrator, dcm_planner::plan::Integrator::Euler);
    let mut exact = euler.clone();
    exact.integrator = dcm_planner::plan::Integrator::Exact;
    for (name, plan, t, small, large) in [
        ("euler", &euler, 1.0, 0.22, 0.27),
        ("euler", &euler, 1.9, 0.42, 0.49),
        ("exact", &exact, 1.0, 0.17, 0.26),
    ] {
        // Both pushes recovered with the planner in the loop; tracking the first plan only
        // recovers the small one and not the large one.
        for v in [small, large] {
            assert!(
                recovered(plan, t, v, true),
                "{name}: {v} m/s at {t} s, replanning"
            );
        }
        assert!(
            recovered(plan, t, small, false),
            "{name}: {small} m/s at {t} s"
        );
        assert!(
            !recovered(plan, t, large, false),
            "{name}: {large} m/s at {t} s"
        );
    }
}
