//! Times the library's `Planner::plan` (validation, transcription, solve, check) on a plan
//! file, `REPEATS` times, and prints one JSON line with the median and the breakdown.
//!
//! `cargo run --release --example bench_library -- PLAN.yaml [REPEATS]`

use dcm_planner::Planner;
use dcm_planner::plan::DEFAULT_MAX_NODES;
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
    let plan = dcm_plan::plan_file::load(path.as_ref(), DEFAULT_MAX_NODES).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2);
    });
    let planner = Planner::default();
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
    println!(
        "{{\"objective\": {:?}, \"iterations\": {}, \"nodes\": {}, \"plan_s\": {:?}, \"setup_s\": {:?}, \"solve_s\": {:?}, \"callbacks_s\": {:?}}}",
        r.objective,
        r.iterations,
        r.nodes,
        median(total),
        median(setup),
        median(solve),
        median(callbacks)
    );
}
