//! Checks a plan before any solve, each failure naming the field a user must change.

use super::{HEIGHT_EPSILON, Plan, TimeGrid, round_time};
use crate::geometry::{SupportRegion, is_convex_polygon};

/// The default cap on the number of nodes `N + 1`: beyond it a horizon is taken as a mistake
/// (a sampling time in ms instead of s, say) rather than meant.
pub const DEFAULT_MAX_NODES: usize = 20_001;

/// The fewest intervals a horizon may have: with fewer, the start and end conditions of
/// the problem leave no degrees of freedom (Ipopt: `Not_Enough_Degrees_Of_Freedom`).
pub const MIN_INTERVALS: usize = 3;

/// A plan that cannot be planned as written. `field` is the plan's path to the value
/// (`contacts.left[1].activation`), as in the YAML file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{field}: {message}")]
#[non_exhaustive]
pub struct ValidationError {
    /// Path of the offending value.
    pub field: String,
    /// What is wrong and what would be right.
    pub message: String,
}

fn err(field: impl Into<String>, message: impl Into<String>) -> ValidationError {
    ValidationError {
        field: field.into(),
        message: message.into(),
    }
}

fn finite(field: &str, values: &[f64]) -> Result<(), ValidationError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(err(
            field,
            format!("must be finite numbers, got {values:?}"),
        ))
    }
}

/// The largest magnitudes a plan may hold (README, "Limits"): far beyond any robot's, and
/// small enough that every computation past validation stays exact to the tolerances it
/// uses (a contact at 1e11 m left no sole with area in `f64`).
pub const MAX_COORDINATE: f64 = 1e4;
/// The largest magnitude of a time, s.
pub const MAX_TIME: f64 = 1e5;
/// The largest `com_height`, `sampling_time`, `gravity`, velocity or `ω`: 1e3 (in m, s,
/// m/s², m/s, 1/s).
pub const MAX_SCALAR: f64 = 1e3;
/// The largest weight.
pub const MAX_WEIGHT: f64 = 1e12;
/// Soles that overlap by more than this (m) are refused; touching ones are not.
pub const SOLE_OVERLAP_TOLERANCE: f64 = 1e-9;

/// `finite`, and every value at most `limit` in magnitude.
fn within(field: &str, values: &[f64], limit: f64, unit: &str) -> Result<(), ValidationError> {
    finite(field, values)?;
    match values.iter().find(|v| v.abs() > limit) {
        Some(v) => Err(err(
            field,
            format!("{v} {unit} is out of range: at most {limit:e} {unit} in magnitude"),
        )),
        None => Ok(()),
    }
}

fn positive(field: &str, v: f64) -> Result<(), ValidationError> {
    finite(field, &[v])?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(err(field, format!("must be > 0, got {v}")))
    }
}

fn non_negative(field: &str, values: &[f64]) -> Result<(), ValidationError> {
    within(field, values, MAX_WEIGHT, "")?;
    if values.iter().all(|v| *v >= 0.0) {
        Ok(())
    } else {
        Err(err(field, format!("weights must be ≥ 0, got {values:?}")))
    }
}

impl Plan {
    /// Values that are valid but implausible for a walking robot, most likely a unit
    /// mistake (millimetres for metres, milliseconds for seconds, degrees for radians), and
    /// gaits a robot is unlikely to walk ([`Plan::gait_warnings`]).
    /// The planner plans them anyway; the command prints these on standard error.
    pub fn plausibility_warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.com_height > 3.0 {
            out.push(format!(
                "`com_height` is {} m: heights are in metres (was it given in cm or mm?)",
                self.com_height
            ));
        }
        if self.sampling_time > 1.0 {
            out.push(format!(
                "`sampling_time` is {} s: times are in seconds (was it given in ms?)",
                self.sampling_time
            ));
        }
        if let Some(grid) = self.grid() {
            let horizon = grid.end - grid.start;
            if horizon > 600.0 {
                out.push(format!(
                    "the horizon is {horizon} s long: times are in seconds (were they given in ms?)"
                ));
            }
        }
        let size = self
            .sole
            .corners
            .iter()
            .flatten()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        if size > 1.0 {
            out.push(format!(
                "the sole reaches {size} m from the foot frame: lengths are in metres (given in cm or mm?)"
            ));
        }
        for foot in &self.feet {
            for (i, c) in foot.contacts.iter().enumerate() {
                if c.yaw.abs() > std::f64::consts::TAU {
                    out.push(format!(
                        "`contacts.{}[{i}].yaw` is {}: yaw is in radians (was it given in degrees?)",
                        foot.name, c.yaw
                    ));
                }
            }
        }
        if !(1.0..=30.0).contains(&self.gravity) {
            out.push(format!(
                "`gravity` is {} m/s²; Earth's is 9.81",
                self.gravity
            ));
        }
        out.extend(self.gait_warnings());
        out
    }

    /// Validates with the default node cap [`DEFAULT_MAX_NODES`].
    pub fn validate(&self) -> Result<(), ValidationError> {
        self.validate_with_max_nodes(DEFAULT_MAX_NODES)
    }

    /// Checks every value the planner relies on; `max_nodes` caps `N + 1`. The checks run
    /// in this order, the first failure reported: a later check may rely on an earlier one
    /// (the grid on the contacts' times, the first eCMP on the support).
    pub fn validate_with_max_nodes(&self, max_nodes: usize) -> Result<(), ValidationError> {
        self.check_scalars()?;
        self.check_soles()?;
        self.check_weights()?;
        self.check_feet_and_contacts()?;
        let grid = self.grid().expect("contacts exist");
        self.check_grid(&grid, max_nodes)?;
        self.check_support_covers_every_interval(&grid)?;
        self.check_dcm_reference()?;
        self.check_omega_limits_and_initial_state()?;
        self.check_step_adjustment()?;
        self.check_soles_apart()?;
        self.check_swing()?;
        self.check_initial_ecmp(grid.start)
    }

    /// The CoM height, the sampling time and gravity (positive, within range) and the
    /// support margin (0 to 1 m).
    fn check_scalars(&self) -> Result<(), ValidationError> {
        positive("com_height", self.com_height)?;
        positive("sampling_time", self.sampling_time)?;
        positive("gravity", self.gravity)?;
        within("com_height", &[self.com_height], MAX_SCALAR, "m")?;
        within("sampling_time", &[self.sampling_time], MAX_SCALAR, "s")?;
        within("gravity", &[self.gravity], MAX_SCALAR, "m/s²")?;

        if !(self.support_margin.is_finite() && (0.0..=1.0).contains(&self.support_margin)) {
            return Err(err(
                "support_margin",
                format!(
                    "must be a distance from 0 to 1 m, got {}",
                    self.support_margin
                ),
            ));
        }
        Ok(())
    }

    /// Each sole in use (the plan's for feet without their own): finite, convex with area,
    /// and not consumed by the support margin.
    fn check_soles(&self) -> Result<(), ValidationError> {
        // The plan's sole matters only for feet without their own.
        let mut soles: Vec<(String, &super::Sole)> = Vec::new();
        if self.feet.iter().any(|f| f.sole.is_none()) {
            soles.push(("foot".to_string(), &self.sole));
        }
        for f in &self.feet {
            if let Some(sole) = &f.sole {
                soles.push((format!("soles.{}", f.name), sole));
            }
        }
        for (field, sole) in soles {
            for (i, c) in sole.corners.iter().enumerate() {
                within(&format!("{field}.corners[{i}]"), c, MAX_COORDINATE, "m")?;
            }
            if !is_convex_polygon(&sole.corners) {
                return Err(err(
                    field,
                    format!(
                        "the sole must be a convex polygon with area, corners in order around it; got {:?}",
                        sole.corners
                    ),
                ));
            }
            if self.support_margin > 0.0 && sole.shrunk(self.support_margin).is_none() {
                return Err(err(
                    field,
                    format!(
                        "the sole is too small for support_margin {} m: shrunk by it, an edge would vanish",
                        self.support_margin
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The cost weights: finite and not negative.
    fn check_weights(&self) -> Result<(), ValidationError> {
        let w = &self.weights;
        non_negative("weights.dcm_tracking", &w.dcm_tracking)?;
        non_negative("weights.dcm_terminal", &w.dcm_terminal)?;
        non_negative("weights.omega_dot", &[w.omega_dot])?;
        non_negative("weights.dcm_rate", &w.dcm_rate)?;
        non_negative("weights.vrp_rate", &w.vrp_rate)?;
        non_negative("weights.omega_dot_rate", &[w.omega_dot_rate])?;
        Ok(())
    }

    /// Feet named uniquely, at least one contact, each contact finite and within range, and
    /// each foot's contacts in time order without overlap.
    fn check_feet_and_contacts(&self) -> Result<(), ValidationError> {
        for (i, foot) in self.feet.iter().enumerate() {
            if foot.name.trim().is_empty() {
                return Err(err("contacts", format!("foot {i} has an empty name")));
            }
            if self.feet[..i].iter().any(|f| f.name == foot.name) {
                return Err(err(
                    format!("contacts.{}", foot.name),
                    format!("two feet are named `{}`: names must be unique", foot.name),
                ));
            }
        }
        if self.contacts().next().is_none() {
            return Err(err("contacts", "the plan has no contacts"));
        }
        for foot in &self.feet {
            for (i, c) in foot.contacts.iter().enumerate() {
                let path = format!("contacts.{}[{i}]", foot.name);
                within(
                    &format!("{path}.position"),
                    &c.position,
                    MAX_COORDINATE,
                    "m",
                )?;
                within(&format!("{path}.yaw"), &[c.yaw], MAX_SCALAR, "rad")?;
                within(
                    &format!("{path}.activation"),
                    &[c.activation],
                    MAX_TIME,
                    "s",
                )?;
                within(
                    &format!("{path}.deactivation"),
                    &[c.deactivation],
                    MAX_TIME,
                    "s",
                )?;
                if c.activation >= c.deactivation {
                    return Err(err(
                        format!("{path}.deactivation"),
                        format!(
                            "deactivation {} must come after activation {}",
                            c.deactivation, c.activation
                        ),
                    ));
                }
                if i > 0 {
                    let prev = &foot.contacts[i - 1];
                    if c.activation < prev.deactivation {
                        return Err(err(
                            format!("{path}.activation"),
                            format!(
                                "contact {i} of foot `{}` starts at {} before contact {} ends at {}: one foot's contacts must be in time order and not overlap",
                                foot.name,
                                c.activation,
                                i - 1,
                                prev.deactivation
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Enough intervals for the start and end conditions, and no more nodes than `max_nodes`.
    fn check_grid(&self, grid: &TimeGrid, max_nodes: usize) -> Result<(), ValidationError> {
        if grid.intervals < MIN_INTERVALS {
            return Err(err(
                "sampling_time",
                format!(
                    "the horizon of {} s at {} s holds {} interval(s), but the problem needs at least {MIN_INTERVALS}: its start and end conditions fix more values than fewer intervals leave free; use a sampling time of at most {} s",
                    grid.end - grid.start,
                    self.sampling_time,
                    grid.intervals,
                    (grid.end - grid.start) / MIN_INTERVALS as f64
                ),
            ));
        }
        if grid.intervals.saturating_add(1) > max_nodes {
            return Err(err(
                "sampling_time",
                format!(
                    "the horizon of {:.3} s at {} s gives {} nodes, more than the cap of {max_nodes}; check the units or raise the cap",
                    grid.end - grid.start,
                    self.sampling_time,
                    grid.intervals.saturating_add(1)
                ),
            ));
        }
        Ok(())
    }

    /// No flight phase, and every interval with a contact on the ground throughout it; the
    /// message names the phase that is too short or off the grid.
    fn check_support_covers_every_interval(&self, grid: &TimeGrid) -> Result<(), ValidationError> {
        for phase in self.phases() {
            if phase.contacts.is_empty() {
                return Err(err(
                    "contacts",
                    format!(
                        "no foot is on the ground from {} s to {} s; flight phases are not supported",
                        round_time(phase.start),
                        round_time(phase.end)
                    ),
                ));
            }
        }
        // Every interval needs a contact on the ground throughout it: a phase
        // shorter than an interval, or off the grid so that no interval fits in it, leaves
        // an interval without one.
        if let Some(k) = (0..grid.intervals).find(|&k| self.interval_contacts(grid, k).is_empty()) {
            let (a, b) = (grid.time(k), grid.time(k + 1).min(grid.end));
            let what = self.phase_leaving_a_gap(a, b);
            return Err(err(
                "contacts",
                format!(
                    "{what}: no interval has a foot on the ground from {a} s to {b} s; use a finer sampling_time or put the switches on its grid"
                ),
            ));
        }
        Ok(())
    }

    /// What leaves `[a, b)` without a contact on the ground throughout: the shortest phase
    /// overlapping it, too short for an interval or off the grid.
    fn phase_leaving_a_gap(&self, a: f64, b: f64) -> String {
        let phases = self.phases();
        let culprit = phases
            .iter()
            .filter(|p| p.end > a + super::TIME_EPSILON && p.start < b - super::TIME_EPSILON)
            .min_by(|p, q| (p.end - p.start).total_cmp(&(q.end - q.start)));
        match culprit {
            Some(p) => {
                let names: Vec<&str> = p.contacts.iter().map(|(n, _)| n.as_str()).collect();
                let kind = match names.len() {
                    2 => "double support".to_string(),
                    1 => format!("single support on `{}`", names[0]),
                    n => format!("support on {n} contacts"),
                };
                if p.end - p.start < self.sampling_time {
                    format!(
                        "the {kind} from {} s to {} s is shorter than an interval ({} s)",
                        round_time(p.start),
                        round_time(p.end),
                        self.sampling_time
                    )
                } else {
                    format!(
                        "the {kind} from {} s to {} s is off the grid of {} s",
                        round_time(p.start),
                        round_time(p.end),
                        self.sampling_time
                    )
                }
            }
            None => "the contacts do not cover the horizon".to_string(),
        }
    }

    /// The DCM reference's samples: at least one, finite, at strictly increasing times.
    fn check_dcm_reference(&self) -> Result<(), ValidationError> {
        if let Some(samples) = &self.dcm_reference {
            if samples.is_empty() {
                return Err(err(
                    "dcm_reference",
                    "the reference needs at least one sample {t, dcm}",
                ));
            }
            for (i, sample) in samples.iter().enumerate() {
                within(&format!("dcm_reference[{i}].t"), &[sample.t], MAX_TIME, "s")?;
                within(
                    &format!("dcm_reference[{i}].dcm"),
                    &sample.dcm,
                    MAX_COORDINATE,
                    "m",
                )?;
                if i > 0 && sample.t <= samples[i - 1].t {
                    return Err(err(
                        format!("dcm_reference[{i}].t"),
                        format!(
                            "sample times must increase strictly: {} follows {}",
                            sample.t,
                            samples[i - 1].t
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The ω limits (above the problem's own floor, min < max), the initial state's values,
    /// and the initial ω within the limits.
    fn check_omega_limits_and_initial_state(&self) -> Result<(), ValidationError> {
        if let Some([lo, hi]) = self.limits.omega {
            finite("limits.omega", &[lo, hi])?;
            within("limits.omega", &[lo], MAX_SCALAR, "1/s")?;
            if lo < crate::FREQUENCY_MINIMUM {
                return Err(err(
                    "limits.omega",
                    format!("the lower bound {lo} is below the problem's own 1e-3"),
                ));
            }
            if lo >= hi {
                return Err(err(
                    "limits.omega",
                    format!("write [min, max] with min < max, got [{lo}, {hi}]"),
                ));
            }
        }
        let st = &self.initial_state;
        if let Some(dcm) = st.dcm {
            within("initial_state.dcm", &dcm, MAX_COORDINATE, "m")?;
        }
        if let Some(v) = st.dcm_velocity {
            within("initial_state.dcm_velocity", &v, MAX_SCALAR, "m/s")?;
        }
        if let Some(omega) = st.omega {
            positive("initial_state.omega", omega)?;
            within("initial_state.omega", &[omega], MAX_SCALAR, "1/s")?;
        }
        if let Some([lo, hi]) = self.limits.omega {
            let omega = self.initial_omega();
            if omega < lo || omega > hi {
                let field = if st.omega.is_some() {
                    "initial_state.omega"
                } else {
                    "limits.omega"
                };
                return Err(err(
                    field,
                    format!(
                        "the initial ω = {omega} lies outside limits.omega [{lo}, {hi}]; the start fixes ω_0 = ω_init and the end ω_N = ω_init"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The step-adjustment boxes: finite, within reach, each containing 0; the weight and
    /// the largest speed finite and > 0; the clearance from 0 to 1 m; the timing bounds
    /// finite, within reach, containing 0, and their weight finite and > 0.
    fn check_step_adjustment(&self) -> Result<(), ValidationError> {
        let check_box = |field: &str, b: &super::AdjustmentBox| {
            for (axis, [lo, hi]) in [("x", b.x), ("y", b.y)] {
                let field = format!("{field}.{axis}");
                within(&field, &[lo, hi], MAX_COORDINATE, "m")?;
                if !(lo <= 0.0 && 0.0 <= hi) {
                    return Err(err(
                        field,
                        format!(
                            "the box [min, max] must contain 0 (the contact as written), got [{lo}, {hi}]"
                        ),
                    ));
                }
            }
            Ok(())
        };
        if let Some(s) = &self.step_adjustment {
            check_box("step_adjustment", &s.bounds)?;
            positive("step_adjustment.weight", s.weight)?;
            within("step_adjustment.weight", &[s.weight], MAX_WEIGHT, "")?;
            finite("step_adjustment.clearance", &[s.clearance])?;
            if !(0.0..=1.0).contains(&s.clearance) {
                return Err(err(
                    "step_adjustment.clearance",
                    format!("must be a distance from 0 to 1 m, got {}", s.clearance),
                ));
            }
            positive("step_adjustment.max_speed", s.max_speed)?;
            within(
                "step_adjustment.max_speed",
                &[s.max_speed],
                MAX_SCALAR,
                "m/s",
            )?;
            let [earlier, later] = s.timing;
            within("step_adjustment.timing", &s.timing, MAX_TIME, "s")?;
            if !(earlier <= 0.0 && 0.0 <= later) {
                return Err(err(
                    "step_adjustment.timing",
                    format!(
                        "[earlier, later] must contain 0 (the plan's times), got [{earlier}, {later}]"
                    ),
                ));
            }
            positive("step_adjustment.timing_weight", s.timing_weight)?;
            within(
                "step_adjustment.timing_weight",
                &[s.timing_weight],
                MAX_WEIGHT,
                "",
            )?;
        }
        for foot in &self.feet {
            for (i, c) in foot.contacts.iter().enumerate() {
                if let Some(b) = &c.adjust {
                    check_box(&format!("contacts.{}[{i}].adjust", foot.name), b)?;
                }
            }
        }
        Ok(())
    }

    /// The soles of different feet on the ground at a common instant do not overlap (they
    /// may touch): a robot cannot stand on its own foot.
    fn check_soles_apart(&self) -> Result<(), ValidationError> {
        for (a, b, from) in self.contacts_together() {
            let (_, gap) = crate::geometry::widest_gap(&self.footprint(a), &self.footprint(b));
            if gap < -SOLE_OVERLAP_TOLERANCE {
                return Err(err(
                    self.contact_field(b),
                    format!(
                        "its sole overlaps the sole of {} by {:.4} m while both are on the ground (from {} s): the feet would stand on each other",
                        self.contact_field(a),
                        -gap,
                        round_time(from)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The swing: a height of 0 to 0.5 m, an apex strictly inside the swing, a finite landing
    /// velocity ≥ 0.
    fn check_swing(&self) -> Result<(), ValidationError> {
        let s = &self.swing;
        finite("swing.height", &[s.height])?;
        if !(0.0..=0.5).contains(&s.height) {
            return Err(err(
                "swing.height",
                format!("must lie in [0, 0.5] m, got {}", s.height),
            ));
        }
        finite("swing.apex", &[s.apex])?;
        if !(s.apex > 0.0 && s.apex < 1.0) {
            return Err(err(
                "swing.apex",
                format!(
                    "the fraction of the swing at its highest must lie strictly between 0 and 1, got {}",
                    s.apex
                ),
            ));
        }
        within(
            "swing.landing_velocity",
            &[s.landing_velocity],
            MAX_SCALAR,
            "m/s",
        )?;
        if s.landing_velocity < 0.0 {
            return Err(err(
                "swing.landing_velocity",
                format!(
                    "the downward speed at touchdown must be ≥ 0 m/s, got {}",
                    s.landing_velocity
                ),
            ));
        }
        Ok(())
    }

    /// The initial conditions fix `r₀ = ξ_init − ξ̇_init/ω_init` (with `u₀ = 0`), hence the
    /// first eCMP; it must lie in the first support, or no trajectory exists. The message
    /// blames the value to change and, for a height mismatch, gives the `ω` that works.
    fn check_initial_ecmp(&self, t0: f64) -> Result<(), ValidationError> {
        let dcm = self.initial_dcm().expect("contacts exist");
        let v = self.initial_dcm_velocity();
        let omega = self.initial_omega();
        let ecmp_at = |v: [f64; 3]| {
            [
                dcm[0] - v[0] / omega,
                dcm[1] - v[1] / omega,
                dcm[2] - v[2] / omega - self.gravity / (omega * omega),
            ]
        };
        let ecmp = ecmp_at(v);
        let grid = self.grid().expect("contacts exist");
        let region = SupportRegion::from_soles(&self.interval_soles(&grid, 0))
            .expect("a convex sole with area");
        let violation = region.violation(ecmp);
        if violation <= HEIGHT_EPSILON {
            return Ok(());
        }
        let st = &self.initial_state;
        let (lo, hi) = self.initial_support_heights().expect("contacts exist");
        let vertical = (lo - ecmp[2]).max(ecmp[2] - hi);
        let mut message = format!(
            "the initial eCMP ξ − ξ̇/ω − (0, 0, g/ω²) = [{:.6}, {:.6}, {:.6}] (ω = {omega}) lies {violation:.2e} m outside the support at t = {t0} s",
            ecmp[0], ecmp[1], ecmp[2]
        );
        let field = if vertical > HEIGHT_EPSILON {
            let ground = ecmp[2].clamp(lo, hi);
            match super::rest_frequency(self.gravity, dcm[2] - ground, v[2]) {
                Some(w) if st.omega.is_some() => {
                    message.push_str(&format!(
                        ": it is {vertical:.2e} m off the ground height {ground}; for ξ_z = {} and ξ̇_z = {} the frequency that puts it there is ω = {w:.12} (or leave `omega` out: it is then derived from the DCM height)",
                        dcm[2], v[2]
                    ));
                    "initial_state.omega"
                }
                _ => {
                    message.push_str(&format!(
                        ": the DCM at height {} is not above the ground height {ground} by enough for any ω",
                        dcm[2]
                    ));
                    if st.dcm.is_some() {
                        "initial_state.dcm"
                    } else {
                        "initial_state.dcm_velocity"
                    }
                }
            }
        } else if st.dcm_velocity.is_some()
            && region.violation(ecmp_at([0.0, 0.0, v[2]])) <= HEIGHT_EPSILON
        {
            message.push_str(": the initial DCM velocity carries it out (r₀ = ξ − ξ̇/ω)");
            "initial_state.dcm_velocity"
        } else if st.dcm.is_some() {
            "initial_state.dcm"
        } else {
            "initial_state"
        };
        Err(err(field, message))
    }
}

#[cfg(test)]
mod tests {
    use crate::plan::{Contact, Foot, Plan, Sole};

    fn standing() -> Plan {
        let c = |y: f64| Contact {
            position: [0.0, y, 0.0],
            yaw: 0.0,
            activation: 0.0,
            deactivation: 1.0,
            adjust: None,
        };
        Plan::new(
            0.53,
            0.1,
            Sole::rectangle(0.2, 0.08),
            vec![
                Foot::new("left", vec![c(0.07)]),
                Foot::new("right", vec![c(-0.07)]),
            ],
        )
    }

    fn field_of(plan: &Plan) -> String {
        plan.validate().unwrap_err().field
    }

    #[test]
    fn values_beyond_the_limits_are_refused_and_those_within_them_plan() {
        // Before the limits, a contact at 1e11 m panicked in the planner (no sole with area
        // is left in f64 there).
        for (x, ok) in [
            (1e11, false),
            (1e12, false),
            (1.0001e4, false),
            (1e4, true),
            (-1e4, true),
        ] {
            let mut p = standing();
            for f in &mut p.feet {
                f.contacts[0].position[0] = x;
            }
            p.initial_state.dcm = None;
            match p.validate() {
                Ok(()) => {
                    assert!(ok, "{x}");
                    let t = crate::Planner::default().plan(&p).expect("plans");
                    assert!(t.nodes.iter().all(|n| (n.dcm[0] - x).abs() < 0.1));
                }
                Err(e) => {
                    assert!(!ok, "{x}: {e:?}");
                    assert_eq!(e.field, "contacts.left[0].position");
                    assert!(e.message.contains("at most 1e4 m"), "{}", e.message);
                }
            }
        }
        let mut p = standing();
        p.feet[0].contacts[0].deactivation = 2e5;
        assert_eq!(field_of(&p), "contacts.left[0].deactivation");
        let mut p = standing();
        p.com_height = 2e3;
        assert_eq!(field_of(&p), "com_height");
        let mut p = standing();
        p.weights.vrp_rate = [1e13; 3];
        assert_eq!(field_of(&p), "weights.vrp_rate");
        let mut p = standing();
        p.initial_state.dcm_velocity = Some([1e4, 0.0, 0.0]);
        assert_eq!(field_of(&p), "initial_state.dcm_velocity");
    }

    #[test]
    fn each_mistake_names_its_field() {
        assert!(standing().validate().is_ok());
        let mut p = standing();
        p.sampling_time = 0.0;
        assert_eq!(field_of(&p), "sampling_time");
        let mut p = standing();
        p.com_height = -1.0;
        assert_eq!(field_of(&p), "com_height");
        let mut p = standing();
        p.gravity = f64::NAN;
        assert_eq!(field_of(&p), "gravity");
        let mut p = standing();
        p.feet[1].contacts[0].deactivation = 0.0;
        assert_eq!(field_of(&p), "contacts.right[0].deactivation");
        let mut p = standing();
        let mut second = p.feet[0].contacts[0].clone();
        second.activation = 0.5;
        second.deactivation = 1.5;
        p.feet[0].contacts.push(second);
        assert_eq!(field_of(&p), "contacts.left[1].activation");
        let mut p = standing();
        p.feet[0].contacts[0].activation = 2.0;
        p.feet[0].contacts[0].deactivation = 3.0;
        assert_eq!(field_of(&p), "contacts");
        let mut p = standing();
        p.sole.corners = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert_eq!(field_of(&p), "foot");
        let mut p = standing();
        p.initial_state.dcm = Some([0.5, 0.0, 0.53]);
        assert_eq!(field_of(&p), "initial_state.dcm");
        let mut p = standing();
        p.initial_state.dcm = Some([0.0, 0.0, 0.53]);
        p.initial_state.omega = Some(4.302);
        let e = p.validate().unwrap_err();
        assert!(e.message.contains("4.302"), "{e}");
        let mut p = standing();
        p.sampling_time = 1e-5;
        assert_eq!(field_of(&p), "sampling_time");
        // A horizon that ends 5e-10 s after the last full interval: the extra interval is
        // clipped at T and its contacts cover it.
        let mut p = standing();
        for f in &mut p.feet {
            f.contacts[0].deactivation = 1.0 + 5e-10;
        }
        assert!(p.validate().is_ok());
        let mut p = standing();
        p.sampling_time = 1e-5;
        // A node count beyond usize (found by the loader's property test) is an error too.
        p.sampling_time = 1e-300;
        assert_eq!(field_of(&p), "sampling_time");
        let mut p = standing();
        p.weights.vrp_rate = [1.0, -1.0, 1.0];
        assert_eq!(field_of(&p), "weights.vrp_rate");
        let mut p = standing();
        p.feet[0].contacts[0].position[0] = f64::INFINITY;
        assert_eq!(field_of(&p), "contacts.left[0].position");
    }

    /// The value a message suggests, read back from it.
    fn suggested_omega(message: &str) -> f64 {
        let at = message.rfind("ω = ").expect("a suggested ω") + "ω = ".len();
        let rest = &message[at..];
        let suggestion = message[at..].find(" (or").map_or(rest, |end| &rest[..end]);
        suggestion.trim().parse().expect("a number")
    }

    #[test]
    fn an_interval_no_contact_covers_is_refused_naming_the_phase() {
        // The example: right lands at 1.32, left lifts at 1.37, at 0.1 s.
        let c = |y: f64, a: f64, d: f64| Contact {
            position: [0.0, y, 0.0],
            yaw: 0.0,
            activation: a,
            deactivation: d,
            adjust: None,
        };
        let p = Plan::new(
            0.53,
            0.1,
            Sole::rectangle(0.2, 0.08),
            vec![
                Foot::new("left", vec![c(0.07, 0.0, 1.37), c(0.07, 2.0, 3.0)]),
                Foot::new("right", vec![c(-0.07, 0.0, 0.6), c(-0.07, 1.32, 3.0)]),
            ],
        );
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "contacts");
        assert!(
            e.message.contains(
                "the double support from 1.32 s to 1.37 s is shorter than an interval (0.1 s)"
            ) && e
                .message
                .contains("no interval has a foot on the ground from 1.3 s to 1.4"),
            "{e}"
        );
        // On the grid it is fine.
        let mut on_grid = p.clone();
        on_grid.feet[0].contacts[0].deactivation = 1.4;
        on_grid.feet[1].contacts[1].activation = 1.3;
        assert!(on_grid.validate().is_ok());
    }

    #[test]
    fn too_few_intervals_are_refused_with_a_sampling_time_that_works() {
        let mut p = standing();
        p.sampling_time = 0.5; // 1 s: two intervals
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "sampling_time");
        assert!(
            e.message.contains("2 interval(s)") && e.message.contains("at most 0.333"),
            "{e}"
        );
        p.sampling_time = 1.0 / 3.0;
        assert!(p.validate().is_ok());
    }

    #[test]
    fn feet_need_unique_names() {
        let mut p = standing();
        p.feet[1].name = "left".into();
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "contacts.left");
        assert!(e.message.contains("unique"), "{e}");
        p.feet[1].name = " ".into();
        assert_eq!(field_of(&p), "contacts");
    }

    #[test]
    fn omega_follows_the_dcm_height_and_a_wrong_one_is_told_the_right_one() {
        // Omitted: derived from the DCM's height, so any height works.
        let mut p = standing();
        p.initial_state.dcm = Some([0.0, 0.0, 0.6]);
        assert!(p.validate().is_ok());
        assert!((p.initial_omega() - (9.81f64 / 0.6).sqrt()).abs() < 1e-12);
        // At the nominal height the default ω₀ stands.
        p.initial_state.dcm = Some([0.0, 0.0, 0.53]);
        assert_eq!(p.initial_omega(), p.nominal_omega());
        // Given to five digits: refused, blaming ω, with the value that works.
        p.initial_state.omega = Some(4.30225);
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "initial_state.omega", "{e}");
        p.initial_state.omega = Some(suggested_omega(&e.message));
        assert!(p.validate().is_ok(), "the suggestion works");
    }

    #[test]
    fn a_vertical_dcm_velocity_is_accounted_for() {
        let mut p = standing();
        p.initial_state.dcm = Some([0.0, 0.0, 0.53]);
        p.initial_state.dcm_velocity = Some([0.0, 0.0, 0.1]);
        assert!(
            p.validate().is_ok(),
            "ω is derived for the height and the velocity"
        );
        p.initial_state.omega = Some(p.nominal_omega());
        let e = p.validate().unwrap_err();
        assert_eq!(e.field, "initial_state.omega", "{e}");
        let w = suggested_omega(&e.message);
        assert!(w > p.nominal_omega(), "moving up needs a higher ω: {w}");
        p.initial_state.omega = Some(w);
        assert!(p.validate().is_ok());
        // A horizontal velocity that carries the eCMP off the feet is blamed on itself.
        let mut p = standing();
        p.initial_state.dcm_velocity = Some([2.0, 0.0, 0.0]);
        assert_eq!(field_of(&p), "initial_state.dcm_velocity");
    }

    #[test]
    fn implausible_units_are_warned_about() {
        let mut p = standing();
        assert!(p.plausibility_warnings().is_empty());
        p.com_height = 60.0;
        p.feet[0].contacts[0].yaw = 90.0;
        let w = p.plausibility_warnings().join("\n");
        assert!(w.contains("cm or mm") && w.contains("degrees"), "{w}");
        let mut p = standing();
        p.sampling_time = 50.0;
        for f in &mut p.feet {
            f.contacts[0].deactivation = 4000.0;
        }
        let w = p.plausibility_warnings().join("\n");
        assert!(w.contains("ms") && w.contains("4000"), "{w}");
    }
}
