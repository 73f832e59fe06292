//! The swing of a walk over stairs: high enough that every swinging sole, as planned, stays
//! above the stairs and passes a margin above every tread edge it crosses.

use super::stairs::Staircase;
use super::{FootstepError, refuse};
use crate::plan::{Contact, Plan, SwingSettings};
use crate::swing::SwingFeet;

/// The least height at which a swinging sole passes over a tread's edge, m: the planned
/// swing keeps this much for the tracking error of a real foot.
pub const EDGE_CLEARANCE: f64 = 0.005;

/// The lowest swing over stairs, m: on a simulated iCub, 0.2 m treads of 5 cm and a lower
/// swing, the foot (lagging its plan by millimetres to centimetres) catches the riser.
pub const LOWEST_ON_STAIRS: f64 = 0.05;

/// The highest swing the generator will write, m (the plan's own limit).
const HIGHEST: f64 = 0.5;

/// Every sample of the swings, s.
const SAMPLE: f64 = 1e-3;

/// The plan's swing for `staircase`: highest at 40 % of the swing going up (the toe meets
/// the riser before mid-swing) and at 60 % going down (the same motion backwards), and as
/// low as it may be in whole centimetres from [`LOWEST_ON_STAIRS`] up. With the default
/// (3 cm at half the swing) a sole swinging onto 5 cm steps on 0.2 m treads passes 13 mm
/// into the riser.
pub(crate) fn clearing_swing(
    staircase: &Staircase,
    plan: &Plan,
) -> Result<SwingSettings, FootstepError> {
    let apex = if staircase.stairs.rise > 0.0 {
        0.4
    } else {
        0.6
    };
    let with = |height: f64| SwingSettings {
        height,
        apex,
        ..SwingSettings::default()
    };
    // The sole's height is affine in the swing's height at every instant (the same knots,
    // the apex's value moved): two swings give the height each sample needs.
    let low = clearances(staircase, plan, with(0.0));
    let high = clearances(staircase, plan, with(HIGHEST));
    let needs: Vec<f64> = low
        .iter()
        .zip(&high)
        .map(|(l, h)| {
            let rise = h.above - l.above;
            if l.above >= l.wanted() - 1e-9 {
                0.0
            } else if rise > 1e-12 {
                (l.wanted() - l.above) / rise * HIGHEST
            } else {
                f64::INFINITY
            }
        })
        .collect();
    // A sole whose toe rests against a riser at lift-off (a tread one sole long) meets it
    // under any swing that moves forward and up together: no height clears those instants,
    // and the swing clears the rest.
    let reachable = |i: usize| needs[i] <= HIGHEST + 1e-12;
    let needed = (0..needs.len())
        .filter(|&i| reachable(i))
        .map(|i| needs[i])
        .fold(LOWEST_ON_STAIRS, f64::max);
    let mut height = (needed * 100.0 - 1e-9).ceil() / 100.0;
    // Checked on the swing itself; one centimetre more where rounding left it short.
    while height <= HIGHEST + 1e-12 {
        let swing = clearances(staircase, plan, with(height));
        if (0..swing.len()).all(|i| !reachable(i) || swing[i].above >= swing[i].wanted() - 1e-9) {
            return Ok(with(height));
        }
        height += 0.01;
    }
    Err(refuse(
        "stairs",
        format!(
            "no swing up to {HIGHEST} m above the higher contact clears these stairs: lower risers or deeper treads"
        ),
    ))
}

/// A swinging sole at one instant: how far it is above the stairs under it (the level under
/// its highest corner), and whether it passes over an edge into ground higher than it
/// lifted off from (its corners over different levels, the highest above the lift-off's),
/// where it keeps [`EDGE_CLEARANCE`].
#[derive(Debug, Clone, Copy)]
struct Clearance {
    above: f64,
    over_an_edge: bool,
}

impl Clearance {
    /// The least `above` the sole may be.
    fn wanted(&self) -> f64 {
        if self.over_an_edge {
            EDGE_CLEARANCE
        } else {
            0.0
        }
    }
}

/// Every foot in the air, every [`SAMPLE`] of the plan, in the same order for every swing.
fn clearances(staircase: &Staircase, plan: &Plan, swing: SwingSettings) -> Vec<Clearance> {
    let plan = Plan {
        swing,
        ..plan.clone()
    };
    let feet = SwingFeet::new(&plan);
    let (start, end) = plan
        .contacts()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(s, e), (_, c)| {
            (s.min(c.activation), e.max(c.deactivation))
        });
    let samples = ((end - start) / SAMPLE).ceil() as usize;
    let mut out = Vec::new();
    for i in 0..=samples {
        let t = start + i as f64 * SAMPLE;
        for (foot, f) in plan.feet.iter().enumerate() {
            let s = feet.at(foot, t);
            if s.in_contact {
                continue;
            }
            let Some(lifted) = f.contacts.iter().rev().find(|c| c.deactivation <= t) else {
                continue;
            };
            let sole = Contact {
                position: s.position,
                yaw: s.yaw,
                ..lifted.clone()
            };
            let levels: Vec<f64> = sole
                .sole_corners(&plan.sole)
                .into_iter()
                .map(|c| ground_under(staircase, staircase.along([c[0], c[1]])))
                .collect();
            let ground = levels.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let straddles = levels.iter().any(|h| ground - h > 1e-9);
            out.push(Clearance {
                above: s.position[2] - ground,
                over_an_edge: straddles && ground > lifted.position[2] + 1e-9,
            });
        }
    }
    out
}

/// The stairs' height under a sole's corner `along` m along the path: on a tread's edge (to
/// 1e-9 m, where a sole filling its tread stands) the lower of the two levels.
fn ground_under(staircase: &Staircase, along: f64) -> f64 {
    staircase
        .ground_at(along - 1e-9)
        .min(staircase.ground_at(along + 1e-9))
}
