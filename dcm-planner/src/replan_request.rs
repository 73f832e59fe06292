//! What a replan starts from ([`Measurement`]) and why one is refused ([`ReplanError`]).

use nalgebra::Vector3;

/// What a replan starts from: when (any instant, or a node of the plan's grid), the measured
/// state, the measured `ω` (default: the plan in force's there) and whether to warm-start
/// (default: yes). Given to [`Replanner::replan`](crate::Replanner::replan).
///
/// ```no_run
/// # use dcm_planner::{Measurement, Planner, Replanner, plan_file};
/// # use nalgebra::Vector3;
/// # let plan = plan_file::load("plan.yaml".as_ref(), 20_001).unwrap();
/// let mut r = Replanner::new(Planner::default(), plan).unwrap();
/// let (com, velocity) = (Vector3::new(0.1, 0.0, 0.53), Vector3::new(0.3, 0.0, 0.0));
/// let replan = r.replan(Measurement::at(1.25, com, velocity)).unwrap();
/// # let _ = replan;
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    pub(crate) at: At,
    pub(crate) state: State,
    pub(crate) omega: Option<f64>,
    pub(crate) warm: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum At {
    Time(f64),
    Node(usize),
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum State {
    /// The measured CoM and its velocity: the DCM is `com + com_velocity/ω` and the new
    /// plan's first node carries them.
    Com {
        com: Vector3<f64>,
        com_velocity: Vector3<f64>,
    },
    /// The measured DCM; the new plan's CoM starts where the plan in force has it.
    Dcm(Vector3<f64>),
}

impl Measurement {
    /// The CoM `com` and CoM velocity `com_velocity` measured at any instant `t` in
    /// `[t₀, T)`. The new plan's nodes are `t` (carrying `com` and `com_velocity`), then the
    /// plan's grid nodes after `t`; its first interval `[t, t_{k+1})` is shorter and keeps
    /// interval `k`'s contacts and, with the Euler integrator, the rest of that interval's
    /// Euler step. A `t` within 1e-9 s of a node starts at that node. `t` must come after
    /// the plan in force's start and leave at least two grid intervals after the one it is
    /// in.
    pub fn at(t: f64, com: Vector3<f64>, com_velocity: Vector3<f64>) -> Self {
        Self {
            at: At::Time(t),
            state: State::Com { com, com_velocity },
            omega: None,
            warm: true,
        }
    }

    /// The CoM and CoM velocity measured at node `k` of the plan's grid
    /// (`first < k ≤ N − 2` of the plan in force).
    pub fn at_node(k: usize, com: Vector3<f64>, com_velocity: Vector3<f64>) -> Self {
        Self {
            at: At::Node(k),
            ..Self::at(0.0, com, com_velocity)
        }
    }

    /// The DCM `dcm` measured at node `k`; the new plan's CoM starts where the plan in force
    /// has it at node `k`.
    pub fn dcm_at_node(k: usize, dcm: Vector3<f64>) -> Self {
        Self {
            at: At::Node(k),
            state: State::Dcm(dcm),
            omega: None,
            warm: true,
        }
    }

    /// The measured `ω` (`None`: the plan in force's at the replan's start).
    pub fn omega(self, omega: impl Into<Option<f64>>) -> Self {
        Self {
            omega: omega.into(),
            ..self
        }
    }

    /// Whether to warm-start from the plan in force (the default) or start cold from the
    /// plan's own initial guess (for comparison).
    pub fn warm_start(self, warm: bool) -> Self {
        Self { warm, ..self }
    }
}

/// Why a replan was refused before anything was solved (inside
/// [`PlanError::InvalidReplan`](crate::PlanError::InvalidReplan)).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReplanError {
    /// The replan's time lies outside the plan's horizon `[start, end)`.
    #[error("a replan's time must lie in the plan's horizon [{start}, {end}) s, got {t}")]
    TimeOutsideThePlan {
        /// The time asked for, s.
        t: f64,
        /// The plan's start, s.
        start: f64,
        /// The plan's end, s.
        end: f64,
    },
    /// The replan would not start after the plan in force, or would leave fewer than two
    /// whole intervals of the plan.
    #[error(
        "a replan starts after the plan in force (which starts at {in_force} s, in interval {in_force_interval}) with at least two whole intervals left (by node {last_node} at {last_time} s): got {at} s, in interval {interval}"
    )]
    StartOutOfRange {
        /// The replan's start, s.
        at: f64,
        /// The grid interval it lies in.
        interval: usize,
        /// The plan in force's start, s.
        in_force: f64,
        /// The grid interval the plan in force starts in.
        in_force_interval: usize,
        /// The last node a replan may start at (`N − 2`).
        last_node: usize,
        /// Its time, s.
        last_time: f64,
    },
    /// A measured vector (`com`, `com_velocity`, `dcm`) is not finite.
    #[error("the measured {name} must be finite, got [{}, {}, {}]", value[0], value[1], value[2])]
    NotFinite {
        /// Which vector.
        name: &'static str,
        /// Its value.
        value: [f64; 3],
    },
    /// The measured `ω` is not a finite number > 0.
    #[error("ω must be a finite number > 0 (1/s), got {0}")]
    Omega(f64),
    /// The replanning horizon is not a finite time > 0.
    #[error("the replanning horizon must be a finite time > 0 s, got {0}")]
    Horizon(f64),
}
