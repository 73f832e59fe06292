//! Stairs on the walk's straight part: where they stand, where the body steps along them
//! (one foot per tread when a step spans a tread, else both, each sole whole on its tread)
//! and the step-adjustment box that keeps each sole on its tread.

use super::route::NOTHING;
use super::{FootstepError, FootstepSettings, Stairs, refuse};
use crate::plan::{AdjustmentBox, Contact, Sole};

/// A staircase across the walk's straight part, which starts at the origin and runs along
/// `direction`. Distances are along the path from the origin: level 0 is the ground before
/// the first riser, level `i` (1 to `steps − 1`) the tread between risers `i` and `i + 1`,
/// level `steps` the top (or bottom) landing after the last riser, which carries on past
/// the target. Each level stands `rise` above the one before.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Staircase {
    /// The direction of the path, rad.
    pub direction: f64,
    /// Distance from the origin to the first riser, m.
    pub first_riser: f64,
    /// The stairs.
    pub stairs: Stairs,
}

/// A point the body steps to on the straight part: its distance along the path and level.
pub(crate) type Station = (f64, usize);

impl Staircase {
    /// The height of `level`, m.
    pub fn height(&self, level: usize) -> f64 {
        level as f64 * self.stairs.rise
    }

    /// Where `level` begins and ends along the path, m (unbounded before the first riser
    /// and past the last).
    pub fn extent(&self, level: usize) -> (f64, f64) {
        let riser = |i: usize| self.first_riser + (i - 1) as f64 * self.stairs.tread;
        let start = if level == 0 {
            f64::NEG_INFINITY
        } else {
            riser(level)
        };
        let end = if level >= self.stairs.steps {
            f64::INFINITY
        } else {
            riser(level + 1)
        };
        (start, end)
    }

    /// The height of the stairs at `along` m along the path (a riser's edge belongs to the
    /// level it leads to).
    pub fn ground_at(&self, along: f64) -> f64 {
        let past = along - self.first_riser;
        if past < 0.0 {
            return 0.0;
        }
        let level = ((past / self.stairs.tread).floor() as usize + 1).min(self.stairs.steps);
        self.height(level)
    }

    /// How far along the path the point `p` lies, m.
    pub fn along(&self, p: [f64; 2]) -> f64 {
        let (s, c) = self.direction.sin_cos();
        p[0] * c + p[1] * s
    }

    /// The range along the path that a sole covers, m.
    pub fn covered(&self, contact: &Contact, sole: &Sole) -> (f64, f64) {
        contact
            .sole_corners(sole)
            .iter()
            .map(|c| self.along([c[0], c[1]]))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    }
}

/// How the body crosses the treads: `pitch` between stations on flat ground before the
/// stairs, `gap` from the last station before a riser to the first after it, `inset` from a
/// tread's start to its first station; `one_per_tread` when a step spans a whole tread.
struct Pattern {
    pitch: f64,
    gap: f64,
    inset: f64,
    one_per_tread: bool,
}

fn pattern(stairs: &Stairs, s: &FootstepSettings) -> Pattern {
    let (tread, sole, step) = (stairs.tread, s.foot[0], s.step_length);
    let one_per_tread = tread <= step;
    let mut margin = s.stairs_margin.min((tread - sole) / 2.0);
    if !one_per_tread {
        margin = margin.min((step - sole) / 2.0);
    }
    let margin = margin.max(0.0);
    if one_per_tread {
        Pattern {
            pitch: tread,
            gap: tread,
            inset: tread / 2.0,
            one_per_tread,
        }
    } else {
        Pattern {
            pitch: step,
            gap: sole + 2.0 * margin,
            inset: sole / 2.0 + margin,
            one_per_tread,
        }
    }
}

/// Places the stairs along `direction` so that the feet, reaching `reach` along it from
/// the origin before they walk, keep at least the approach from the first riser and the
/// flat steps before it are regular; returns the staircase and the stations up to
/// `distance` (`None`: the first station past the last riser). The first station is after the origin.
pub(crate) fn place(
    stairs: Stairs,
    direction: f64,
    reach: f64,
    distance: Option<f64>,
    s: &FootstepSettings,
) -> Result<(Staircase, Vec<Station>, f64), FootstepError> {
    let p = pattern(&stairs, s);
    let needed = reach + s.stairs_approach - p.gap + p.inset;
    let flat_steps = (needed / p.pitch - 1e-9).ceil().max(0.0) as usize;
    let first_riser = flat_steps as f64 * p.pitch + p.gap - p.inset;
    let staircase = Staircase {
        direction,
        first_riser,
        stairs,
    };
    let top = stairs.steps;
    let (start, _) = staircase.extent(top);
    let first = if p.one_per_tread {
        start + stairs.tread / 2.0
    } else {
        start + p.inset
    };
    let distance = distance.unwrap_or(first);
    let landing_start = staircase.extent(top).0 + s.foot[0] / 2.0;
    if distance < landing_start - NOTHING {
        return Err(refuse(
            "stairs",
            format!(
                "the stairs reach {landing_start} m along the path to the target's sole, but the target is {distance} m away: a target farther along, or fewer steps"
            ),
        ));
    }
    let mut stations: Vec<Station> = (1..=flat_steps).map(|k| (k as f64 * p.pitch, 0)).collect();
    for level in 1..top {
        stations.extend(tread_stations(&staircase, level, &p, s.step_length));
    }
    let first = first.min(distance);
    stations.push((first, top));
    stations.extend(fill(first, distance, s.step_length).map(|v| (v, top)));
    Ok((staircase, stations, distance))
}

/// The stations on tread `level`: its middle, or from its first to its last place with the
/// margin, no farther apart than a step.
fn tread_stations(
    staircase: &Staircase,
    level: usize,
    p: &Pattern,
    step_length: f64,
) -> Vec<Station> {
    let (start, end) = staircase.extent(level);
    if p.one_per_tread {
        return vec![((start + end) / 2.0, level)];
    }
    let (first, last) = (start + p.inset, end - p.inset);
    std::iter::once(first)
        .chain(fill(first, last, step_length))
        .map(|v| (v, level))
        .collect()
}

/// Points after `from` up to `to`, evenly, no farther apart than `step_length`, the last
/// exactly `to` (none when `to` is `from`).
pub(crate) fn fill(from: f64, to: f64, step_length: f64) -> impl Iterator<Item = f64> {
    let n = super::route::straight_steps(to - from, step_length);
    (1..=n).map(move |k| {
        if k == n {
            to
        } else {
            from + (to - from) * k as f64 / n as f64
        }
    })
}

/// The step-adjustment box of `contact` on `level`: the default box, cut so that no
/// displacement within it moves the sole off its level. A sole along the path is cut along
/// its length only; a turned one (at a turn on the spot) is shrunk whole.
pub(crate) fn adjust_box(
    staircase: &Staircase,
    contact: &Contact,
    sole: &Sole,
    level: usize,
    default: AdjustmentBox,
) -> AdjustmentBox {
    let (start, end) = staircase.extent(level);
    let (lo, hi) = staircase.covered(contact, sole);
    let (behind, ahead) = ((lo - start).max(0.0), (end - hi).max(0.0));
    let (sin, cos) = (contact.yaw - staircase.direction).sin_cos();
    if sin.abs() < 1e-9 {
        let (back, front) = if cos > 0.0 {
            (behind, ahead)
        } else {
            (ahead, behind)
        };
        return AdjustmentBox {
            x: [default.x[0].max(-back), default.x[1].min(front)],
            y: default.y,
        };
    }
    // The displacement along the path of d in the foot frame: d_x cos − d_y sin.
    let along = |x: f64, y: f64| x * cos - y * sin;
    let corners = [
        along(default.x[0], default.y[0]),
        along(default.x[0], default.y[1]),
        along(default.x[1], default.y[0]),
        along(default.x[1], default.y[1]),
    ];
    let most_back = -corners.iter().copied().fold(0.0, f64::min);
    let most_ahead = corners.iter().copied().fold(0.0, f64::max);
    let mut k: f64 = 1.0;
    if most_back > behind {
        k = k.min(behind / most_back);
    }
    if most_ahead > ahead {
        k = k.min(ahead / most_ahead);
    }
    AdjustmentBox {
        x: [default.x[0] * k, default.x[1] * k],
        y: [default.y[0] * k, default.y[1] * k],
    }
}

/// The box to 1e-12 m, inward (so that it never grows past what keeps the sole on).
pub(crate) fn rounded_in(b: AdjustmentBox) -> AdjustmentBox {
    let lo = |v: f64| (v * 1e12).ceil() / 1e12;
    let hi = |v: f64| (v * 1e12).floor() / 1e12;
    AdjustmentBox {
        x: [lo(b.x[0]).min(0.0), hi(b.x[1]).max(0.0)],
        y: [lo(b.y[0]).min(0.0), hi(b.y[1]).max(0.0)],
    }
}
