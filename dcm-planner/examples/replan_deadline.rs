//! Replans under a deadline: every 0.05 s from 0.5 s to 90 s of `PLAN` (a receding window of
//! 2 s, no independent check), each from the state the plan in force has there with the CoM
//! 1 mm off, with the time limit `LIMIT` seconds; prints the slowest replans and the median
//! and 99th percentile. With a third argument `LOG`, Ipopt's log of the first few replans
//! (the file holds the last one).
//!
//! `cargo run --release -p dcm-planner --example write_yaml steps_100 > walk.yaml`, then
//! `cargo run --release -p dcm-planner --example replan_deadline -- walk.yaml 0.0005`
use dcm_planner::Measurement;
use dcm_planner::{PlanError, Planner, PlannerSettings, Replanner, plan_file};
use nalgebra::Vector3;
use std::time::{Duration, Instant};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let [_, plan, limit, ..] = args.as_slice() else {
        eprintln!("usage: replan_deadline PLAN LIMIT_SECONDS [IPOPT_LOG]");
        std::process::exit(2);
    };
    let plan = plan_file::load(plan.as_ref(), 100_000).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let limit: f64 = limit.parse().expect("a time limit in seconds");
    let log = args.get(3);
    let mut settings = PlannerSettings::default();
    if let Some(log) = log {
        let builder = settings.ipopt.to_builder();
        settings.ipopt = builder
            .log_file(std::path::PathBuf::from(log), 5)
            .build()
            .unwrap();
    }
    let mut r = Replanner::new(Planner::new(settings), plan).unwrap();
    r.set_horizon(Some(2.0)).unwrap();
    r.set_check(false);
    r.set_time_limit(Some(Duration::from_secs_f64(limit)))
        .expect("a time limit above 0 s and at most 1e9 s");
    let end = if log.is_some() { 0.7 } else { 90.0 };
    let mut replans = Vec::new();
    let mut t = 0.5;
    while t < end {
        let s = r.sample(t);
        let com = Vector3::from(s.com) + Vector3::new(1e-3, 0.0, 0.0);
        let started = Instant::now();
        let result = r.replan(Measurement::at(t, com, Vector3::from(s.com_velocity)));
        let took = started.elapsed().as_secs_f64() * 1e3;
        let outcome = match &result {
            Ok(r) => format!("took over after {} iterations", r.iterations),
            Err(PlanError::TimeLimit { iterations, .. }) => {
                format!("time limit after {iterations} iterations")
            }
            Err(e) => e.to_string(),
        };
        replans.push((took, t, outcome));
        t += 0.05;
    }
    replans.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (took, t, outcome) in replans.iter().take(5) {
        println!("{took:.3} ms at t = {t:.2} s: {outcome}");
    }
    let times: Vec<f64> = replans.iter().rev().map(|r| r.0).collect();
    println!(
        "{} replans: median {:.3} ms, p99 {:.3} ms",
        times.len(),
        times[times.len() / 2],
        times[times.len() * 99 / 100]
    );
}
