//! What the push sweeps share: a checked pushed run, and the largest push recovered.

use dcm_planner::Planner;
use dcm_planner::geometry::{SupportRegion, gap_along, widest_gap};
use dcm_planner::plan::Plan;
use dcm_planner::simulation::{Push, Simulation, SimulationSettings, simulate};
use nalgebra::Vector3;
use std::collections::HashMap;

/// The clearance rows hold to the solver's constraint tolerance (measured: 9.3e-9 m short of
/// 0.02 on the stairs pushed sideways).
const CLEARANCE_TOLERANCE: f64 = 1e-7;

/// `plan` with its contacts where and when the run's summary says they landed.
fn landed(plan: &Plan, sim: &Simulation) -> Plan {
    let mut landed = plan.clone();
    for (id, f) in plan.contact_ids().into_iter().zip(&sim.footholds) {
        let c = plan.contact(id);
        let d =
            c.frame_displacement([f.position[0] - c.position[0], f.position[1] - c.position[1]]);
        assert!(
            plan.adjustment_box(id).excess(d) <= 1e-9,
            "{f:?} outside its box"
        );
        let l = &mut landed.feet[id.foot].contacts[id.index];
        (l.position, l.activation, l.deactivation) = (f.position, f.activation, f.deactivation);
    }
    landed
}

/// Every foothold inside its box and every row's applied eCMP inside the support of the
/// contacts on the ground then, as landed (places and times), to 1e-9 m; the soles of two
/// feet on the ground together at least `min(gap_written, clearance)` apart along the axis
/// separating them as written, to 1e-7 m. Panics otherwise. Returns the smallest gap between
/// two soles on the ground together and the longest step, as landed (m).
pub fn check_landing(plan: &Plan, sim: &Simulation) -> (f64, f64) {
    let landed = landed(plan, sim);
    let clearance = plan.step_adjustment_or_default().clearance;
    let mut closest = f64::INFINITY;
    for (a, b, _) in plan.contacts_together() {
        let (n, written) = widest_gap(&plan.footprint(a), &plan.footprint(b));
        let gap = gap_along(&landed.footprint(a), &landed.footprint(b), n);
        assert!(
            gap >= written.min(clearance) - CLEARANCE_TOLERANCE,
            "{} and {}: {gap} m apart, {written} m as written",
            plan.contact_field(a),
            plan.contact_field(b)
        );
        closest = closest.min(widest_gap(&landed.footprint(a), &landed.footprint(b)).1);
    }
    let longest = landed
        .feet
        .iter()
        .flat_map(|foot| {
            foot.contacts.windows(2).map(|w| {
                (w[1].position[0] - w[0].position[0]).hypot(w[1].position[1] - w[0].position[1])
            })
        })
        .fold(0.0, f64::max);
    let end = plan.grid().expect("valid").end;
    let ids = landed.contact_ids();
    let mut supports: HashMap<Vec<usize>, SupportRegion> = HashMap::new();
    for row in &sim.rows {
        let t = row.t.min(end - 1e-6);
        let on: Vec<usize> = (0..ids.len())
            .filter(|&i| landed.contact(ids[i]).is_active_at(t))
            .collect();
        let support = supports.entry(on.clone()).or_insert_with(|| {
            let soles: Vec<Vec<[f64; 3]>> = on
                .iter()
                .map(|&i| {
                    let sole = landed
                        .support_sole(&landed.feet[ids[i].foot])
                        .expect("valid");
                    landed.contact(ids[i]).sole_corners(&sole)
                })
                .collect();
            SupportRegion::from_soles(&soles).expect("soles with area")
        });
        let outside = support.violation(row.ecmp.into());
        assert!(
            outside <= 1e-9,
            "t = {}: the eCMP {outside} m outside",
            row.t
        );
    }
    (closest, longest)
}

/// The walk of `plan` pushed by `v` m/s along `direction` at `t`, replanning over a 2 s
/// window (with step adjustment if `adjust`), checked by [`check_landing`].
pub fn run(plan: &Plan, t: f64, direction: Vector3<f64>, v: f64, adjust: bool) -> Simulation {
    let mut settings = SimulationSettings::default();
    settings.pushes = vec![Push {
        t,
        velocity: direction * v,
    }];
    settings.replan_horizon = Some(2.0);
    settings.step_adjustment = adjust;
    let sim = simulate(Planner::default(), plan, &settings).expect("a valid plan");
    check_landing(plan, &sim);
    sim
}

/// The largest push recovered (every coarser step below it recovered too: 0.05 m/s steps
/// until the first fall, then 0.01 m/s from the last recovered), and its run.
pub fn largest(plan: &Plan, t: f64, direction: Vector3<f64>, adjust: bool) -> (f64, Simulation) {
    let mut best = (0.0, run(plan, t, direction, 0.0, adjust));
    for step in [0.05, 0.01] {
        let mut v = best.0;
        loop {
            v += step;
            let sim = run(plan, t, direction, v, adjust);
            if sim.fell || v > 5.0 {
                break;
            }
            best = (v, sim);
        }
    }
    best
}

/// How far the footholds of an unpushed run with step adjustment landed from where they were
/// written: in place (m) and in time (s).
pub fn unpushed_moves(plan: &Plan) -> (f64, f64) {
    let sim = run(plan, 1.0, Vector3::x(), 0.0, true);
    assert!(!sim.fell, "unpushed, the robot fell");
    sim.footholds
        .iter()
        .zip(plan.contacts())
        .fold((0.0, 0.0), |(d, s), (f, (_, c))| {
            let moved = (0..3).map(|i| (f.position[i] - c.position[i]).abs());
            (
                moved.fold(d, f64::max),
                s.max((f.activation - c.activation).abs())
                    .max((f.deactivation - c.deactivation).abs()),
            )
        })
}

/// Whether the case `name label` runs: all do, unless `SWEEP_CASE` names one.
pub fn selected(name: &str, label: &str) -> bool {
    std::env::var("SWEEP_CASE").map_or(true, |only| only == format!("{name} {label}"))
}
