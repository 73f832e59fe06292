//! The largest push the simulated robot recovers with step timing (step adjustment with
//! `timing: [earlier, later]`), with step adjustment alone and on fixed footsteps: same
//! controller, gains, window and deadline, only the replanner's settings differ. Pushes at mid
//! single support of the flat 6-step walk at 0.1 s (forward, and sideways towards the swing
//! foot; the default box) and of the paper's stairs (forward; the treads leave ±2 cm along x).
//! Each push grows in steps of 0.05 m/s until the first fall, then 0.01 m/s from the last
//! recovered. Every run is checked: every foothold in its box, the soles apart, every row's
//! applied eCMP in the support of the contacts landed where and when the summary says (it
//! panics otherwise). Then the replan times with placement alone and with timing, side by
//! side, and, for the walk pushed forward, the largest push against the `earlier` bound.
//!
//! `cargo run --profile test -p dcm-planner --example step_timing_sweep [EARLIER [LATER]]`
//! (default `-0.2 0.1`); `SWEEP_CASE="6-step walk forward"` runs one case, `SWEEP_CURVE=0`
//! skips the curve; `TIMING_WEIGHT` and `MAX_SPEED` override those settings.

#[path = "common/sweep.rs"]
mod sweep;

use dcm_planner::plan::{AdjustmentBox, Plan, StepAdjustment};
use dcm_planner::{Measurement, Planner, Replanner, scenarios};
use nalgebra::Vector3;
use sweep::{largest, selected, unpushed_moves};

/// The plan with step adjustment in `bounds` and `timing`; `TIMING_WEIGHT` and `MAX_SPEED`
/// (environment) override the defaults.
fn with(mut plan: Plan, bounds: AdjustmentBox, timing: [f64; 2]) -> Plan {
    let d = StepAdjustment::default();
    let env = |name: &str, default: f64| {
        std::env::var(name).map_or(default, |v| v.parse().expect("a number"))
    };
    plan.step_adjustment = Some(StepAdjustment {
        bounds,
        timing,
        timing_weight: env("TIMING_WEIGHT", d.timing_weight),
        max_speed: env("MAX_SPEED", d.max_speed),
        ..d
    });
    plan
}

/// A replanner over a 2 s window with step adjustment on.
fn replanner(plan: &Plan) -> Replanner {
    let mut r = Replanner::new(Planner::default(), plan.clone()).expect("plans");
    r.set_horizon(Some(2.0)).expect("a valid window");
    r.set_step_adjustment(true);
    r
}

/// The median time (ms) of 15 replans at node `k` of `plan` from the plan's state with its
/// DCM moved by `off` (m, forward), each after a replan at node `k − 1` from the plan's own
/// state (so that it may start warm), and the last one's iterations, warm flag and whether its
/// NLP had step timing's rows.
fn replan_time(plan: &Plan, k: usize, off: f64) -> (f64, usize, bool, bool) {
    let mut times = Vec::new();
    let mut last = (0, false, false);
    for _ in 0..15 {
        let mut r = replanner(plan);
        for (node, off) in [(k - 1, 0.0), (k, off)] {
            let s = r.sample(r.plan().grid().expect("valid").time(node));
            let dcm = Vector3::from(s.dcm) + Vector3::new(off, 0.0, 0.0);
            let replan = r
                .replan(Measurement::dcm_at_node(node, dcm).omega(s.omega))
                .expect("replans");
            if node == k {
                times.push(replan.time.as_secs_f64() * 1e3);
                let warm = r.last().expect("replanned").warm;
                let timed = r
                    .nlp_in_force()
                    .0
                    .constraint_names()
                    .contains(&"step timing");
                last = (replan.iterations, warm, timed);
            }
        }
    }
    times.sort_by(f64::total_cmp);
    (times[times.len() / 2], last.0, last.1, last.2)
}

/// Replan times with placement alone and with timing, side by side, from the plan's state
/// with the DCM moved forward: 15 cm (what a 0.6 m/s push at mid single support makes) and
/// 4 cm (cold: past the 2 cm of a warm start), and 1.5 cm (warm, and times may move: past
/// 1 cm), at nodes around mid single support (2.5–3.1 s).
fn replan_times(placed: &Plan, timed: &Plan) {
    println!(
        "replan, 2 s window, DCM off  node  warm  placed ms (iterations)  timed ms (iterations)  ratio"
    );
    for off in [0.15, 0.04, 0.015] {
        for k in [25, 28, 31] {
            let (a, ia, wa, _) = replan_time(placed, k, off);
            let (b, ib, wb, with_timing) = replan_time(timed, k, off);
            assert_eq!(wa, wb, "both warm or both cold");
            assert!(with_timing, "the timed replan may move times");
            println!(
                "{:<27}  {k:<4}  {wa:<5} {a:>6.2} ({ia:>2})            {b:>6.2} ({ib:>2})            {:.2}",
                format!("{:.1} cm", off * 100.0),
                b / a
            );
        }
    }
}

fn main() {
    let arg = |i: usize, default: f64| {
        std::env::args()
            .nth(i)
            .map_or(default, |a| a.parse().expect("a number of seconds"))
    };
    let timing = [arg(1, -0.2), arg(2, 0.1)];
    let walk = scenarios::Walk {
        steps: 6,
        sampling_time: 0.1,
        ..scenarios::Walk::default()
    }
    .plan();
    let default_box = StepAdjustment::default().bounds;
    let stairs_box = AdjustmentBox {
        x: [-0.02, 0.02],
        y: [-0.08, 0.08],
    };
    let walk_timed = with(walk.clone(), default_box, timing);
    let walk_placed = with(walk.clone(), default_box, [0.0, 0.0]);
    let stairs_timed = with(scenarios::paper_stairs(), stairs_box, timing);
    let stairs_placed = with(scenarios::paper_stairs(), stairs_box, [0.0, 0.0]);
    println!(
        "timing {timing:?} s, the walk's box x {:?} y {:?} m",
        default_box.x, default_box.y
    );
    for (name, plan) in [
        ("6-step walk", &walk_timed),
        ("paper stairs", &stairs_timed),
    ] {
        let (d, s) = unpushed_moves(plan);
        println!(
            "{name}, unpushed with step timing: footholds within {d:.2e} m and {s:.2e} s of the plan"
        );
    }
    // Mid single support: the walk's left stance 2.5–3.1 s, the stairs' 0.7–1.3 s.
    let cases = [
        (
            "6-step walk",
            &walk_timed,
            &walk_placed,
            2.8,
            Vector3::x(),
            "forward",
        ),
        (
            "6-step walk",
            &walk_timed,
            &walk_placed,
            2.8,
            -Vector3::y(),
            "sideways",
        ),
        (
            "paper stairs",
            &stairs_timed,
            &stairs_placed,
            1.0,
            Vector3::x(),
            "forward",
        ),
    ];
    println!(
        "plan          push      fixed (m/s)  placed (m/s)  timed (m/s)  ratio timed/fixed  swing foot landed (timed)"
    );
    for (name, timed, placed, t, direction, label) in cases {
        if !selected(name, label) {
            continue;
        }
        let (fixed, _) = largest(placed, t, direction, false);
        let (moved, _) = largest(placed, t, direction, true);
        let (best, sim) = largest(timed, t, direction, true);
        let landed = sim
            .footholds
            .iter()
            .zip(timed.contacts())
            .filter(|(_, (_, c))| c.activation > t)
            .min_by(|a, b| a.1.1.activation.total_cmp(&b.1.1.activation))
            .map(|(f, (_, c))| {
                format!(
                    "{} at {:.3} s (written {:.3}) {:?}",
                    f.foot,
                    f.activation,
                    c.activation,
                    f.position.map(|p| (p * 1e3).round() / 1e3)
                )
            })
            .unwrap_or_default();
        println!(
            "{name:<12}  {label:<8}  {fixed:<11.2}  {moved:<12.2}  {best:<11.2}  {:<17.2}  {landed}",
            best / fixed
        );
    }
    replan_times(&walk_placed, &walk_timed);
    if std::env::var("SWEEP_CURVE").is_ok_and(|v| v == "0") {
        return;
    }
    println!(
        "6-step walk forward: largest push against the earlier bound (later {})",
        timing[1]
    );
    for earlier in [0.0, -0.05, -0.1, -0.15, -0.2, -0.25] {
        let plan = with(walk.clone(), default_box, [earlier, timing[1]]);
        let (best, _) = largest(&plan, 2.8, Vector3::x(), true);
        println!("  earlier {earlier:>5.2} s: {best:.2} m/s");
    }
}
