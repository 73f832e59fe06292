//! The unicycle's route to the target: which way the body faces on the straight part
//! (forwards or backwards, whichever takes fewer steps) and the turns on the spot before and
//! after it.

use super::FootstepSettings;
use std::f64::consts::{PI, TAU};

/// The largest target yaw: a full turn, with room for it typed as 6.2832.
pub(crate) const FULL_TURN: f64 = TAU + 1e-3;

/// Below this a target is where the walk starts (m) and a turn is none (rad).
pub(crate) const NOTHING: f64 = 1e-9;

/// The route: turn on the spot from yaw 0 to `heading`, walk `distance` along `direction`
/// facing `heading` (`direction` or its opposite), turn on the spot to `yaw`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Route {
    /// The direction of travel, rad.
    pub direction: f64,
    /// The body's yaw on the straight part, rad (not wrapped: the turn to it is literal).
    pub heading: f64,
    /// Length of the straight part, m.
    pub distance: f64,
    /// The final yaw, rad, as given.
    pub yaw: f64,
}

impl Route {
    /// The route to `[x, y, yaw]` taking the fewest steps, forwards on a tie; forwards
    /// only when `forwards_only` (stairs are climbed facing them).
    pub fn to(target: [f64; 3], forwards_only: bool, s: &FootstepSettings) -> Route {
        let [x, y, yaw] = target;
        let distance = x.hypot(y);
        if distance < NOTHING {
            return Route {
                direction: 0.0,
                heading: 0.0,
                distance: 0.0,
                yaw,
            };
        }
        let direction = y.atan2(x);
        let forwards = Route {
            direction,
            heading: heading_towards(direction, yaw),
            distance,
            yaw,
        };
        if forwards_only {
            return forwards;
        }
        let backwards = Route {
            heading: heading_towards(direction + PI, yaw),
            ..forwards
        };
        if backwards.steps(s) < forwards.steps(s) {
            backwards
        } else {
            forwards
        }
    }

    /// Steps of the turns and of a flat straight part.
    fn steps(&self, s: &FootstepSettings) -> usize {
        turn(0.0, self.heading, s.max_turn).len()
            + straight_steps(self.distance, s.step_length)
            + turn(self.heading, self.yaw, s.max_turn).len()
    }
}

/// Of the yaws that face `direction` (it plus whole turns), the one that turns least from 0
/// and then to `yaw`; on a tie, the one closest to 0.
fn heading_towards(direction: f64, yaw: f64) -> f64 {
    let cost = |h: f64| (h.abs() + (yaw - h).abs(), h.abs());
    (-3..=3)
        .map(|k| direction + TAU * f64::from(k))
        .min_by(|a, b| cost(*a).partial_cmp(&cost(*b)).expect("finite"))
        .expect("candidates")
}

/// The yaws after each step of a turn on the spot from `from` to `to`: as few steps as
/// `max_turn` allows, all alike, the last exactly `to`.
pub(crate) fn turn(from: f64, to: f64, max_turn: f64) -> Vec<f64> {
    let angle = to - from;
    if angle.abs() < NOTHING {
        return Vec::new();
    }
    let n = (angle.abs() / max_turn - 1e-9).ceil().max(1.0) as usize;
    (1..=n)
        .map(|i| {
            if i == n {
                to
            } else {
                from + angle * i as f64 / n as f64
            }
        })
        .collect()
}

/// Steps of a flat straight walk of `distance`.
pub(crate) fn straight_steps(distance: f64, step_length: f64) -> usize {
    if distance < NOTHING {
        0
    } else {
        (distance / step_length - 1e-9).ceil().max(1.0) as usize
    }
}

/// An angle in (−π, π].
pub(crate) fn wrap(angle: f64) -> f64 {
    let a = angle.rem_euclid(TAU);
    if a > PI { a - TAU } else { a }
}
