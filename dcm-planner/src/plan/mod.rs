//! The footstep plan in memory: what the planner is asked to do. Buildable in code; the
//! `dcm-plan` command builds it from YAML.

mod adjustment;
mod gait;
mod phases;
mod validate;

pub use adjustment::{
    AdjustmentBox, ContactId, DEFAULT_CLEARANCE, DEFAULT_MAX_SPEED, DEFAULT_TIMING,
    DEFAULT_TIMING_WEIGHT, StepAdjustment,
};
pub use phases::{ContactPhase, TimeGrid, round_time};
pub use validate::{
    DEFAULT_MAX_NODES, MAX_COORDINATE, MAX_SCALAR, MAX_TIME, MAX_WEIGHT, MIN_INTERVALS,
    ValidationError,
};

/// Tolerance of the phase test: a node within this of a contact switch counts as after it,
/// so round-off in `t₀ + k·δt` never moves a node across a phase boundary.
pub const TIME_EPSILON: f64 = 1e-9;
/// Soles whose heights differ by less than this stand at one height (2-D support).
pub const HEIGHT_EPSILON: f64 = 1e-6;

/// The integrator of the multiple-shooting transcription.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Integrator {
    /// Explicit Euler, as in the paper.
    #[default]
    Euler,
    /// Exact integration of the DCM dynamics with the inputs held over the interval.
    Exact,
}

impl Integrator {
    /// Its name in a plan file and on the command line: `euler` or `exact`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Euler => "euler",
            Self::Exact => "exact",
        }
    }
}

/// One foothold: where a foot stands and when.
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Position of the foot frame (the sole's origin), m.
    pub position: [f64; 3],
    /// Rotation of the foot about the vertical axis, rad.
    pub yaw: f64,
    /// Time the contact starts, s.
    pub activation: f64,
    /// Time the contact ends, s.
    pub deactivation: f64,
    /// Its own step-adjustment box, overriding the plan's ([`Plan::step_adjustment`]).
    pub adjust: Option<AdjustmentBox>,
}

impl Contact {
    /// Whether the contact is active at `t` (with [`TIME_EPSILON`] on both switches).
    pub fn is_active_at(&self, t: f64) -> bool {
        self.activation <= t + TIME_EPSILON && t < self.deactivation - TIME_EPSILON
    }

    /// The position as a nalgebra vector.
    pub fn position_vector(&self) -> nalgebra::Vector3<f64> {
        self.position.into()
    }

    /// The sole's corners in the world frame.
    pub fn sole_corners(&self, sole: &Sole) -> Vec<[f64; 3]> {
        let (s, c) = self.yaw.sin_cos();
        sole.corners
            .iter()
            .map(|p| {
                [
                    self.position[0] + c * p[0] - s * p[1],
                    self.position[1] + s * p[0] + c * p[1],
                    self.position[2],
                ]
            })
            .collect()
    }
}

/// A foot (or hand, or any body that touches the ground) and its time-ordered contacts.
#[derive(Debug, Clone, PartialEq)]
pub struct Foot {
    /// The foot's name (`left`, `right`, `front_left`, ...), unique, used in the
    /// trajectory's `contacts` column.
    pub name: String,
    /// Its contacts, in time order, not overlapping.
    pub contacts: Vec<Contact>,
    /// Its own sole; `None`: the plan's [`Plan::sole`].
    pub sole: Option<Sole>,
}

impl Foot {
    /// A foot with the plan's sole.
    pub fn new(name: impl Into<String>, contacts: Vec<Contact>) -> Self {
        Self {
            name: name.into(),
            contacts,
            sole: None,
        }
    }
}

/// The sole: a convex polygon in the foot frame (x forward, y left).
#[derive(Debug, Clone, PartialEq)]
pub struct Sole {
    /// The polygon's corners, in order around it.
    pub corners: Vec<[f64; 2]>,
}

impl Sole {
    /// The polygon with every edge moved inward by `margin`, counter-clockwise; `None` when
    /// the sole is too small for it (an edge would vanish or turn over).
    pub fn shrunk(&self, margin: f64) -> Option<Sole> {
        let mut c = self.corners.clone();
        let n = c.len();
        if n < 3 {
            return None;
        }
        let area2: f64 = (0..n)
            .map(|i| {
                let (a, b) = (c[i], c[(i + 1) % n]);
                a[0] * b[1] - a[1] * b[0]
            })
            .sum();
        if area2 < 0.0 {
            c.reverse();
        }
        if margin == 0.0 {
            return Some(Sole { corners: c });
        }
        // Edge i from c[i] to c[i+1], moved left (inward) by `margin`: a point and direction.
        let edges: Vec<([f64; 2], [f64; 2])> = (0..n)
            .map(|i| {
                let (a, b) = (c[i], c[(i + 1) % n]);
                let d = [b[0] - a[0], b[1] - a[1]];
                let len = d[0].hypot(d[1]);
                let inward = [-d[1] / len, d[0] / len];
                ([a[0] + margin * inward[0], a[1] + margin * inward[1]], d)
            })
            .collect();
        let mut corners = Vec::with_capacity(n);
        for i in 0..n {
            // Corner i joins edge i−1 and edge i.
            let (p, d) = edges[(i + n - 1) % n];
            let (q, e) = edges[i];
            let det = d[0] * e[1] - d[1] * e[0];
            if det.abs() < 1e-15 {
                return None;
            }
            let s = ((q[0] - p[0]) * e[1] - (q[1] - p[1]) * e[0]) / det;
            corners.push([p[0] + s * d[0], p[1] + s * d[1]]);
        }
        // Every edge keeps its direction, or the margin ate it.
        let keeps = (0..n).all(|i| {
            let (a, b) = (corners[i], corners[(i + 1) % n]);
            let d = edges[i].1;
            (b[0] - a[0]) * d[0] + (b[1] - a[1]) * d[1] > 1e-12
        });
        keeps.then_some(Sole { corners })
    }

    /// A rectangle of `length` (along x) by `width` (along y) centred on the foot frame.
    pub fn rectangle(length: f64, width: f64) -> Self {
        let (a, b) = (length / 2.0, width / 2.0);
        Self {
            corners: vec![[a, b], [-a, b], [-a, -b], [a, -b]],
        }
    }
}

/// A diagonal weight of a 3-vector norm (a scalar weight is `[w, w, w]`).
pub type Weight3 = [f64; 3];

/// The cost weights of eq. (7).
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    /// `Q`: DCM tracking at nodes `0..N−1`.
    pub dcm_tracking: Weight3,
    /// `Q_N`: DCM tracking at node `N`.
    pub dcm_terminal: Weight3,
    /// `R`: ω̇ effort.
    pub omega_dot: f64,
    /// `P_ξ`: DCM rate.
    pub dcm_rate: Weight3,
    /// `P_r`: VRP rate.
    pub vrp_rate: Weight3,
    /// `P_ω`: ω̇ rate.
    pub omega_dot_rate: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Self {
            dcm_tracking: [1.0; 3],
            dcm_terminal: [1.0; 3],
            omega_dot: 1.0,
            dcm_rate: [1.0; 3],
            vrp_rate: [100.0; 3],
            omega_dot_rate: 10.0,
        }
    }
}

/// The initial state; what is left out takes its default (at rest over the first support).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InitialState {
    /// `ξ_init`; default: mean position of the contacts active at `t₀`, raised by `z₀`.
    pub dcm: Option<[f64; 3]>,
    /// `ξ̇_init`; default: zero.
    pub dcm_velocity: Option<[f64; 3]>,
    /// `ω_init`; default: `ω₀ = √(g/z₀)`.
    pub omega: Option<f64>,
}

/// A sample of an external DCM reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceSample {
    /// Time, s.
    pub t: f64,
    /// `ξ*(t)`, m.
    pub dcm: [f64; 3],
}

/// Bounds on the solution beyond the problem's own.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Limits {
    /// `[min, max]` on `ω_k`, `k = 0..N`, 1/s.
    pub omega: Option<[f64; 2]>,
}

/// How the feet swing between contacts.
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SwingSettings {
    /// How far above the higher of its two contacts the sole's origin passes, m (0 to 0.5).
    pub height: f64,
    /// When it is highest, as a fraction of the swing (strictly between 0 and 1).
    pub apex: f64,
    /// The downward speed at touchdown, m/s (≥ 0).
    pub landing_velocity: f64,
}

impl Default for SwingSettings {
    fn default() -> Self {
        Self {
            height: 0.03,
            apex: 0.5,
            landing_velocity: 0.0,
        }
    }
}

/// A complete footstep plan.
///
/// ```
/// use dcm_planner::plan::{Contact, Foot, Plan, Sole};
/// let stand = |y: f64| Contact { position: [0.0, y, 0.0], yaw: 0.0, activation: 0.0, deactivation: 1.0, adjust: None };
/// let plan = Plan::new(0.53, 0.1, Sole::rectangle(0.2, 0.08), vec![
///     Foot::new("left", vec![stand(0.07)]),
///     Foot::new("right", vec![stand(-0.07)]),
/// ]);
/// plan.validate().unwrap();
/// assert_eq!(plan.grid().unwrap().intervals, 10);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Nominal CoM height `z₀`, m.
    pub com_height: f64,
    /// Sampling time `δt`, s.
    pub sampling_time: f64,
    /// Gravity `g`, m/s².
    pub gravity: f64,
    /// The transcription's integrator.
    pub integrator: Integrator,
    /// The sole polygon of every foot without its own ([`Foot::sole`]).
    pub sole: Sole,
    /// Every sole is shrunk by this distance (m) before the supports are formed, so that the
    /// eCMP keeps it from the soles' edges.
    pub support_margin: f64,
    /// The feet and their contacts.
    pub feet: Vec<Foot>,
    /// The initial state.
    pub initial_state: InitialState,
    /// The cost weights.
    pub weights: Weights,
    /// An external DCM reference replacing the built-in one: linearly interpolated samples.
    pub dcm_reference: Option<Vec<ReferenceSample>>,
    /// Bounds on `ω`.
    pub limits: Limits,
    /// How far replans with step adjustment may move the contacts; `None`:
    /// [`StepAdjustment::default`]. The first plan never moves them.
    pub step_adjustment: Option<StepAdjustment>,
    /// How the feet swing between their contacts.
    pub swing: SwingSettings,
}

impl Plan {
    /// A plan with the default gravity (9.81), integrator, initial state and weights.
    pub fn new(com_height: f64, sampling_time: f64, sole: Sole, feet: Vec<Foot>) -> Self {
        Self {
            com_height,
            sampling_time,
            gravity: 9.81,
            integrator: Integrator::Euler,
            sole,
            support_margin: 0.0,
            feet,
            initial_state: InitialState::default(),
            weights: Weights::default(),
            dcm_reference: None,
            limits: Limits::default(),
            step_adjustment: None,
            swing: SwingSettings::default(),
        }
    }

    /// `ω₀ = √(g/z₀)`.
    pub fn nominal_omega(&self) -> f64 {
        (self.gravity / self.com_height).sqrt()
    }

    /// All contacts with the name of their foot.
    pub fn contacts(&self) -> impl Iterator<Item = (&str, &Contact)> {
        self.feet
            .iter()
            .flat_map(|f| f.contacts.iter().map(move |c| (f.name.as_str(), c)))
    }

    /// The contacts active at `t`, sorted by foot name.
    pub fn active_contacts(&self, t: f64) -> Vec<(&str, &Contact)> {
        let mut active: Vec<_> = self.contacts().filter(|(_, c)| c.is_active_at(t)).collect();
        active.sort_by(|a, b| a.0.cmp(b.0));
        active
    }

    /// The contacts of interval `k`: on the ground throughout `[t_k, t_{k+1}]`
    /// (the end clipped at `T`), with [`TIME_EPSILON`] on both switches; sorted by foot name.
    pub fn interval_contacts(&self, grid: &TimeGrid, k: usize) -> Vec<(&Foot, &Contact)> {
        self.contacts_during(grid.time(k), grid.time(k + 1).min(grid.end))
    }

    /// The contacts on the ground throughout `[start, end]` (within 1e-9 s), sorted by
    /// foot name: [`Plan::interval_contacts`] for any interval.
    pub fn contacts_during(&self, start: f64, end: f64) -> Vec<(&Foot, &Contact)> {
        let mut on: Vec<(&Foot, &Contact)> = self
            .feet
            .iter()
            .flat_map(|f| f.contacts.iter().map(move |c| (f, c)))
            .filter(|(_, c)| {
                c.activation <= start + TIME_EPSILON && end <= c.deactivation + TIME_EPSILON
            })
            .collect();
        on.sort_by(|a, b| a.0.name.cmp(&b.0.name));
        on
    }

    /// The sole of `foot` as the supports use it: its own or the plan's, shrunk by the
    /// support margin (`None` when too small for it).
    pub fn support_sole(&self, foot: &Foot) -> Option<Sole> {
        foot.sole
            .as_ref()
            .unwrap_or(&self.sole)
            .shrunk(self.support_margin)
    }

    /// The world corners of the soles of interval `k`'s contacts, one list per contact.
    pub fn interval_soles(&self, grid: &TimeGrid, k: usize) -> Vec<Vec<[f64; 3]>> {
        self.interval_contacts(grid, k)
            .iter()
            .filter_map(|(f, c)| self.support_sole(f).map(|s| c.sole_corners(&s)))
            .collect()
    }

    /// `ξ_init`, with its default.
    pub fn initial_dcm(&self) -> Option<[f64; 3]> {
        if let Some(dcm) = self.initial_state.dcm {
            return Some(dcm);
        }
        let grid = self.grid()?;
        let active = self.interval_contacts(&grid, 0);
        if active.is_empty() {
            return None;
        }
        let mut mean = [0.0; 3];
        for (_, c) in &active {
            for (m, p) in mean.iter_mut().zip(c.position) {
                *m += p / active.len() as f64;
            }
        }
        mean[2] += self.com_height;
        Some(mean)
    }

    /// `ξ̇_init`, with its default.
    pub fn initial_dcm_velocity(&self) -> [f64; 3] {
        self.initial_state.dcm_velocity.unwrap_or([0.0; 3])
    }

    /// `ω_init`, with its default: `ω₀ = √(g/z₀)` whenever that puts the initial
    /// eCMP at the height of the first support; when a given `initial_state.dcm` stands at
    /// another height (so that `ω₀` would make the plan invalid), the frequency that puts the
    /// eCMP on the ground for that DCM height and vertical velocity, so that nobody has to
    /// type `ω` to seven digits.
    pub fn initial_omega(&self) -> f64 {
        if let Some(omega) = self.initial_state.omega {
            return omega;
        }
        let nominal = self.nominal_omega();
        let (Some(dcm), Some((lo, hi))) = (self.initial_state.dcm, self.initial_support_heights())
        else {
            return nominal;
        };
        let v = self.initial_dcm_velocity()[2];
        let ecmp_height = |w: f64| dcm[2] - v / w - self.gravity / (w * w);
        let at_nominal = ecmp_height(nominal);
        if at_nominal >= lo - HEIGHT_EPSILON && at_nominal <= hi + HEIGHT_EPSILON {
            return nominal;
        }
        let ground = at_nominal.clamp(lo, hi);
        rest_frequency(self.gravity, dcm[2] - ground, v).unwrap_or(nominal)
    }

    /// Lowest and highest sole of the contacts of interval 0.
    pub fn initial_support_heights(&self) -> Option<(f64, f64)> {
        let grid = self.grid()?;
        self.interval_contacts(&grid, 0)
            .iter()
            .map(|(_, c)| c.position[2])
            .fold(None, |acc, z| match acc {
                None => Some((z, z)),
                Some((l, h)) => Some((f64::min(l, z), f64::max(h, z))),
            })
    }
}

/// The `ω > 0` with `g/ω² + v/ω = height` (the eCMP `height` below a DCM moving up at `v`),
/// if there is one.
pub fn rest_frequency(gravity: f64, height: f64, v: f64) -> Option<f64> {
    // height·ω² − v·ω − g = 0, the positive root.
    let root = ((v * v + 4.0 * height * gravity).sqrt() + v) / (2.0 * height);
    (height > 0.0 && root.is_finite() && root > 0.0).then_some(root)
}
