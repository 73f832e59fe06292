//! Measures the levers on the planner's solve time, side by side in one run: the initial
//! guess, the barrier strategy, MUMPS options, and (through the environment) the BLAS:
//! `LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-serial` after
//! `apt-get install libopenblas0-serial`.
//!
//! `cargo run --release -p dcm-planner --example solver_levers -- [REPEATS [name=value,... ...]]`

use dcm_planner::ipopt::{LinearSolver, MuStrategy, OptionValue, Options};
use dcm_planner::{InitialGuess, Planner, PlannerSettings, scenarios};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let repeats: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(15);
    let base = || Options::builder().tol(1e-8).constr_viol_tol(1e-9);
    let mut variants: Vec<(&str, Options)> = vec![
        (
            "monotone, mu_init 1e-3 (default)",
            PlannerSettings::default().ipopt,
        ),
        (
            "monotone, mu_init 1e-3, MUMPS instead of the native solver",
            PlannerSettings::default().ipopt,
        ),
        (
            "adaptive",
            base().mu_strategy(MuStrategy::Adaptive).build().unwrap(),
        ),
        (
            "monotone, mu_init 0.1",
            base().mu_strategy(MuStrategy::Monotone).build().unwrap(),
        ),
        (
            "monotone, mu_init 1e-2",
            base()
                .mu_strategy(MuStrategy::Monotone)
                .mu_init(1e-2)
                .build()
                .unwrap(),
        ),
        (
            "adaptive, mumps_permuting_scaling 0, mumps_scaling 0",
            base()
                .mu_strategy(MuStrategy::Adaptive)
                .raw("mumps_permuting_scaling", OptionValue::Int(0))
                .raw("mumps_scaling", OptionValue::Int(0))
                .build()
                .unwrap(),
        ),
        (
            "adaptive, mumps_pivot_order 5 (METIS)",
            base()
                .mu_strategy(MuStrategy::Adaptive)
                .raw("mumps_pivot_order", OptionValue::Int(5))
                .build()
                .unwrap(),
        ),
        (
            "adaptive, mumps_mem_percent 10",
            base()
                .mu_strategy(MuStrategy::Adaptive)
                .raw("mumps_mem_percent", OptionValue::Int(10))
                .build()
                .unwrap(),
        ),
        (
            "adaptive, no NLP scaling",
            base()
                .mu_strategy(MuStrategy::Adaptive)
                .raw("nlp_scaling_method", OptionValue::Str("none".into()))
                .build()
                .unwrap(),
        ),
    ];
    // Further variants from the command line: `name=value,name=value` per argument.
    for spec in std::env::args().skip(2) {
        // On top of the defaults (monotone, mu_init 1e-3).
        let mut b = base().mu_strategy(MuStrategy::Monotone).mu_init(1e-3);
        for pair in spec.split(',') {
            let (name, value) = pair.split_once('=').expect("name=value");
            let value = match (value.parse::<i32>(), value.parse::<f64>()) {
                (Ok(i), _) => OptionValue::Int(i),
                (_, Ok(v)) => OptionValue::Num(v),
                _ => OptionValue::Str(value.to_string()),
            };
            b = b.raw(name, value);
        }
        variants.push((Box::leak(spec.clone().into_boxed_str()), b.build().unwrap()));
    }
    let mut settings: Vec<(&str, PlannerSettings)> = variants
        .into_iter()
        .map(|(name, ipopt)| {
            (name, {
                let mut settings = PlannerSettings::default();
                settings.ipopt = ipopt;
                // MUMPS's own options only mean something with MUMPS under Ipopt.
                settings.linear_solver = if name.contains("mumps") || name.contains("MUMPS") {
                    LinearSolver::Mumps
                } else {
                    LinearSolver::Native
                };
                settings
            })
        })
        .collect();
    settings.insert(
        1,
        ("initial guess: held initial state (default options)", {
            let mut s = PlannerSettings::default();
            s.initial_guess = InitialGuess::InitialState;
            s
        }),
    );
    let plans = [
        ("paper stairs (N=40)", scenarios::paper_stairs()),
        ("walk N=320", scenarios::walk_with_intervals(320)),
    ];
    println!(
        "{:<55} {:>22} {:>6} {:>10} {:>10}",
        "variant", "plan", "iters", "median ms", "callbacks"
    );
    // Variants take turns, one solve each per round, so that the machine's load drifts over
    // all of them alike.
    for (plan_name, plan) in &plans {
        let planners: Vec<Planner> = settings
            .iter()
            .map(|(_, s)| Planner::new(s.clone()))
            .collect();
        let mut times = vec![Vec::new(); settings.len()];
        let mut callbacks = vec![Vec::new(); settings.len()];
        let mut iterations = vec![0; settings.len()];
        let mut failed: Vec<Option<String>> = vec![None; settings.len()];
        for _ in 0..repeats {
            for (i, planner) in planners.iter().enumerate() {
                if failed[i].is_some() {
                    continue;
                }
                let started = Instant::now();
                match planner.plan(plan) {
                    Ok(t) => {
                        times[i].push(started.elapsed().as_secs_f64() * 1e3);
                        iterations[i] = t.report.iterations;
                        callbacks[i].push(t.report.callback_time.as_secs_f64() * 1e3);
                    }
                    Err(e) => failed[i] = Some(e.to_string()),
                }
            }
        }
        for (i, (name, _)) in settings.iter().enumerate() {
            match &failed[i] {
                Some(e) => println!("{name:<55} {plan_name:>22}: {e}"),
                None => println!(
                    "{name:<55} {plan_name:>22} {:>6} {:>10.2} {:>10.3}",
                    iterations[i],
                    median(times[i].clone()),
                    median(callbacks[i].clone())
                ),
            }
        }
    }
}
