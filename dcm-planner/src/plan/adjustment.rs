//! Step adjustment: how far the replanner may move the contacts not yet on the
//! ground, and the plan with its contacts moved.

use super::{Contact, Plan, TIME_EPSILON};

/// A box of displacements in a contact's foot frame: `x` along the foot (forward), `y`
/// across it (left), each `[min, max]` in m with `min ≤ 0 ≤ max`. `[0, 0]` on both pins the
/// contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdjustmentBox {
    /// `[min, max]` along the foot frame's x, m.
    pub x: [f64; 2],
    /// `[min, max]` along the foot frame's y, m.
    pub y: [f64; 2],
}

impl AdjustmentBox {
    /// The box that allows no displacement.
    pub const PINNED: Self = Self {
        x: [0.0, 0.0],
        y: [0.0, 0.0],
    };

    /// Whether the box allows no displacement at all.
    pub fn is_pinned(&self) -> bool {
        self.x == [0.0, 0.0] && self.y == [0.0, 0.0]
    }

    /// How far the foot-frame displacement `d` lies outside the box (0 inside), m.
    pub fn excess(&self, d: [f64; 2]) -> f64 {
        let out = |v: f64, [lo, hi]: [f64; 2]| (lo - v).max(v - hi).max(0.0);
        out(d[0], self.x).max(out(d[1], self.y))
    }
}

/// The plan's step adjustment: the box of every contact without its own
/// ([`Contact::adjust`]), the price of moving a contact, how close the soles of two feet
/// may come and how fast a foot in the air may be moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepAdjustment {
    /// The default box.
    pub bounds: AdjustmentBox,
    /// The cost's `weight·(10·|d|₁ + ‖d‖²)` (> 0, `d` in m): moving a contact by 10 cm costs
    /// at least `weight`. Its exact part keeps `d = 0` until moving lowers the rest of the
    /// cost by more than `10·weight` per metre.
    pub weight: f64,
    /// The gap (m, 0 to 1) kept between the soles of two feet on the ground together, along
    /// the axis that separates them as written (or their written gap, if smaller).
    pub clearance: f64,
    /// How fast (m/s, per axis of the foot frame) a replan may move a contact before it
    /// lands: one landing `Δ` s after the replan moves at most `max_speed·Δ`.
    pub max_speed: f64,
    /// `[earlier, later]` (s, `earlier ≤ 0 ≤ later`): how far a replan may move the
    /// activation of a contact not yet on the ground, the phases after it with it. `[0, 0]`
    /// (the default) keeps the plan's times.
    pub timing: [f64; 2],
    /// The price of moving an activation: `timing_weight·(|τ| + τ²)` (> 0, `τ` in s). Its
    /// exact part keeps `τ = 0` until moving lowers the rest of the cost by more than
    /// `timing_weight` per second.
    pub timing_weight: f64,
}

/// The default [`StepAdjustment::clearance`], m.
pub const DEFAULT_CLEARANCE: f64 = 0.02;
/// The default [`StepAdjustment::max_speed`], m/s.
pub const DEFAULT_MAX_SPEED: f64 = 1.0;
/// The default [`StepAdjustment::timing`], s: off.
pub const DEFAULT_TIMING: [f64; 2] = [0.0, 0.0];
/// The default [`StepAdjustment::timing_weight`].
pub const DEFAULT_TIMING_WEIGHT: f64 = 1.0;

impl Default for StepAdjustment {
    /// The defaults, used when a plan without `step_adjustment` is replanned with it.
    fn default() -> Self {
        Self {
            bounds: AdjustmentBox {
                x: [-0.15, 0.15],
                y: [-0.08, 0.08],
            },
            weight: 1.0,
            clearance: DEFAULT_CLEARANCE,
            max_speed: DEFAULT_MAX_SPEED,
            timing: DEFAULT_TIMING,
            timing_weight: DEFAULT_TIMING_WEIGHT,
        }
    }
}

impl StepAdjustment {
    /// Whether replans may move the contacts' activations.
    pub fn moves_timing(&self) -> bool {
        self.timing != [0.0, 0.0]
    }
}

/// A contact of the plan, by its foot's index in [`Plan::feet`] and its own in the foot's
/// list; [`Plan::contact_ids`] numbers them all in that order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ContactId {
    /// The foot's index.
    pub foot: usize,
    /// The contact's index in the foot's list.
    pub index: usize,
}

impl Contact {
    /// The world displacement of a foot-frame displacement `d` (the sole turned by `yaw`).
    pub fn world_displacement(&self, d: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.yaw.sin_cos();
        [c * d[0] - s * d[1], s * d[0] + c * d[1]]
    }

    /// Where the contact's foot frame stands moved by the foot-frame displacement `d`.
    pub fn displaced_position(&self, d: [f64; 2]) -> [f64; 3] {
        let w = self.world_displacement(d);
        [
            self.position[0] + w[0],
            self.position[1] + w[1],
            self.position[2],
        ]
    }

    /// The foot-frame displacement of a world one (the inverse of
    /// [`Contact::world_displacement`]).
    pub fn frame_displacement(&self, w: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.yaw.sin_cos();
        [c * w[0] + s * w[1], -s * w[0] + c * w[1]]
    }
}

impl Plan {
    /// The plan's step adjustment, or the default when it names none.
    pub fn step_adjustment_or_default(&self) -> StepAdjustment {
        self.step_adjustment.unwrap_or_default()
    }

    /// Every contact, foot by foot and in time order.
    pub fn contact_ids(&self) -> Vec<ContactId> {
        self.feet
            .iter()
            .enumerate()
            .flat_map(|(foot, f)| (0..f.contacts.len()).map(move |index| ContactId { foot, index }))
            .collect()
    }

    /// The contact `id`.
    pub fn contact(&self, id: ContactId) -> &Contact {
        &self.feet[id.foot].contacts[id.index]
    }

    /// The box the contact `id` may move in: its own or the plan's.
    pub fn adjustment_box(&self, id: ContactId) -> AdjustmentBox {
        self.contact(id)
            .adjust
            .unwrap_or(self.step_adjustment_or_default().bounds)
    }

    /// Every pair of contacts of different feet that are on the ground at a common instant
    /// (the foot landing beside the one standing included), each pair once, with the
    /// instant both are first down.
    pub fn contacts_together(&self) -> Vec<(ContactId, ContactId, f64)> {
        let ids = self.contact_ids();
        let mut out = Vec::new();
        for (i, &a) in ids.iter().enumerate() {
            for &b in &ids[i + 1..] {
                if let Some(from) = self.down_together(a, b) {
                    out.push((a, b, from));
                }
            }
        }
        out
    }

    /// When contacts `a` and `b`, of different feet, are both first on the ground, if they
    /// ever are together.
    pub fn down_together(&self, a: ContactId, b: ContactId) -> Option<f64> {
        let (ca, cb) = (self.contact(a), self.contact(b));
        let from = ca.activation.max(cb.activation);
        (a.foot != b.foot && from < ca.deactivation.min(cb.deactivation) - TIME_EPSILON)
            .then_some(from)
    }

    /// The contact's sole as it touches the ground (without the support margin), its
    /// corners `(x, y)` in the world.
    pub fn footprint(&self, id: ContactId) -> Vec<[f64; 2]> {
        let foot = &self.feet[id.foot];
        self.contact(id)
            .sole_corners(foot.sole.as_ref().unwrap_or(&self.sole))
            .iter()
            .map(|c| [c[0], c[1]])
            .collect()
    }

    /// The contact's place in the plan file, `contacts.left[1]`.
    pub fn contact_field(&self, id: ContactId) -> String {
        format!("contacts.{}[{}]", self.feet[id.foot].name, id.index)
    }

    /// The plan with each contact's activation and deactivation moved by its shifts `[on,
    /// off]` (s, one per [`Plan::contact_ids`], in that order; step timing).
    pub fn retimed(&self, shifts: &[[f64; 2]]) -> Plan {
        let mut out = self.clone();
        for (id, s) in self.contact_ids().into_iter().zip(shifts) {
            let c = &mut out.feet[id.foot].contacts[id.index];
            // Times that do not move stay as written, bit for bit.
            if s[0] != 0.0 {
                c.activation = super::round_time(c.activation + s[0]);
            }
            if s[1] != 0.0 {
                c.deactivation = super::round_time(c.deactivation + s[1]);
            }
        }
        out
    }

    /// The plan with each contact moved by its foot-frame displacement (one per
    /// [`Plan::contact_ids`], in that order): its sole with it, its height and yaw kept.
    pub fn displaced(&self, displacements: &[[f64; 2]]) -> Plan {
        let mut out = self.clone();
        for (id, d) in self.contact_ids().into_iter().zip(displacements) {
            let c = &mut out.feet[id.foot].contacts[id.index];
            c.position = c.displaced_position(*d);
        }
        out
    }
}
