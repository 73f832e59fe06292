//! The time grid and the contact phases derived from a plan.

use super::{Contact, Plan};

/// The transcription's time grid: `N` intervals of `δt` from `t₀`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeGrid {
    /// `t₀`, the earliest activation.
    pub start: f64,
    /// `T`, the latest deactivation.
    pub end: f64,
    /// `δt`.
    pub step: f64,
    /// `N = ceil((T − t₀)/δt − 1e-9)`.
    pub intervals: usize,
}

impl TimeGrid {
    /// `t_k = t₀ + k·δt`, rounded to 1e-12 s ([`round_time`]).
    pub fn time(&self, k: usize) -> f64 {
        round_time(self.start + k as f64 * self.step)
    }
}

/// A time rounded to 1e-12 s, so that `t₀ + k·δt` reads as its shortest decimal (3.8, not
/// 3.8000000000000003) in files and messages; times are validated to be far below the
/// magnitude where this loses precision.
pub fn round_time(t: f64) -> f64 {
    if t.abs() < 1e9 {
        (t * 1e12).round() / 1e12
    } else {
        t
    }
}

/// A maximal time span during which the same contacts are active.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPhase {
    /// Start time.
    pub start: f64,
    /// End time.
    pub end: f64,
    /// The active contacts, with their foot names.
    pub contacts: Vec<(String, Contact)>,
}

impl ContactPhase {
    /// Whether two or more feet are on the ground.
    pub fn is_double_support(&self) -> bool {
        self.contacts.len() >= 2
    }

    /// Mean position of the active contacts.
    pub fn mean_position(&self) -> [f64; 3] {
        let mut mean = [0.0; 3];
        for (_, c) in &self.contacts {
            for (m, p) in mean.iter_mut().zip(c.position) {
                *m += p / self.contacts.len() as f64;
            }
        }
        mean
    }
}

impl Plan {
    /// The time grid, or `None` for a plan without contacts.
    pub fn grid(&self) -> Option<TimeGrid> {
        let start = self
            .contacts()
            .map(|(_, c)| c.activation)
            .reduce(f64::min)?;
        let end = self
            .contacts()
            .map(|(_, c)| c.deactivation)
            .reduce(f64::max)?;
        let intervals = ((end - start) / self.sampling_time - 1e-9).ceil().max(0.0) as usize;
        Some(TimeGrid {
            start,
            end,
            step: self.sampling_time,
            intervals,
        })
    }

    /// The contact phases from `t₀` to `T`, in time order; consecutive spans with the same
    /// active contacts are merged. A span with no contact is a phase with none.
    pub fn phases(&self) -> Vec<ContactPhase> {
        let mut times: Vec<f64> = self
            .contacts()
            .flat_map(|(_, c)| [c.activation, c.deactivation])
            .collect();
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() <= super::TIME_EPSILON);
        let mut phases: Vec<ContactPhase> = Vec::new();
        for w in times.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let contacts: Vec<(String, Contact)> = self
                .active_contacts(mid)
                .into_iter()
                .map(|(n, c)| (n.to_string(), c.clone()))
                .collect();
            match phases.last_mut() {
                Some(last) if last.contacts == contacts => last.end = w[1],
                _ => phases.push(ContactPhase {
                    start: w[0],
                    end: w[1],
                    contacts,
                }),
            }
        }
        phases
    }
}

#[cfg(test)]
mod tests {
    use crate::plan::{Contact, Foot, Plan, Sole};

    fn c(x: f64, y: f64, a: f64, d: f64) -> Contact {
        Contact {
            position: [x, y, 0.0],
            yaw: 0.0,
            activation: a,
            deactivation: d,
            adjust: None,
        }
    }

    #[test]
    fn phases_of_a_step() {
        let plan = Plan::new(
            0.5,
            0.1,
            Sole::rectangle(0.2, 0.1),
            vec![
                Foot::new("left", vec![c(0.0, 0.1, 0.0, 2.0)]),
                Foot::new(
                    "right",
                    vec![c(0.0, -0.1, 0.0, 0.5), c(0.3, -0.1, 1.0, 2.0)],
                ),
            ],
        );
        let phases = plan.phases();
        let spans: Vec<_> = phases
            .iter()
            .map(|p| (p.start, p.end, p.contacts.len()))
            .collect();
        assert_eq!(spans, vec![(0.0, 0.5, 2), (0.5, 1.0, 1), (1.0, 2.0, 2)]);
        let grid = plan.grid().unwrap();
        assert_eq!(grid.intervals, 20);
        // 0.1 * 5 = 0.5 exactly at the boundary: the right foot is already off.
        assert_eq!(plan.active_contacts(grid.time(5)).len(), 1);
        assert_eq!(plan.active_contacts(grid.time(10)).len(), 2);
        // Round-off: 0.30000000000000004 vs an activation at 0.3.
        let t = 0.1 + 0.2;
        assert!(c(0.0, 0.0, 0.3, 1.0).is_active_at(t) && !c(0.0, 0.0, 0.0, 0.3).is_active_at(t));
    }

    #[test]
    fn interval_count_ignores_round_off() {
        let mut plan = Plan::new(
            0.5,
            0.1,
            Sole::rectangle(0.2, 0.1),
            vec![Foot::new("left", vec![c(0.0, 0.0, 0.0, 0.7)])],
        );
        assert_eq!(plan.grid().unwrap().intervals, 7);
        plan.sampling_time = 0.3;
        assert_eq!(plan.grid().unwrap().intervals, 3);
    }
}
