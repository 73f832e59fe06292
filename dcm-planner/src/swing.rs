//! The swing feet: where every foot is at any instant of a plan, on the ground or in the air.
//!
//! From a contact's deactivation to the same foot's next activation the foot swings: its
//! horizontal position and yaw follow a quintic in time from rest to rest (minimum jerk; the
//! yaw along the shorter angle), its height two quintics joined at the apex: from the lift-off
//! height `z_a` (at rest) up to `max(z_a, z_b) + height` at the fraction `apex` of the swing
//! (vertical velocity and acceleration zero there), then down to the touchdown height `z_b`,
//! arriving at `−landing_velocity` with zero acceleration. On the ground a foot is at its
//! contact, at rest.
//!
//! A replan that moves a landing while the foot is in the air ([`SwingFeet::replanned`])
//! continues the swing from the foot's position, velocity and acceleration at the replan's
//! instant, by quintics to the new landing (through the apex when it is still ahead).

use crate::plan::{Contact, Plan, SwingSettings, TIME_EPSILON};

/// A foot's state at one instant.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootState {
    /// The sole's origin (the foot frame), m.
    pub position: [f64; 3],
    /// The rotation about the vertical, rad: continuous along the walk (a turn through ±π
    /// carries on past it), so equal to the contact's written yaw up to whole turns.
    pub yaw: f64,
    /// m/s.
    pub velocity: [f64; 3],
    /// rad/s.
    pub yaw_rate: f64,
    /// m/s².
    pub acceleration: [f64; 3],
    /// rad/s².
    pub yaw_acceleration: f64,
    /// On the ground (from a contact's activation to its deactivation, both included).
    pub in_contact: bool,
}

impl FootState {
    /// Every number NaN, in the air: the state at no time at all.
    pub const NAN: FootState = FootState {
        position: [f64::NAN; 3],
        yaw: f64::NAN,
        velocity: [f64::NAN; 3],
        yaw_rate: f64::NAN,
        acceleration: [f64::NAN; 3],
        yaw_acceleration: f64::NAN,
        in_contact: false,
    };

    fn at_rest(position: [f64; 3], yaw: f64, in_contact: bool) -> Self {
        FootState {
            position,
            yaw,
            velocity: [0.0; 3],
            yaw_rate: 0.0,
            acceleration: [0.0; 3],
            yaw_acceleration: 0.0,
            in_contact,
        }
    }
}

/// `c₀ + c₁τ + … + c₅τ⁵`.
type Quintic = [f64; 6];

/// The quintic over `[0, duration]` from value, rate and acceleration `from` to `to`.
fn quintic(from: [f64; 3], to: [f64; 3], duration: f64) -> Quintic {
    let d = duration;
    let [p0, v0, a0] = from;
    let [p1, v1, a1] = to;
    let h = p1 - p0 - v0 * d - 0.5 * a0 * d * d;
    let dv = (v1 - v0 - a0 * d) * d;
    let da = (a1 - a0) * d * d;
    let d3 = d * d * d;
    [
        p0,
        v0,
        0.5 * a0,
        (10.0 * h - 4.0 * dv + 0.5 * da) / d3,
        (-15.0 * h + 7.0 * dv - da) / (d3 * d),
        (6.0 * h - 3.0 * dv + 0.5 * da) / (d3 * d * d),
    ]
}

/// Value, rate and acceleration of `c` at `τ`.
fn evaluate(c: &Quintic, tau: f64) -> [f64; 3] {
    let mut value = 0.0;
    let mut rate = 0.0;
    let mut acceleration = 0.0;
    for i in (0..6).rev() {
        acceleration = acceleration * tau + 2.0 * rate;
        rate = rate * tau + value;
        value = value * tau + c[i];
    }
    [value, rate, acceleration]
}

/// The same polynomial in `τ − shift` (a Taylor shift).
fn shifted(c: &Quintic, shift: f64) -> Quintic {
    let mut out = *c;
    // Repeated synthetic division by (τ − shift).
    for i in 0..6 {
        for j in (i..5).rev() {
            out[j] += shift * out[j + 1];
        }
    }
    out
}

/// Part of a swing: each axis (x, y, z, yaw) a quintic in `t − start`, up to `end`.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
struct Piece {
    start: f64,
    end: f64,
    axes: [Quintic; 4],
}

/// A foot's motion between two contacts, lift-off to touchdown.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
struct Swing {
    lift_off: f64,
    touchdown: f64,
    /// In time order, end to start, the last ending at `touchdown`.
    pieces: Vec<Piece>,
}

/// A contact as the swings use it: its yaw continued along the foot's walk.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
struct Stance {
    activation: f64,
    deactivation: f64,
    position: [f64; 3],
    yaw: f64,
}

#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq)]
struct FootMotion {
    name: String,
    stances: Vec<Stance>,
    /// `swings[i]` from `stances[i]` to `stances[i + 1]`.
    swings: Vec<Swing>,
}

/// Every foot of a plan over its whole horizon, in the plan's order of feet.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SwingFeet {
    feet: Vec<FootMotion>,
    settings: SwingSettings,
    /// The plan's horizon `[t₀, T]`: before it a foot is where it is at `t₀`, after it where
    /// it is at `T`.
    horizon: [f64; 2],
}

/// `angle` brought into `(−π, π]`.
fn wrapped(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let a = angle - TAU * (angle / TAU).round();
    if a <= -PI { a + TAU } else { a }
}

/// The foot's contacts with their yaws continued: each the written one plus the whole turns
/// that put it within half a turn of the one before.
fn stances(contacts: &[Contact]) -> Vec<Stance> {
    let mut turns = 0.0;
    let mut out: Vec<Stance> = Vec::with_capacity(contacts.len());
    for (i, c) in contacts.iter().enumerate() {
        if i > 0 {
            let before = contacts[i - 1].yaw;
            let ahead = before + wrapped(c.yaw - before);
            turns += ((ahead - c.yaw) / std::f64::consts::TAU).round();
        }
        out.push(Stance {
            activation: c.activation,
            deactivation: c.deactivation,
            position: c.position,
            yaw: c.yaw + std::f64::consts::TAU * turns,
        });
    }
    out
}

impl Swing {
    /// The whole swing from `a` to `b`, from rest.
    fn between(a: &Stance, b: &Stance, s: &SwingSettings) -> Swing {
        let from = |i: usize| [if i < 3 { a.position[i] } else { a.yaw }, 0.0, 0.0];
        Swing::towards(a, from, a.deactivation, b, s)
    }

    /// The swing from `a` to `b`, at `state(axis)` (value, rate and acceleration of x, y, z,
    /// yaw) at `now`: quintics from there to `b` at rest, the height through the apex
    /// `max(z_a, z_b) + height` at the fraction `apex` of the swing while that is ahead.
    fn towards(
        a: &Stance,
        state: impl Fn(usize) -> [f64; 3],
        now: f64,
        b: &Stance,
        s: &SwingSettings,
    ) -> Swing {
        let (lift_off, touchdown) = (a.deactivation, b.activation);
        let mut swing = Swing {
            lift_off,
            touchdown,
            pieces: Vec::with_capacity(2),
        };
        if touchdown - now <= TIME_EPSILON {
            return swing;
        }
        let apex_time = lift_off + s.apex * (touchdown - lift_off);
        let to = |i: usize| [if i < 3 { b.position[i] } else { b.yaw }, 0.0, 0.0];
        let rest_of = |i: usize| quintic(state(i), to(i), touchdown - now);
        let landing = [b.position[2], -s.landing_velocity, 0.0];
        if now < apex_time - TIME_EPSILON {
            let top = [a.position[2].max(b.position[2]) + s.height, 0.0, 0.0];
            let rising = [
                rest_of(0),
                rest_of(1),
                quintic(state(2), top, apex_time - now),
                rest_of(3),
            ];
            let later = |c: &Quintic| shifted(c, apex_time - now);
            let falling = [
                later(&rising[0]),
                later(&rising[1]),
                quintic(top, landing, touchdown - apex_time),
                later(&rising[3]),
            ];
            swing.pieces.push(Piece {
                start: now,
                end: apex_time,
                axes: rising,
            });
            swing.pieces.push(Piece {
                start: apex_time,
                end: touchdown,
                axes: falling,
            });
        } else {
            let axes = [
                rest_of(0),
                rest_of(1),
                quintic(state(2), landing, touchdown - now),
                rest_of(3),
            ];
            swing.pieces.push(Piece {
                start: now,
                end: touchdown,
                axes,
            });
        }
        swing
    }

    /// The swing as it was up to `now`, then from its state there to `b` ([`Swing::towards`]).
    fn continued(&self, a: &Stance, now: f64, b: &Stance, s: &SwingSettings) -> Swing {
        let state = self.state(now);
        let mut swing = Swing::towards(a, |i| state[i], now, b, s);
        let mut past: Vec<Piece> = self
            .pieces
            .iter()
            .filter(|p| p.start < now)
            .cloned()
            .collect();
        if let Some(last) = past.last_mut() {
            last.end = now;
        }
        past.append(&mut swing.pieces);
        swing.pieces = past;
        swing
    }

    /// Value, rate and acceleration of x, y, z and yaw at `t` inside the swing.
    fn state(&self, t: f64) -> [[f64; 3]; 4] {
        let piece = self
            .pieces
            .iter()
            .find(|p| t <= p.end)
            .or(self.pieces.last())
            .expect("a swing of some duration has pieces");
        std::array::from_fn(|i| evaluate(&piece.axes[i], t - piece.start))
    }
}

impl FootMotion {
    fn new(name: &str, contacts: &[Contact], s: &SwingSettings) -> Self {
        let stances = stances(contacts);
        let swings = stances
            .windows(2)
            .map(|w| Swing::between(&w[0], &w[1], s))
            .collect();
        FootMotion {
            name: name.to_string(),
            stances,
            swings,
        }
    }

    fn at(&self, t: f64) -> FootState {
        let after = self
            .stances
            .partition_point(|c| c.activation <= t + TIME_EPSILON);
        let Some(i) = after.checked_sub(1) else {
            let first = &self.stances[0];
            return FootState::at_rest(first.position, first.yaw, false);
        };
        let stance = &self.stances[i];
        if t <= stance.deactivation + TIME_EPSILON {
            return FootState::at_rest(stance.position, stance.yaw, true);
        }
        match self.swings.get(i) {
            Some(swing) if !swing.pieces.is_empty() => {
                let [x, y, z, yaw] = swing.state(t);
                FootState {
                    position: [x[0], y[0], z[0]],
                    yaw: yaw[0],
                    velocity: [x[1], y[1], z[1]],
                    yaw_rate: yaw[1],
                    acceleration: [x[2], y[2], z[2]],
                    yaw_acceleration: yaw[2],
                    in_contact: false,
                }
            }
            _ => FootState::at_rest(stance.position, stance.yaw, false),
        }
    }
}

impl SwingFeet {
    /// The feet of `plan`, with its contacts as written.
    pub fn new(plan: &Plan) -> Self {
        let start = plan.contacts().map(|(_, c)| c.activation);
        let end = plan.contacts().map(|(_, c)| c.deactivation);
        let (start, end) = (
            start.fold(f64::INFINITY, f64::min),
            end.fold(f64::NEG_INFINITY, f64::max),
        );
        SwingFeet {
            feet: plan
                .feet
                .iter()
                .map(|f| FootMotion::new(&f.name, &f.contacts, &plan.swing))
                .collect(),
            settings: plan.swing,
            horizon: [start, end],
        }
    }

    /// The feet after a replan at `now` whose contacts are `landed` (the same plan, some
    /// contacts moved): a swing whose landing moved is continued from the foot's state at
    /// `now` when the foot is in the air then, planned anew when it lifts off later; every
    /// other swing, and the past, stays as it was.
    pub fn replanned(&self, landed: &Plan, now: f64) -> Self {
        let mut out = self.clone();
        for (motion, foot) in out.feet.iter_mut().zip(&landed.feet) {
            let new = stances(&foot.contacts);
            if new == motion.stances {
                continue;
            }
            for i in 0..motion.swings.len() {
                let (a, b) = (&new[i], &new[i + 1]);
                if a == &motion.stances[i] && b == &motion.stances[i + 1] {
                    continue;
                }
                let old = &motion.swings[i];
                let in_the_air = old.lift_off + TIME_EPSILON < now
                    && now < old.touchdown - TIME_EPSILON
                    && !old.pieces.is_empty();
                motion.swings[i] = if in_the_air {
                    old.continued(a, now, b, &self.settings)
                } else {
                    Swing::between(a, b, &self.settings)
                };
            }
            motion.stances = new;
        }
        out
    }

    /// How many feet.
    pub fn len(&self) -> usize {
        self.feet.len()
    }

    /// Whether there are no feet (never, for a valid plan).
    pub fn is_empty(&self) -> bool {
        self.feet.is_empty()
    }

    /// The name of foot `foot` (`None` past the last).
    pub fn name(&self, foot: usize) -> Option<&str> {
        self.feet.get(foot).map(|f| f.name.as_str())
    }

    /// The feet's names, in the plan's order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.feet.iter().map(|f| f.name.as_str())
    }

    /// The state of foot `foot` (the plan's order) at `t`; before the plan's horizon as at its
    /// start, after it as at its end; NaN everywhere, in the air, for a NaN `t`. No allocation.
    ///
    /// # Panics
    /// If `foot` is not below [`SwingFeet::len`].
    pub fn at(&self, foot: usize, t: f64) -> FootState {
        if t.is_nan() {
            return FootState::NAN;
        }
        let t = t.clamp(self.horizon[0], self.horizon[1]);
        self.feet[foot].at(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quintic_meets_its_ends_and_a_shift_is_the_same_polynomial() {
        let c = quintic([1.0, -2.0, 3.0], [0.5, 0.25, -1.0], 0.7);
        let at = |tau| evaluate(&c, tau);
        for (got, want) in at(0.0).iter().zip([1.0, -2.0, 3.0]) {
            assert!((got - want).abs() < 1e-12, "{got} {want}");
        }
        for (got, want) in at(0.7).iter().zip([0.5, 0.25, -1.0]) {
            assert!((got - want).abs() < 1e-10, "{got} {want}");
        }
        let d = shifted(&c, 0.3);
        for tau in [0.0, 0.1, 0.4] {
            let (p, q) = (evaluate(&d, tau), at(tau + 0.3));
            for i in 0..3 {
                assert!((p[i] - q[i]).abs() < 1e-10, "{p:?} {q:?}");
            }
        }
    }

    #[test]
    fn angles_wrap_into_the_half_open_turn() {
        use std::f64::consts::PI;
        assert!((wrapped(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert_eq!(wrapped(-PI), PI);
        assert_eq!(wrapped(0.25), 0.25);
    }
}
