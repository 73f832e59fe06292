//! The CoM integration is accurate for walking plans and stable for any `ω·δt`.

use dcm_planner::integrate_com;

/// `ẋ = ω(a + b t − x)` with constant `ω` has `x = a + b t − b/ω + (x₀ − a + b/ω) e^{−ωt}`.
fn exact_constant_omega(w: f64, a: f64, b: f64, x0: f64, t: f64) -> f64 {
    a + b * t - b / w + (x0 - a + b / w) * (-w * t).exp()
}

#[test]
fn constant_omega_is_exact_for_any_omega_dt() {
    for w_dt in [0.43, 10.0, 100.0, 1e3] {
        let dt = 0.1;
        let w = w_dt / dt;
        let times = [0.0, dt, 2.0 * dt];
        let dcm = [[0.0, 1.0, 0.5], [0.2, 1.0, 0.6], [0.5, 0.8, 0.6]];
        let com = integrate_com(&times, &dcm, &[w; 3], [0.1, 0.9, 0.5]);
        let b0 = (0.2 - 0.0) / dt;
        let x1 = exact_constant_omega(w, 0.0, b0, 0.1, dt);
        assert!(
            (com[1][0] - x1).abs() < 1e-12 * (1.0 + x1.abs()),
            "ω·δt {w_dt}: {} vs {x1}",
            com[1][0]
        );
        let b1 = (0.5 - 0.2) / dt;
        let x2 = exact_constant_omega(w, 0.2, b1, com[1][0], dt);
        assert!((com[2][0] - x2).abs() < 1e-12, "ω·δt {w_dt}");
        assert!(com.iter().flatten().all(|v| v.is_finite()));
    }
}

/// A fine RK4 of the same equation, as an independent reference.
fn rk4(
    times: &[f64],
    dcm: &[[f64; 3]],
    omega: &[f64],
    x0: [f64; 3],
    steps: usize,
) -> Vec<[f64; 3]> {
    let mut x = x0;
    let mut out = vec![x];
    for k in 0..times.len() - 1 {
        let dt = times[k + 1] - times[k];
        let h = dt / steps as f64;
        let f = |s: f64, x: [f64; 3]| -> [f64; 3] {
            let a = s / dt;
            let w = omega[k] + a * (omega[k + 1] - omega[k]);
            std::array::from_fn(|i| w * (dcm[k][i] + a * (dcm[k + 1][i] - dcm[k][i]) - x[i]))
        };
        for j in 0..steps {
            let s = j as f64 * h;
            let k1 = f(s, x);
            let k2 = f(s + h / 2.0, std::array::from_fn(|i| x[i] + h / 2.0 * k1[i]));
            let k3 = f(s + h / 2.0, std::array::from_fn(|i| x[i] + h / 2.0 * k2[i]));
            let k4 = f(s + h, std::array::from_fn(|i| x[i] + h * k3[i]));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        out.push(x);
    }
    out
}

#[test]
fn varying_omega_matches_a_fine_runge_kutta() {
    // A DCM and ω as a walking plan has them, ω changing by 10 % within an interval.
    let times: Vec<f64> = (0..=20).map(|k| 0.1 * k as f64).collect();
    let dcm: Vec<[f64; 3]> = times
        .iter()
        .map(|t| [0.3 * t, 0.05 * (3.0 * t).sin(), 0.53 + 0.05 * t])
        .collect();
    let omega: Vec<f64> = times.iter().map(|t| 4.3 + 0.4 * (5.0 * t).sin()).collect();
    let ours = integrate_com(&times, &dcm, &omega, dcm[0]);
    let reference = rk4(&times, &dcm, &omega, dcm[0], 4000);
    for (a, b) in ours.iter().zip(&reference) {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() < 2e-8, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn stiff_intervals_stay_finite_and_follow_the_dcm() {
    // ω·δt from 200 to 1000 (a plan written in milliseconds): an explicit Runge–Kutta step
    // blows up here; the CoM must stay between the DCM's values and end on it.
    let times: Vec<f64> = (0..=10).map(|k| 50.0 * k as f64).collect();
    let dcm: Vec<[f64; 3]> = times.iter().map(|t| [t / 500.0, 0.0, 0.53]).collect();
    let omega: Vec<f64> = (0..=10)
        .map(|k| 4.0 + 1.6 * k as f64 / 10.0 * 10.0)
        .collect();
    assert!(omega.iter().all(|w| w * 50.0 >= 200.0));
    let com = integrate_com(&times, &dcm, &omega, [0.0, 0.0, 0.53]);
    for (k, x) in com.iter().enumerate() {
        assert!(x.iter().all(|v| v.is_finite()), "{k}: {x:?}");
        assert!(x[0] >= -1e-12 && x[0] <= dcm[k][0] + 1e-12, "{k}: {x:?}");
    }
    // Long after the start the CoM lags the ramp by b/ω.
    let lag = (1.0 / 500.0) / omega[10];
    assert!(
        (dcm[10][0] - com[10][0] - lag).abs() < 1e-3 * lag,
        "{} vs {lag}",
        dcm[10][0] - com[10][0]
    );
}
