//! What users put in: an external DCM reference and bounds on ω, honoured by the
//! NLP and the independent check; an answer within a time bound; failures that say where.

use dcm_planner::plan::ReferenceSample;
use dcm_planner::verify::verify;
use dcm_planner::{PlanError, Planner, PlannerSettings, scenarios};
use std::time::Duration;

fn interpolate(samples: &[ReferenceSample], t: f64) -> [f64; 3] {
    if t <= samples[0].t {
        return samples[0].dcm;
    }
    for w in samples.windows(2) {
        if t <= w[1].t {
            let s = (t - w[0].t) / (w[1].t - w[0].t);
            return std::array::from_fn(|i| w[0].dcm[i] + s * (w[1].dcm[i] - w[0].dcm[i]));
        }
    }
    samples[samples.len() - 1].dcm
}

#[test]
fn an_external_reference_and_binding_omega_bounds_are_honoured() {
    let mut plan = scenarios::paper_stairs();
    plan.dcm_reference = Some(vec![
        ReferenceSample {
            t: -1.0,
            dcm: [0.0, 0.0, 0.53],
        },
        ReferenceSample {
            t: 1.0,
            dcm: [0.1, 0.02, 0.60],
        },
        ReferenceSample {
            t: 2.5,
            dcm: [0.35, -0.02, 0.62],
        },
        ReferenceSample {
            t: 3.6,
            dcm: [0.5, 0.0, 0.70],
        },
    ]);
    let free = Planner::default()
        .plan(&plan)
        .expect("plans without bounds");
    let w0 = plan.initial_omega();
    let high = free.nodes.iter().map(|n| n.omega).fold(f64::MIN, f64::max);
    assert!(high > w0 + 1e-3, "ω rises above ω_init unbounded: {high}");
    // The lower bound at ω_init is active at the ends (ω_0 = ω_N = ω_init), the upper one
    // cuts the rise.
    let cap = w0 + 0.5 * (high - w0);
    plan.limits.omega = Some([w0, cap]);
    let t = Planner::default().plan(&plan).expect("plans with bounds");
    assert!(verify(&plan, &t).max() <= 1e-6);
    for n in &t.nodes {
        assert!(
            n.omega >= w0 - 1e-8 && n.omega <= cap + 1e-8,
            "ω {} at {}",
            n.omega,
            n.t
        );
    }
    let at_cap = t
        .nodes
        .iter()
        .filter(|n| (n.omega - cap).abs() < 1e-6)
        .count();
    assert!(at_cap >= 1, "the upper bound binds");
    assert!(
        (t.nodes[0].omega - w0).abs() < 1e-8
            && (t.nodes[t.nodes.len() - 1].omega - w0).abs() < 1e-8
    );
    let samples = plan.dcm_reference.as_ref().unwrap();
    for n in &t.nodes {
        let expected = interpolate(samples, n.t);
        for i in 0..3 {
            assert!(
                (n.dcm_ref[i] - expected[i]).abs() <= 1e-12,
                "ξ* at {}: {:?} vs {expected:?}",
                n.t,
                n.dcm_ref
            );
        }
    }
    // The check sees a bound broken.
    let mut bad = t.clone();
    bad.nodes[5].omega = cap + 0.01;
    assert!(verify(&plan, &bad).frequency >= 0.009);
}

#[test]
fn one_sample_is_a_constant_reference() {
    let mut plan = scenarios::standing_still();
    plan.dcm_reference = Some(vec![ReferenceSample {
        t: 7.0,
        dcm: [0.01, 0.0, 0.53],
    }]);
    let t = Planner::default().plan(&plan).unwrap();
    assert!(t.nodes.iter().all(|n| n.dcm_ref == [0.01, 0.0, 0.53]));
}

#[test]
fn misused_references_and_limits_name_their_field() {
    let field = |edit: &dyn Fn(&mut dcm_planner::plan::Plan)| {
        let mut plan = scenarios::paper_stairs();
        edit(&mut plan);
        plan.validate().unwrap_err().field
    };
    let sample = |t: f64| ReferenceSample {
        t,
        dcm: [0.0, 0.0, 0.53],
    };
    assert_eq!(field(&|p| p.dcm_reference = Some(vec![])), "dcm_reference");
    assert_eq!(
        field(&|p| p.dcm_reference = Some(vec![sample(0.0), sample(0.0)])),
        "dcm_reference[1].t"
    );
    assert_eq!(
        field(&|p| p.dcm_reference = Some(vec![sample(f64::NAN)])),
        "dcm_reference[0].t"
    );
    assert_eq!(
        field(&|p| p.limits.omega = Some([5.0, 4.0])),
        "limits.omega"
    );
    assert_eq!(
        field(&|p| p.limits.omega = Some([1e-4, 5.0])),
        "limits.omega"
    );
    assert_eq!(
        field(&|p| p.limits.omega = Some([4.5, 5.0])),
        "limits.omega"
    );
    assert_eq!(
        field(&|p| {
            p.limits.omega = Some([3.0, 4.0]);
            p.initial_state.omega = Some(4.5);
        }),
        "initial_state.omega"
    );
}

#[test]
fn a_time_limit_stops_the_solve_and_says_so() {
    // Counted in iterations, not timed (the machine is shared): the limited solve stops
    // after fewer iterations than the same plan needs without a limit.
    let plan = scenarios::walk_with_intervals(640);
    let full = Planner::default().plan(&plan).unwrap().report.iterations;
    let settings = {
        let mut s = PlannerSettings::default();
        s.time_limit = Some(Duration::from_millis(20));
        s
    };
    match Planner::new(settings).plan(&plan) {
        Err(PlanError::TimeLimit { limit, iterations }) => {
            assert_eq!(limit, Duration::from_millis(20));
            assert!(iterations < full, "stopped after {iterations} of {full}");
        }
        other => panic!("expected the time limit, got {:?}", other.map(|t| t.report)),
    }
}

#[test]
fn an_impossible_plan_says_where_it_fails() {
    match Planner::default().plan(&scenarios::unstoppable_push()) {
        Err(PlanError::NotSolved {
            diagnosis: Some(d), ..
        }) => {
            assert!(
                d.contains("t = ") && d.contains("node") && d.contains("left+right"),
                "{d}"
            );
        }
        other => panic!(
            "expected a diagnosed failure, got {:?}",
            other.map(|t| t.report)
        ),
    }
}

#[test]
fn plausibility_figures_flag_what_no_robot_can_do() {
    let t = Planner::default().plan(&scenarios::paper_stairs()).unwrap();
    let f = t.plausibility();
    assert!(f.warnings().is_empty(), "{:?}", f.warnings());
    assert!(f.omega_range[0] <= f.omega_range[1]);
    assert!(f.friction_ratio_max > 0.0 && f.friction_ratio_max < 1.0);
    let mut slippery = f;
    slippery.friction_ratio_max = 2.0;
    assert!(slippery.warnings()[0].contains("friction"));
    let mut fast = f;
    fast.omega_range = [4.0, 30.0];
    assert!(fast.warnings()[0].contains("limits.omega"));
}
