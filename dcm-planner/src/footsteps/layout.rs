//! The walk laid out: the body's poses step by step (turn, straight part, turn), the feet
//! placed on either side of them in turn, and the times of the steps on the sampling grid.

use super::route::{NOTHING, Route, turn, wrap};
use super::stairs::{self, Staircase, Station};
use super::{DEFAULT_DISTANCE, FootstepError, FootstepSettings, refuse, ticks};
use crate::plan::{Contact, Foot, Plan, Sole, StepAdjustment, round_time};

/// Where the body stands after a step: between the feet, facing `yaw` (not wrapped), on
/// `level` of the stairs (0 without).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pose {
    xy: [f64; 2],
    z: f64,
    yaw: f64,
    level: usize,
}

impl Pose {
    /// The footprint of the foot on `side` (1 left, −1 right), `width` apart from the other.
    fn foot(&self, side: f64, width: f64) -> Contact {
        let (s, c) = self.yaw.sin_cos();
        let half = side * width / 2.0;
        Contact {
            position: [
                rounded(self.xy[0] - s * half),
                rounded(self.xy[1] + c * half),
                rounded(self.z),
            ],
            yaw: rounded(wrap(self.yaw)),
            activation: 0.0,
            deactivation: 0.0,
            adjust: None,
        }
    }
}

/// `v` to 1e-12 (m or rad), so that the file reads 0.07, not 0.07000000000000001.
fn rounded(v: f64) -> f64 {
    // + 0.0: no −0.0 in the file.
    (v * 1e12).round() / 1e12 + 0.0
}

/// The walk: the body's start pose and its pose after every step, the side of the first
/// foot to step (1 left, −1 right), the stairs.
pub(crate) struct Walk {
    poses: Vec<Pose>,
    first_side: f64,
    pub staircase: Option<Staircase>,
}

/// Lays out the walk of `s` (validated).
pub(crate) fn lay_out(s: &FootstepSettings) -> Result<Walk, FootstepError> {
    let route = match s.to {
        Some(target) => Route::to(target, s.stairs.is_some(), s),
        None => Route {
            direction: 0.0,
            heading: 0.0,
            distance: DEFAULT_DISTANCE,
            yaw: 0.0,
        },
    };
    let origin = Pose {
        xy: [0.0, 0.0],
        z: 0.0,
        yaw: 0.0,
        level: 0,
    };
    let mut poses = vec![origin];
    poses.extend(
        turn(0.0, route.heading, s.max_turn)
            .into_iter()
            .map(|yaw| Pose { yaw, ..origin }),
    );
    let (stations, staircase, end) = straight_part(&route, &poses, s)?;
    let (sin, cos) = route.direction.sin_cos();
    for (distance, level) in stations {
        poses.push(Pose {
            xy: [distance * cos, distance * sin],
            z: staircase.map_or(0.0, |st| st.height(level)),
            yaw: route.heading,
            level,
        });
    }
    let last = *poses.last().expect("the start");
    let last = Pose { xy: end, ..last };
    if let Some(p) = poses.last_mut() {
        p.xy = end;
    }
    poses.extend(
        turn(last.yaw, route.yaw, s.max_turn)
            .into_iter()
            .map(|yaw| Pose { yaw, ..last }),
    );
    let first_side = match poses.get(1) {
        Some(p) if p.yaw > 0.0 => 1.0,
        _ => -1.0,
    };
    Ok(Walk {
        poses,
        first_side,
        staircase,
    })
}

/// The stations of the straight part, the stairs on it, and where it ends exactly.
#[allow(clippy::type_complexity)]
fn straight_part(
    route: &Route,
    start: &[Pose],
    s: &FootstepSettings,
) -> Result<(Vec<Station>, Option<Staircase>, [f64; 2]), FootstepError> {
    let target_xy = |d: f64| match s.to {
        Some([x, y, _]) => [x, y],
        None => [d, 0.0],
    };
    let Some(st) = s.stairs else {
        let stations = stairs::fill(0.0, route.distance, s.step_length)
            .map(|d| (d, 0))
            .collect();
        return Ok((stations, None, target_xy(route.distance)));
    };
    if s.to.is_some() && route.distance < NOTHING {
        return Err(refuse(
            "stairs",
            "the target is where the walk starts: there is no path to put stairs on",
        ));
    }
    let sole = Sole::rectangle(s.foot[0], s.foot[1]);
    let probe = Staircase {
        direction: route.direction,
        first_riser: 0.0,
        stairs: st,
    };
    let reach = start
        .iter()
        .flat_map(|p| [p.foot(1.0, s.width), p.foot(-1.0, s.width)])
        .map(|c| probe.covered(&c, &sole).1)
        .fold(f64::NEG_INFINITY, f64::max);
    let given = s.to.map(|_| route.distance);
    let (staircase, stations, distance) = stairs::place(st, route.direction, reach, given, s)?;
    Ok((stations, Some(staircase), target_xy(distance)))
}

impl Walk {
    /// The plan: the feet at the start, then one foot at a time to the next pose (the first
    /// on `first_side`), and the last foot to stand beside the other at the target.
    pub fn plan(&self, s: &FootstepSettings) -> Plan {
        let dt = s.sampling_time;
        let tick = |v: f64| ticks(v, dt).expect("validated on the grid");
        let (initial, last) = s.end_double_supports();
        let (step, single, initial, last) = (
            tick(s.step_time),
            tick(s.step_time) - tick(s.double_support),
            tick(initial),
            tick(last),
        );
        let time = |k: u64| round_time(k as f64 * dt);
        let sole = Sole::rectangle(s.foot[0], s.foot[1]);
        let default_box = StepAdjustment::default().bounds;
        // Per side (left, right): its contacts, and the one it stands on since a tick.
        let mut feet: [(Vec<Contact>, Pose, u64); 2] = [
            (Vec::new(), self.poses[0], 0),
            (Vec::new(), self.poses[0], 0),
        ];
        let side_of = |i: usize| if i == 0 { 1.0 } else { -1.0 };
        let close = |foot: &mut (Vec<Contact>, Pose, u64), side: f64, until: u64| {
            let mut c = foot.1.foot(side, s.width);
            c.activation = time(foot.2);
            c.deactivation = time(until);
            if let Some(st) = &self.staircase {
                c.adjust = Some(stairs::rounded_in(stairs::adjust_box(
                    st,
                    &c,
                    &sole,
                    foot.1.level,
                    default_box,
                )));
            }
            foot.0.push(c);
        };
        let moves = self.poses.len() - 1;
        let swings = if moves == 0 { 0 } else { moves + 1 };
        let mut end = initial;
        for j in 1..=swings {
            let side = if j % 2 == 1 {
                self.first_side
            } else {
                -self.first_side
            };
            let i = if side > 0.0 { 0 } else { 1 };
            let lift = initial + (j as u64 - 1) * step;
            let land = lift + single;
            close(&mut feet[i], side, lift);
            feet[i].1 = self.poses[j.min(moves)];
            feet[i].2 = land;
            end = land;
        }
        end += last;
        for (i, foot) in feet.iter_mut().enumerate() {
            close(foot, side_of(i), end);
        }
        let [(left, ..), (right, ..)] = feet;
        let mut plan = Plan::new(
            s.com_height,
            dt,
            sole,
            vec![Foot::new("left", left), Foot::new("right", right)],
        );
        plan.step_adjustment = Some(StepAdjustment::default());
        plan
    }
}

/// Refuses a walk whose feet, both on the ground, would overlap or cross, or whose soles
/// would leave their treads.
pub(crate) fn check_feet_apart(
    plan: &Plan,
    walk: &Walk,
    s: &FootstepSettings,
) -> Result<(), FootstepError> {
    let [left, right] = [&plan.feet[0], &plan.feet[1]];
    for a in &left.contacts {
        for b in &right.contacts {
            let together = a.activation < b.deactivation && b.activation < a.deactivation;
            if !together {
                continue;
            }
            let gap = soles_gap(&a.sole_corners(&plan.sole), &b.sole_corners(&plan.sole));
            let crossed = side_of(b, a) <= 0.0 || side_of(a, b) >= 0.0;
            if gap <= NOTHING || crossed {
                let field = if (a.yaw - b.yaw).abs() > NOTHING {
                    "max_turn"
                } else {
                    "width"
                };
                return Err(refuse(
                    field,
                    format!(
                        "the soles would overlap or cross (at {} s, turning by up to {} rad per step with the feet {} m apart): a smaller turn per step or a wider stance",
                        a.activation.max(b.activation),
                        s.max_turn,
                        s.width
                    ),
                ));
            }
        }
    }
    if let Some(st) = &walk.staircase {
        check_on_treads(plan, st)?;
    }
    Ok(())
}

/// Which side of contact `of`'s foot frame the contact `other` stands on: > 0 left.
fn side_of(of: &Contact, other: &Contact) -> f64 {
    let (s, c) = of.yaw.sin_cos();
    let d = [
        other.position[0] - of.position[0],
        other.position[1] - of.position[1],
    ];
    -s * d[0] + c * d[1]
}

/// The widest gap between two convex polygons along their edges' normals (separating axis
/// theorem): > 0 apart, ≤ 0 touching or overlapping.
fn soles_gap(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    let axes = |p: &[[f64; 3]]| {
        (0..p.len())
            .map(|i| {
                let (u, v) = (p[i], p[(i + 1) % p.len()]);
                [v[1] - u[1], u[0] - v[0]]
            })
            .collect::<Vec<_>>()
    };
    let range = |p: &[[f64; 3]], n: [f64; 2]| {
        p.iter()
            .map(|q| q[0] * n[0] + q[1] * n[1])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    axes(a)
        .into_iter()
        .chain(axes(b))
        .map(|n| {
            let len = n[0].hypot(n[1]);
            let n = [n[0] / len, n[1] / len];
            let ((alo, ahi), (blo, bhi)) = (range(a, n), range(b, n));
            (blo - ahi).max(alo - bhi)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Every sole whole on its level of the stairs (only a turn at the target can leave one
/// hanging over the last riser).
fn check_on_treads(plan: &Plan, st: &Staircase) -> Result<(), FootstepError> {
    for (_, c) in plan.contacts() {
        let level = ((c.position[2] / st.stairs.rise).round().max(0.0)) as usize;
        let (start, end) = st.extent(level);
        let (lo, hi) = st.covered(c, &plan.sole);
        if lo < start - 1e-9 || hi > end + 1e-9 {
            return Err(refuse(
                "to",
                format!(
                    "a sole at {:?} would hang over a riser (turning at the target near the top of the stairs): a target farther past the last riser, or no turn there",
                    c.position
                ),
            ));
        }
    }
    Ok(())
}
