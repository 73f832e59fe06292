//! Footsteps from a walking command: a footstep plan that walks from the origin to a target
//! pose, on flat ground or over stairs, the way a unicycle would (turn on the spot, walk
//! straight, turn on the spot), alternating feet.
//!
//! ```
//! use dcm_planner::footsteps::{FootstepSettings, footsteps};
//! let mut settings = FootstepSettings::default();
//! settings.to = Some([2.0, 0.0, 0.0]);
//! let plan = footsteps(&settings).unwrap();
//! plan.validate().unwrap();
//! ```

mod layout;
mod route;
mod stairs;
mod stairs_swing;

use crate::plan::{DEFAULT_MAX_NODES, Plan};
pub use stairs::Staircase;
pub use stairs_swing::{EDGE_CLEARANCE, LOWEST_ON_STAIRS};

/// The farthest target a walk may have, m.
pub const MAX_DISTANCE: f64 = 100.0;
/// The default target when none is given: this far straight ahead, m.
pub const DEFAULT_DISTANCE: f64 = 1.0;
/// The highest riser a staircase may have, m.
pub const MAX_RISE: f64 = 0.5;

/// Stairs on the walk's straight part: `steps` risers of `rise` (m; negative: down), each
/// tread `tread` deep (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stairs {
    /// Number of steps (risers), at least 1.
    pub steps: usize,
    /// Height of each riser, m; negative: the stairs go down.
    pub rise: f64,
    /// Depth of each tread along the path, m.
    pub tread: f64,
}

/// What to walk and how. Defaults from iCub's figures.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct FootstepSettings {
    /// The target pose `[x, y, yaw]` (m, m, rad) of the body between the feet, from the
    /// start at the origin facing +x. `yaw` is turned as given (6.28 turns a full turn to the
    /// left), at most a full turn either way. `None`: [`DEFAULT_DISTANCE`] straight ahead;
    /// with stairs, straight ahead to the first footstep past the last riser.
    pub to: Option<[f64; 3]>,
    /// Stairs on the straight part of the walk.
    pub stairs: Option<Stairs>,
    /// The most the body advances per step (the distance between a foot and the other
    /// foot's next footprint, along the path), m.
    pub step_length: f64,
    /// Distance between the feet's centres, across the body, m.
    pub width: f64,
    /// Duration of a step (its single support and the double support after it), s.
    pub step_time: f64,
    /// Duration of the double support between steps, s.
    pub double_support: f64,
    /// The most the body turns per step, rad.
    pub max_turn: f64,
    /// The sole, a rectangle `[length, width]` centred on the foot frame, m.
    pub foot: [f64; 2],
    /// Nominal CoM height, m.
    pub com_height: f64,
    /// The planner's sampling time, s; every time of the plan is a multiple of it.
    pub sampling_time: f64,
    /// The double support before the first step, s; `None`: one step time.
    pub initial_double_support: Option<f64>,
    /// The double support after the last step, s; `None`: one step time.
    pub final_double_support: Option<f64>,
    /// With stairs: the free space between the start feet's reach and the first riser, m
    /// (at least this; more where a regular step pattern needs it).
    pub stairs_approach: f64,
    /// With stairs: how far a sole keeps from a tread's edges when the tread and the steps
    /// allow it, m.
    pub stairs_margin: f64,
}

impl Default for FootstepSettings {
    fn default() -> Self {
        Self {
            to: None,
            stairs: None,
            step_length: 0.2,
            width: 0.14,
            step_time: 0.8,
            double_support: 0.2,
            max_turn: 0.3,
            foot: [0.16, 0.072],
            com_height: 0.53,
            sampling_time: 0.1,
            initial_double_support: None,
            final_double_support: None,
            stairs_approach: 0.05,
            stairs_margin: 0.02,
        }
    }
}

/// A walking command that makes no plan. `field` names the setting (`to`, `stairs`,
/// `step_length`, …): the command's flag without its `--` and with `_` for `-`, the
/// Python keyword.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
#[non_exhaustive]
pub struct FootstepError {
    /// The setting to change.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

pub(crate) fn refuse(field: &str, message: impl Into<String>) -> FootstepError {
    FootstepError {
        field: field.into(),
        message: message.into(),
    }
}

/// A generated walk: its plan and, with stairs, where they stand.
#[derive(Debug, Clone, PartialEq)]
pub struct Footsteps {
    /// The footstep plan.
    pub plan: Plan,
    /// The staircase on the path, if any.
    pub staircase: Option<Staircase>,
}

/// The footstep plan of a walking command.
pub fn footsteps(settings: &FootstepSettings) -> Result<Plan, FootstepError> {
    generate(settings).map(|f| f.plan)
}

/// The footstep plan of a walking command, with the staircase it climbs.
pub fn generate(settings: &FootstepSettings) -> Result<Footsteps, FootstepError> {
    settings.validate()?;
    let walk = layout::lay_out(settings)?;
    let mut plan = walk.plan(settings);
    if let Some(st) = &walk.staircase {
        plan.swing = stairs_swing::clearing_swing(st, &plan)?;
    }
    layout::check_feet_apart(&plan, &walk, settings)?;
    check_length(&plan)?;
    plan.validate()
        .map_err(|e| refuse("to", format!("the walk makes no valid plan: {e}")))?;
    Ok(Footsteps {
        plan,
        staircase: walk.staircase,
    })
}

/// A walk that needs more nodes than a plan may hold.
fn check_length(plan: &Plan) -> Result<(), FootstepError> {
    let grid = plan.grid().expect("contacts with times");
    if grid.intervals + 1 > DEFAULT_MAX_NODES {
        return Err(refuse(
            "to",
            format!(
                "the walk takes {} s, {} nodes of the sampling time, more than a plan may hold ({DEFAULT_MAX_NODES}): a nearer target or longer steps",
                grid.end - grid.start,
                grid.intervals + 1
            ),
        ));
    }
    Ok(())
}

/// `v` as a whole number of sampling times, if it is one (to 1e-9 relative).
pub(crate) fn ticks(v: f64, sampling_time: f64) -> Option<u64> {
    let n = (v / sampling_time).round();
    ((v / sampling_time - n).abs() <= 1e-9 * n.max(1.0) && n >= 1.0).then_some(n as u64)
}

impl FootstepSettings {
    /// Checks every setting; the error names the first bad one.
    pub fn validate(&self) -> Result<(), FootstepError> {
        for (field, v) in [
            ("com_height", self.com_height),
            ("sampling_time", self.sampling_time),
            ("step_length", self.step_length),
            ("width", self.width),
            ("step_time", self.step_time),
            ("double_support", self.double_support),
            ("max_turn", self.max_turn),
        ] {
            positive(field, &[v])?;
        }
        positive("foot", &self.foot)?;
        for (field, v) in [
            ("stairs_approach", self.stairs_approach),
            ("stairs_margin", self.stairs_margin),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(refuse(field, format!("must be ≥ 0, got {v}")));
            }
        }
        self.validate_times()?;
        self.validate_geometry()?;
        self.validate_target()?;
        if let Some(s) = &self.stairs {
            s.validate(self)?;
        }
        Ok(())
    }

    fn validate_times(&self) -> Result<(), FootstepError> {
        let dt = self.sampling_time;
        let on_grid = |field: &str, v: f64| {
            ticks(v, dt).ok_or_else(|| {
                refuse(
                    field,
                    format!(
                        "{v} s is not a whole number of sampling times ({dt} s): every time of the plan is on the planner's grid"
                    ),
                )
            })
        };
        let step = on_grid("step_time", self.step_time)?;
        let double = on_grid("double_support", self.double_support)?;
        if double >= step {
            return Err(refuse(
                "double_support",
                format!(
                    "{} s leaves no single support in a step of {} s",
                    self.double_support, self.step_time
                ),
            ));
        }
        for (field, v) in [
            ("initial_double_support", self.initial_double_support),
            ("final_double_support", self.final_double_support),
        ] {
            if let Some(v) = v {
                positive(field, &[v])?;
                on_grid(field, v)?;
            }
        }
        if self.step_time > 10.0 {
            return Err(refuse(
                "step_time",
                format!(
                    "{} s is longer than any step (times are in seconds)",
                    self.step_time
                ),
            ));
        }
        Ok(())
    }

    fn validate_geometry(&self) -> Result<(), FootstepError> {
        let [length, width] = self.foot;
        if length > 1.0 || width > 1.0 {
            return Err(refuse(
                "foot",
                format!(
                    "a sole of {length} × {width} m is larger than any foot (lengths are in metres)"
                ),
            ));
        }
        if self.width <= width {
            return Err(refuse(
                "width",
                format!(
                    "feet {} m apart would overlap: the soles are {width} m wide, so the feet must stand more than that apart",
                    self.width
                ),
            ));
        }
        if self.width > 2.0 {
            return Err(refuse(
                "width",
                format!(
                    "{} m is wider than any stance (lengths are in metres)",
                    self.width
                ),
            ));
        }
        if self.step_length > 2.0 {
            return Err(refuse(
                "step_length",
                format!(
                    "{} m is longer than any step (lengths are in metres)",
                    self.step_length
                ),
            ));
        }
        if self.max_turn > std::f64::consts::FRAC_PI_2 {
            return Err(refuse(
                "max_turn",
                format!(
                    "{} rad per step is more than a quarter turn (angles are in radians)",
                    self.max_turn
                ),
            ));
        }
        Ok(())
    }

    fn validate_target(&self) -> Result<(), FootstepError> {
        let Some([x, y, yaw]) = self.to else {
            return Ok(());
        };
        if ![x, y, yaw].iter().all(|v| v.is_finite()) {
            return Err(refuse(
                "to",
                format!("must be finite numbers, got {x},{y},{yaw}"),
            ));
        }
        let distance = x.hypot(y);
        if distance > MAX_DISTANCE {
            return Err(refuse(
                "to",
                format!(
                    "the target is {distance} m away, farther than {MAX_DISTANCE} m (lengths are in metres)"
                ),
            ));
        }
        if yaw.abs() > route::FULL_TURN {
            return Err(refuse(
                "to",
                format!(
                    "a yaw of {yaw} rad is more than a full turn (angles are in radians; 6.2832 is a full turn)"
                ),
            ));
        }
        Ok(())
    }

    /// The double supports before the first and after the last step, s.
    pub(crate) fn end_double_supports(&self) -> (f64, f64) {
        (
            self.initial_double_support.unwrap_or(self.step_time),
            self.final_double_support.unwrap_or(self.step_time),
        )
    }
}

impl Stairs {
    fn validate(&self, s: &FootstepSettings) -> Result<(), FootstepError> {
        if self.steps == 0 || self.steps > 1000 {
            return Err(refuse(
                "stairs",
                format!("{} steps: from 1 to 1000 steps", self.steps),
            ));
        }
        if !self.rise.is_finite() || self.rise == 0.0 || self.rise.abs() > MAX_RISE {
            return Err(refuse(
                "stairs",
                format!(
                    "a rise of {} m: the rise must be non-zero and at most {MAX_RISE} m either way (negative: down)",
                    self.rise
                ),
            ));
        }
        positive("stairs", &[self.tread])?;
        let sole = s.foot[0];
        if self.tread < sole {
            return Err(refuse(
                "stairs",
                format!(
                    "a tread of {} m is shorter than the sole ({sole} m)",
                    self.tread
                ),
            ));
        }
        if self.tread > s.step_length && s.step_length < sole {
            return Err(refuse(
                "step_length",
                format!(
                    "{} m: treads deeper than a step ({} m) are crossed with a step at least the sole's length ({sole} m)",
                    s.step_length, self.tread
                ),
            ));
        }
        if self.steps as f64 * self.tread > MAX_DISTANCE {
            return Err(refuse(
                "stairs",
                format!("the stairs are longer than {MAX_DISTANCE} m"),
            ));
        }
        Ok(())
    }
}

fn positive(field: &str, values: &[f64]) -> Result<(), FootstepError> {
    match values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        Some(v) => Err(refuse(
            field,
            format!("must be a finite number > 0, got {v}"),
        )),
        None => Ok(()),
    }
}
