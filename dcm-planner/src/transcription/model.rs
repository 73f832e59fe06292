//! The DCM model's non-linear pieces and their derivatives, shared by the sets.

use super::Scalar;
use crate::plan::Integrator;

/// The DCM gain `a(ω, u) = ω − u/ω` of eq. (6), `ξ̇ = a (ξ − r)`, with its partial
/// derivatives (`a_uu = 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DcmGain {
    /// `a`.
    pub value: f64,
    /// `∂a/∂ω`.
    pub d_omega: f64,
    /// `∂a/∂u`.
    pub d_u: f64,
    /// `∂²a/∂ω²`.
    pub d_omega_omega: f64,
    /// `∂²a/∂ω∂u`.
    pub d_omega_u: f64,
}

impl DcmGain {
    /// The gain at `(ω, u)`.
    pub fn at(omega: f64, u: f64) -> Self {
        let inv = 1.0 / omega;
        Self {
            value: omega - u * inv,
            d_omega: 1.0 + u * inv * inv,
            d_u: -inv,
            d_omega_omega: -2.0 * u * inv * inv * inv,
            d_omega_u: inv * inv,
        }
    }

    /// `a` for any number type.
    pub fn model<D: Scalar>(omega: D, u: D) -> D {
        omega - u / omega
    }
}

/// One interval's propagation factor `φ(ω, u)`: `ξ_{k+1} = r + (ξ − r) φ`, with its
/// derivatives. Euler: `φ = 1 + δt (ω − u/ω)`; exact: `φ = ω/(ω + δt u) · exp(ω δt + u δt²/2)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Propagation {
    /// `φ`.
    pub value: f64,
    /// `∂φ/∂ω`.
    pub d_omega: f64,
    /// `∂φ/∂u`.
    pub d_u: f64,
    /// `∂²φ/∂ω²`.
    pub d_omega_omega: f64,
    /// `∂²φ/∂ω∂u`.
    pub d_omega_u: f64,
    /// `∂²φ/∂u²` (structurally zero for Euler).
    pub d_u_u: f64,
}

impl Propagation {
    /// `φ` and its derivatives at `(ω, u)` for a step `dt`.
    pub fn at(integrator: Integrator, dt: f64, omega: f64, u: f64) -> Self {
        match integrator {
            Integrator::Euler => {
                let a = DcmGain::at(omega, u);
                Self {
                    value: 1.0 + dt * a.value,
                    d_omega: dt * a.d_omega,
                    d_u: dt * a.d_u,
                    d_omega_omega: dt * a.d_omega_omega,
                    d_omega_u: dt * a.d_omega_u,
                    d_u_u: 0.0,
                }
            }
            Integrator::Exact => {
                // ln φ = ln ω − ln w + ω δt + u δt²/2 with w = ω + δt u.
                let w = omega + dt * u;
                let phi = omega / w * (omega * dt + u * dt * dt / 2.0).exp();
                let l_w = 1.0 / omega - 1.0 / w + dt;
                let l_u = -dt / w + dt * dt / 2.0;
                let l_ww = -1.0 / (omega * omega) + 1.0 / (w * w);
                let l_wu = dt / (w * w);
                let l_uu = dt * dt / (w * w);
                Self {
                    value: phi,
                    d_omega: phi * l_w,
                    d_u: phi * l_u,
                    d_omega_omega: phi * (l_w * l_w + l_ww),
                    d_omega_u: phi * (l_w * l_u + l_wu),
                    d_u_u: phi * (l_u * l_u + l_uu),
                }
            }
        }
    }

    /// `φ` for any number type.
    pub fn model<D: Scalar>(integrator: Integrator, dt: f64, omega: D, u: D) -> D {
        match integrator {
            Integrator::Euler => DcmGain::model(omega, u) * dt + 1.0,
            Integrator::Exact => {
                omega / (omega + u * dt) * (omega * dt + u * (dt * dt / 2.0)).exp()
            }
        }
    }

    /// Whether `∂²φ/∂u²` is structurally non-zero.
    pub fn has_u_u(integrator: Integrator) -> bool {
        integrator == Integrator::Exact
    }

    /// `φ` of an interval of length `dt` entered `offset` after its start (a replan at an
    /// instant between nodes): `ξ_{k+1} = r + (ξ(t) − r) φ` from the state at
    /// `t = t_k + offset`, where `ω` is `ω(t)` and the inputs are held over the interval.
    ///
    /// Exact: the exact step over what is left, `dt − offset`. Euler: the rest of the same
    /// Euler step, so that a replan from the planned state lands on the plan's next node.
    /// The plan's dense output is the line `ξ(t) = ξ_k + τ a_k (ξ_k − r)`, `a_k = a(ω_k, u)`,
    /// `ω_k = ω(t) − τ u`; so `ξ(t) − r = (ξ_k − r)(1 + τ a_k)` and
    /// `φ = (1 + dt a_k) / (1 + τ a_k)`. Its derivatives follow by the chain rule through
    /// `a_k(ω, u)`: `a_ω = A_ω`, `a_u = A_u − τ A_ω`, `a_ωω = A_ωω`, `a_ωu = A_ωu − τ A_ωω`,
    /// `a_uu = τ² A_ωω − 2τ A_ωu` (with `A` the gain at `(ω_k, u)`), and through
    /// `g(a) = (1 + dt a)/(1 + τ a)`: `g' = (dt − τ)/(1 + τ a)²`, `g'' = −2τ g'/(1 + τ a)`.
    pub fn resumed(integrator: Integrator, dt: f64, offset: f64, omega: f64, u: f64) -> Self {
        match integrator {
            Integrator::Exact => Self::at(Integrator::Exact, dt - offset, omega, u),
            Integrator::Euler => {
                let tau = offset;
                let g = DcmGain::at(omega - tau * u, u);
                let (a_w, a_u) = (g.d_omega, g.d_u - tau * g.d_omega);
                let a_ww = g.d_omega_omega;
                let a_wu = g.d_omega_u - tau * g.d_omega_omega;
                let a_uu = tau * tau * g.d_omega_omega - 2.0 * tau * g.d_omega_u;
                let den = 1.0 + tau * g.value;
                let d1 = (dt - tau) / (den * den);
                let d2 = -2.0 * tau * d1 / den;
                Self {
                    value: (1.0 + dt * g.value) / den,
                    d_omega: d1 * a_w,
                    d_u: d1 * a_u,
                    d_omega_omega: d2 * a_w * a_w + d1 * a_ww,
                    d_omega_u: d2 * a_w * a_u + d1 * a_wu,
                    d_u_u: d2 * a_u * a_u + d1 * a_uu,
                }
            }
        }
    }

    /// [`Propagation::resumed`] for any number type.
    pub fn model_resumed<D: Scalar>(
        integrator: Integrator,
        dt: f64,
        offset: f64,
        omega: D,
        u: D,
    ) -> D {
        match integrator {
            Integrator::Exact => Self::model(Integrator::Exact, dt - offset, omega, u),
            Integrator::Euler => {
                let a = DcmGain::model(omega - u * offset, u);
                (a * dt + 1.0) / (a * offset + 1.0)
            }
        }
    }

    /// [`Propagation::resumed`] with the step `dt` a variable (step timing): `φ` and its
    /// derivatives in `(ω, u)`, and those in `dt` ([`StepRate`]). The offset stays fixed,
    /// so the time left in the interval is `dt − offset`.
    ///
    /// Exact, with `s = dt − offset`, `w = ω + s u` and `ln φ = ln ω − ln w + ω s + u s²/2`:
    /// `l_s = ω + u s − u/w`, `l_ss = u + u²/w²`, `l_sω = 1 + u/w²`, `l_su = s − ω/w²`, and
    /// `φ_s = φ l_s`, `φ_ss = φ (l_s² + l_ss)`, `φ_sω = φ (l_s l_ω + l_sω)`,
    /// `φ_su = φ (l_s l_u + l_su)`. Euler, `φ = (1 + dt a)/(1 + τ a)` (`τ` the offset):
    /// `φ_dt = a/(1 + τ a)`, `φ_dt dt = 0`, and through `a`: `∂φ_dt/∂a = 1/(1 + τ a)²`.
    pub fn timed(
        integrator: Integrator,
        dt: f64,
        offset: f64,
        omega: f64,
        u: f64,
    ) -> (Self, StepRate) {
        let p = Self::resumed(integrator, dt, offset, omega, u);
        let rate = match integrator {
            Integrator::Exact => {
                let s = dt - offset;
                let w = omega + s * u;
                let l_w = 1.0 / omega - 1.0 / w + s;
                let l_u = -s / w + s * s / 2.0;
                let l_s = omega + u * s - u / w;
                let l_ss = u + u * u / (w * w);
                let l_sw = 1.0 + u / (w * w);
                let l_su = s - omega / (w * w);
                let phi = p.value;
                StepRate {
                    d_dt: phi * l_s,
                    d_dt_dt: phi * (l_s * l_s + l_ss),
                    d_dt_omega: phi * (l_s * l_w + l_sw),
                    d_dt_u: phi * (l_s * l_u + l_su),
                }
            }
            Integrator::Euler => {
                let tau = offset;
                let g = DcmGain::at(omega - tau * u, u);
                let (a_w, a_u) = (g.d_omega, g.d_u - tau * g.d_omega);
                let den = 1.0 + tau * g.value;
                let h1 = 1.0 / (den * den);
                StepRate {
                    d_dt: g.value / den,
                    d_dt_dt: 0.0,
                    d_dt_omega: h1 * a_w,
                    d_dt_u: h1 * a_u,
                }
            }
        };
        (p, rate)
    }

    /// [`Propagation::model_resumed`] with the step `dt` of any number type.
    pub fn model_timed<D: Scalar>(integrator: Integrator, dt: D, offset: f64, omega: D, u: D) -> D {
        match integrator {
            Integrator::Exact => {
                let s = dt - offset;
                omega / (omega + u * s) * (omega * s + u * s * s * 0.5).exp()
            }
            Integrator::Euler => {
                let a = DcmGain::model(omega - u * offset, u);
                (a * dt + 1.0) / (a * offset + 1.0)
            }
        }
    }

    /// Whether `∂²φ/∂dt²` is structurally non-zero.
    pub fn has_dt_dt(integrator: Integrator) -> bool {
        integrator == Integrator::Exact
    }
}

/// The derivatives of an interval's propagation factor `φ` in its step `dt`
/// ([`Propagation::timed`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRate {
    /// `∂φ/∂dt`.
    pub d_dt: f64,
    /// `∂²φ/∂dt²` (structurally zero for Euler).
    pub d_dt_dt: f64,
    /// `∂²φ/∂dt∂ω`.
    pub d_dt_omega: f64,
    /// `∂²φ/∂dt∂u`.
    pub d_dt_u: f64,
}
