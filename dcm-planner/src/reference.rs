//! The DCM reference `ξ*`: a C² clamped cubic spline through the footsteps' knots (see docs/problem.md).

use crate::plan::Plan;

/// A clamped cubic spline in 3-D: C² through its knots, with given first derivatives at
/// both ends, holding its last value afterwards (and its first before).
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
pub struct DcmReference {
    times: Vec<f64>,
    values: Vec<[f64; 3]>,
    /// Second derivatives at the knots.
    curvature: Vec<[f64; 3]>,
}

impl DcmReference {
    /// Why this is not a spline [`DcmReference::through`] could have made (knots not
    /// strictly increasing, lengths that differ, a number not finite), if it is not: for a
    /// reference read back from bytes (a pickle), before it is sampled.
    pub fn inconsistency(&self) -> Option<String> {
        if self.times.is_empty()
            || self.values.len() != self.times.len()
            || self.curvature.len() != self.times.len()
        {
            return Some(format!(
                "the DCM reference has {} knots, {} values and {} curvatures",
                self.times.len(),
                self.values.len(),
                self.curvature.len()
            ));
        }
        if !self.times.iter().all(|t| t.is_finite()) || self.times.windows(2).any(|w| w[0] >= w[1])
        {
            return Some("the DCM reference's knots are not finite and increasing".into());
        }
        let numbers = self.values.iter().chain(&self.curvature).flatten();
        if !numbers.into_iter().all(|v| v.is_finite()) {
            return Some("the DCM reference holds a number that is not finite".into());
        }
        None
    }

    /// The spline through `(times[i], values[i])` (times strictly increasing) with velocity
    /// `start_velocity` at the first knot and `end_velocity` at the last.
    pub fn through(
        times: Vec<f64>,
        values: Vec<[f64; 3]>,
        start_velocity: [f64; 3],
        end_velocity: [f64; 3],
    ) -> Self {
        assert_eq!(times.len(), values.len());
        assert!(!times.is_empty());
        let n = times.len();
        let mut curvature = vec![[0.0; 3]; n];
        if n >= 2 {
            let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
            for axis in 0..3 {
                let y: Vec<f64> = values.iter().map(|v| v[axis]).collect();
                // Tridiagonal system for the second derivatives (clamped ends).
                let mut sub = vec![0.0; n];
                let mut diag = vec![0.0; n];
                let mut sup = vec![0.0; n];
                let mut rhs = vec![0.0; n];
                diag[0] = 2.0 * h[0];
                sup[0] = h[0];
                rhs[0] = 6.0 * ((y[1] - y[0]) / h[0] - start_velocity[axis]);
                for i in 1..n - 1 {
                    sub[i] = h[i - 1];
                    diag[i] = 2.0 * (h[i - 1] + h[i]);
                    sup[i] = h[i];
                    rhs[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
                }
                sub[n - 1] = h[n - 2];
                diag[n - 1] = 2.0 * h[n - 2];
                rhs[n - 1] = 6.0 * (end_velocity[axis] - (y[n - 1] - y[n - 2]) / h[n - 2]);
                // Thomas algorithm: the matrix is strictly diagonally dominant.
                for i in 1..n {
                    let m = sub[i] / diag[i - 1];
                    diag[i] -= m * sup[i - 1];
                    rhs[i] -= m * rhs[i - 1];
                }
                let mut x = vec![0.0; n];
                x[n - 1] = rhs[n - 1] / diag[n - 1];
                for i in (0..n - 1).rev() {
                    x[i] = (rhs[i] - sup[i] * x[i + 1]) / diag[i];
                }
                for (c, xi) in curvature.iter_mut().zip(x) {
                    c[axis] = xi;
                }
            }
        }
        Self {
            times,
            values,
            curvature,
        }
    }

    /// Linear interpolation of samples (times strictly increasing), held at the first value
    /// before them and the last after: the spline with zero curvature at every knot.
    pub fn linear(times: Vec<f64>, values: Vec<[f64; 3]>) -> Self {
        assert_eq!(times.len(), values.len());
        assert!(!times.is_empty());
        let curvature = vec![[0.0; 3]; times.len()];
        Self {
            times,
            values,
            curvature,
        }
    }

    /// The reference of a plan: its own `dcm_reference` samples, linearly interpolated, or
    /// else knots at `(t₀, ξ_init)`, the middle of every double support
    /// that is neither the first nor the last phase, and `T` when the last phase is a double
    /// support; each later knot at the mean of the contacts' positions raised by `z₀`.
    pub fn for_plan(plan: &Plan) -> Option<Self> {
        if let Some(samples) = &plan.dcm_reference {
            if samples.is_empty() {
                return None;
            }
            return Some(Self::linear(
                samples.iter().map(|s| s.t).collect(),
                samples.iter().map(|s| s.dcm).collect(),
            ));
        }
        let grid = plan.grid()?;
        let phases = plan.phases();
        let mut times = vec![grid.start];
        let mut values = vec![plan.initial_dcm()?];
        let raised = |p: [f64; 3]| [p[0], p[1], p[2] + plan.com_height];
        let last = phases.len().checked_sub(1)?;
        for (i, phase) in phases.iter().enumerate() {
            if i != 0 && i != last && phase.is_double_support() {
                times.push(0.5 * (phase.start + phase.end));
                values.push(raised(phase.mean_position()));
            }
        }
        if phases[last].is_double_support() && grid.end > *times.last().expect("t0") {
            times.push(grid.end);
            values.push(raised(phases[last].mean_position()));
        }
        Some(Self::through(
            times,
            values,
            plan.initial_dcm_velocity(),
            [0.0; 3],
        ))
    }

    /// The segment `t` falls in, strictly inside the knots' span.
    fn segment(&self, t: f64) -> Option<Segment> {
        let n = self.times.len();
        if n < 2 || t <= self.times[0] || t >= self.times[n - 1] {
            return None;
        }
        let i = self.times.partition_point(|&ti| ti <= t) - 1;
        let (t0, t1) = (self.times[i], self.times[i + 1]);
        Some(Segment {
            i,
            h: t1 - t0,
            a: t1 - t,
            b: t - t0,
        })
    }

    /// `f(M_i, M_{i+1}, y_i, y_{i+1})` on each axis of segment `s`.
    fn per_axis(&self, s: &Segment, f: impl Fn(f64, f64, f64, f64) -> f64) -> [f64; 3] {
        std::array::from_fn(|k| {
            f(
                self.curvature[s.i][k],
                self.curvature[s.i + 1][k],
                self.values[s.i][k],
                self.values[s.i + 1][k],
            )
        })
    }

    /// `ξ*(t)`.
    pub fn position(&self, t: f64) -> [f64; 3] {
        let Some(s) = self.segment(t) else {
            return if t <= self.times[0] {
                self.values[0]
            } else {
                *self.values.last().expect("non-empty")
            };
        };
        let (h, a, b) = (s.h, s.a, s.b);
        self.per_axis(&s, |m0, m1, y0, y1| {
            m0 * a.powi(3) / (6.0 * h)
                + m1 * b.powi(3) / (6.0 * h)
                + (y0 / h - m0 * h / 6.0) * a
                + (y1 / h - m1 * h / 6.0) * b
        })
    }

    /// `ξ̇*(t)` (one-sided at the knots; zero outside the knots' span).
    pub fn velocity(&self, t: f64) -> [f64; 3] {
        let Some(s) = self.segment(t) else {
            return [0.0; 3];
        };
        let (h, a, b) = (s.h, s.a, s.b);
        self.per_axis(&s, |m0, m1, y0, y1| {
            -m0 * a * a / (2.0 * h) + m1 * b * b / (2.0 * h) - (y0 / h - m0 * h / 6.0)
                + (y1 / h - m1 * h / 6.0)
        })
    }

    /// `ξ̈*(t)`.
    pub fn acceleration(&self, t: f64) -> [f64; 3] {
        let Some(s) = self.segment(t) else {
            return [0.0; 3];
        };
        let (h, a, b) = (s.h, s.a, s.b);
        self.per_axis(&s, |m0, m1, _, _| (m0 * a + m1 * b) / h)
    }
}

/// Where a time falls: segment `i` of length `h`, with `a = t_{i+1} − t` and `b = t − t_i`.
struct Segment {
    i: usize,
    h: f64,
    a: f64,
    b: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_knots_with_clamped_ends_and_is_c2() {
        let times = vec![0.0, 0.7, 1.5, 2.0, 3.1];
        let values = vec![
            [0.0, 0.0, 0.5],
            [0.1, 0.05, 0.52],
            [0.3, -0.05, 0.55],
            [0.45, 0.02, 0.6],
            [0.6, 0.0, 0.6],
        ];
        let v0 = [0.2, -0.1, 0.0];
        let s = DcmReference::through(times.clone(), values.clone(), v0, [0.0; 3]);
        for (t, v) in times.iter().zip(&values) {
            let p = s.position(*t);
            for k in 0..3 {
                assert!((p[k] - v[k]).abs() < 1e-14, "knot at {t}");
            }
        }
        let e = 1e-7;
        let d0 = s.velocity(e);
        let dn = s.velocity(3.1 - e);
        for k in 0..3 {
            assert!((d0[k] - v0[k]).abs() < 1e-5);
            assert!(dn[k].abs() < 1e-5);
        }
        for &t in &times[1..times.len() - 1] {
            let (vl, vr) = (s.velocity(t - e), s.velocity(t + e));
            let (al, ar) = (s.acceleration(t - e), s.acceleration(t + e));
            for k in 0..3 {
                assert!((vl[k] - vr[k]).abs() < 1e-5, "C1 at {t}");
                assert!((al[k] - ar[k]).abs() < 1e-4, "C2 at {t}");
            }
        }
        // Velocity is the derivative of position.
        let t = 1.234;
        let fd = s.position(t + 1e-6);
        let bd = s.position(t - 1e-6);
        let v = s.velocity(t);
        for k in 0..3 {
            assert!(((fd[k] - bd[k]) / 2e-6 - v[k]).abs() < 1e-6);
        }
        // Holds the last value afterwards.
        assert_eq!(s.position(10.0), values[4]);
    }

    #[test]
    fn a_single_knot_is_constant() {
        let s = DcmReference::through(vec![0.0], vec![[1.0, 2.0, 3.0]], [0.0; 3], [0.0; 3]);
        assert_eq!(s.position(0.5), [1.0, 2.0, 3.0]);
    }
}
