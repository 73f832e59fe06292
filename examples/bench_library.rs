//! Times the library's `Planner::plan` (validation, transcription, solve, check) on a plan
//! file, `REPEATS` times, and prints one JSON line with the median and the breakdown; then
//! the plans per second with one thread and with two (the same plan, solved over and over
//! for about `REPEATS × 0.2` s per setting).
//!
//! `cargo run --release --example bench_library -- PLAN.yaml [REPEATS] [native|mumps]`

use dcm_planner::ipopt::LinearSolver;
use dcm_planner::plan::DEFAULT_MAX_NODES;
use dcm_planner::{Planner, PlannerSettings};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: bench_library PLAN.yaml [REPEATS]");
        std::process::exit(2);
    };
    let repeats: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let linear_solver = match args.next().as_deref() {
        None | Some("native") => LinearSolver::Native,
        Some("mumps") => LinearSolver::Mumps,
        Some(other) => {
            eprintln!("unknown linear solver {other}");
            std::process::exit(2);
        }
    };
    let plan = dcm_plan::plan_file::load(path.as_ref(), DEFAULT_MAX_NODES).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2);
    });
    let planner = Planner::new({
        let mut s = PlannerSettings::default();
        s.linear_solver = linear_solver;
        s
    });
    let (mut total, mut setup, mut solve, mut callbacks) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..repeats {
        let started = Instant::now();
        let t = planner.plan(&plan).unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(1);
        });
        total.push(started.elapsed().as_secs_f64());
        setup.push(t.report.setup_time.as_secs_f64());
        solve.push(t.report.solve_time.as_secs_f64());
        callbacks.push(t.report.callback_time.as_secs_f64());
        last = Some(t.report);
    }
    let r = last.expect("at least one repeat");
    // Throughput: each thread plans until the time is up; plans per second over all threads.
    let budget = std::time::Duration::from_secs_f64(0.2 * repeats as f64);
    let throughput = |threads: usize| -> f64 {
        let started = Instant::now();
        let done: usize = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|_| {
                    scope.spawn(|| {
                        let mut count = 0;
                        while started.elapsed() < budget || count == 0 {
                            planner.plan(&plan).expect("planned once already");
                            count += 1;
                        }
                        count
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("no panic"))
                .sum()
        });
        done as f64 / started.elapsed().as_secs_f64()
    };
    let (one, two) = (throughput(1), throughput(2));
    println!(
        "{{\"objective\": {:?}, \"iterations\": {}, \"nodes\": {}, \"plan_s\": {:?}, \"setup_s\": {:?}, \"solve_s\": {:?}, \"callbacks_s\": {:?}, \"plans_per_s_1\": {one:?}, \"plans_per_s_2\": {two:?}, \"linear_solver\": \"{}\"}}",
        r.objective,
        r.iterations,
        r.nodes,
        median(total),
        median(setup),
        median(solve),
        median(callbacks),
        r.linear_solver.name()
    );
}
