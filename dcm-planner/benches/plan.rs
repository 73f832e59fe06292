//! The library's plan time (validation, transcription, solve, independent check) on the
//! paper's scenario and on flat walks of 40 to 1280 intervals with the native linear solver,
//! the paper's and the 1280-interval walk with MUMPS beside them, and the cost of one round of
//! NLP callbacks at the largest size.
//!
//! `cargo bench -p dcm-planner --bench plan`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use dcm_planner::ipopt::{LinearSolver, NlpProblem};
use dcm_planner::{Planner, PlannerSettings, scenarios};
use std::hint::black_box;

fn plan_time(c: &mut Criterion) {
    let planner = Planner::default();
    let mut group = c.benchmark_group("plan");
    group.sample_size(10);
    let paper = scenarios::paper_stairs();
    group.bench_function("paper_stairs", |b| {
        b.iter(|| planner.plan(black_box(&paper)).unwrap())
    });
    // The same plans with Debian's MUMPS under Ipopt, side by side.
    let mumps = Planner::new({
        let mut s = PlannerSettings::default();
        s.linear_solver = LinearSolver::Mumps;
        s
    });
    group.bench_function("paper_stairs_mumps", |b| {
        b.iter(|| mumps.plan(black_box(&paper)).unwrap())
    });
    let long = scenarios::walk_with_intervals(1280);
    group.bench_function("walk_1280_mumps", |b| {
        b.iter(|| mumps.plan(black_box(&long)).unwrap())
    });
    for n in [40, 80, 160, 320, 640, 1280] {
        let plan = scenarios::walk_with_intervals(n);
        group.bench_with_input(BenchmarkId::new("walk", n), &plan, |b, p| {
            b.iter(|| planner.plan(black_box(p)).unwrap())
        });
    }
    group.finish();
}

fn callbacks(c: &mut Criterion) {
    let plan = scenarios::walk_with_intervals(1280);
    let mut t = Planner::default().transcribe(&plan).unwrap();
    let (n, m) = (t.nlp.num_variables(), t.nlp.num_constraints());
    let mut x = vec![0.0; n];
    t.nlp.initial_point(&mut x);
    let (mut grad, mut g) = (vec![0.0; n], vec![0.0; m]);
    let mut jac = vec![0.0; t.nlp.jacobian_structure().len()];
    let mut hess = vec![0.0; t.nlp.hessian_structure().len()];
    let lambda = vec![0.5; m];
    c.bench_function("callbacks/walk_1280_one_round", |b| {
        b.iter(|| {
            let f = t.nlp.objective(&x).unwrap();
            t.nlp.objective_gradient(&x, &mut grad).unwrap();
            t.nlp.constraints(&x, &mut g).unwrap();
            t.nlp.jacobian_values(&x, &mut jac).unwrap();
            t.nlp.hessian_values(&x, 1.0, &lambda, &mut hess).unwrap();
            black_box(f)
        })
    });
    c.bench_function("transcribe/walk_1280", |b| {
        b.iter(|| Planner::default().transcribe(black_box(&plan)).unwrap())
    });
}

criterion_group!(benches, plan_time, callbacks);
criterion_main!(benches);
