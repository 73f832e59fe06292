//! Ready-made footstep plans: the paper's stairs and the other walks the planner is tested
//! and benchmarked on. The YAML files in the repository's `examples/` hold the same plans.

use crate::plan::{Contact, Foot, Plan, Sole};

/// A regular walk: the swing foot alternates (right first) and lands one body step ahead.
/// The body frame advances by `step_length` forward and `lateral_step` sideways and turns by
/// `yaw_per_step` each step; feet stand `step_width` apart across it.
#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    /// Number of footfalls.
    pub steps: usize,
    /// Forward advance per step, m.
    pub step_length: f64,
    /// Sideways advance per step (to the left), m.
    pub lateral_step: f64,
    /// Height change per step, m (stairs up > 0).
    pub step_height: f64,
    /// Turn per step, rad.
    pub yaw_per_step: f64,
    /// Distance between the feet's centres across the body, m.
    pub step_width: f64,
    /// Single-support duration, s.
    pub single_support: f64,
    /// Double-support duration between steps, s.
    pub double_support: f64,
    /// First double support, s.
    pub initial_double_support: f64,
    /// Last double support, s.
    pub final_double_support: f64,
    /// `z₀`, m.
    pub com_height: f64,
    /// `δt`, s.
    pub sampling_time: f64,
}

impl Default for Walk {
    /// Three 0.15 m steps on flat ground, iCub-sized, 4 s at 0.1 s.
    fn default() -> Self {
        Self {
            steps: 3,
            step_length: 0.15,
            lateral_step: 0.0,
            step_height: 0.0,
            yaw_per_step: 0.0,
            step_width: 0.14,
            single_support: 0.6,
            double_support: 0.3,
            initial_double_support: 0.7,
            final_double_support: 0.9,
            com_height: 0.53,
            sampling_time: 0.1,
        }
    }
}

impl Walk {
    /// The plan of this walk, with the 0.2 × 0.08 m sole.
    pub fn plan(&self) -> Plan {
        let cycle = self.single_support + self.double_support;
        let end = match self.steps {
            0 => self.initial_double_support + self.final_double_support,
            n => {
                self.initial_double_support + n as f64 * cycle - self.double_support
                    + self.final_double_support
            }
        };
        let pose = |j: usize| {
            let yaw = self.yaw_per_step * j as f64;
            let (mut x, mut y) = (0.0, 0.0);
            for i in 0..j {
                let heading = self.yaw_per_step * (i + 1) as f64;
                let (s, c) = heading.sin_cos();
                x += c * self.step_length - s * self.lateral_step;
                y += s * self.step_length + c * self.lateral_step;
            }
            (x, y, self.step_height * j as f64, yaw)
        };
        let foot_at = |j: usize, side: f64, activation: f64, deactivation: f64| {
            let (x, y, z, yaw) = pose(j);
            let (s, c) = yaw.sin_cos();
            let half = side * self.step_width / 2.0;
            Contact {
                position: [x - s * half, y + c * half, z],
                yaw,
                activation,
                deactivation,
                adjust: None,
            }
        };
        let mut left = Vec::new();
        let mut right = Vec::new();
        let (mut left_since, mut right_since) = ((0usize, 0.0), (0usize, 0.0));
        for j in 1..=self.steps {
            let lift = self.initial_double_support + (j - 1) as f64 * cycle;
            let land = lift + self.single_support;
            let right_swings = j % 2 == 1;
            let (since, list, side) = if right_swings {
                (&mut right_since, &mut right, -1.0)
            } else {
                (&mut left_since, &mut left, 1.0)
            };
            list.push(foot_at(since.0, side, since.1, lift));
            *since = (j, land);
        }
        left.push(foot_at(left_since.0, 1.0, left_since.1, end));
        right.push(foot_at(right_since.0, -1.0, right_since.1, end));
        Plan::new(
            self.com_height,
            self.sampling_time,
            Sole::rectangle(0.2, 0.08),
            vec![Foot::new("left", left), Foot::new("right", right)],
        )
    }
}

/// Every feasible bundled scenario with its name, in the order the README lists them.
pub fn all_feasible() -> Vec<(&'static str, Plan)> {
    vec![
        ("paper stairs", paper_stairs()),
        ("flat walk", flat_walk()),
        ("stairs down", stairs_down()),
        ("turning walk", turning_walk()),
        ("lateral step", lateral_step()),
        ("standing still", standing_still()),
        ("long walk", long_walk()),
    ]
}

/// The paper's scenario: straight up three 5 cm stairs, 4 s at 0.1 s (40 intervals).
pub fn paper_stairs() -> Plan {
    Walk {
        step_length: 0.2,
        step_height: 0.05,
        ..Walk::default()
    }
    .plan()
}

/// Flat walking, four 0.15 m steps.
pub fn flat_walk() -> Plan {
    Walk {
        steps: 4,
        ..Walk::default()
    }
    .plan()
}

/// Straight down three 5 cm stairs.
pub fn stairs_down() -> Plan {
    Walk {
        step_length: 0.2,
        step_height: -0.05,
        ..Walk::default()
    }
    .plan()
}

/// A turning walk: the yaw changes by 0.2 rad per step.
pub fn turning_walk() -> Plan {
    Walk {
        steps: 4,
        step_length: 0.12,
        yaw_per_step: 0.2,
        ..Walk::default()
    }
    .plan()
}

/// Side-stepping 0.1 m to the right: the right foot leads (the walk's first swing foot),
/// then the left one follows to stand beside it, so that the soles never overlap.
pub fn lateral_step() -> Plan {
    let mut plan = Walk {
        steps: 2,
        step_length: 0.0,
        lateral_step: -0.1,
        ..Walk::default()
    }
    .plan();
    let right = plan.feet[1].contacts[1].position;
    let left = plan.feet[0].contacts.last_mut().expect("two contacts");
    left.position[1] = right[1] + Walk::default().step_width;
    plan
}

/// Standing still: one double support of 2 s.
pub fn standing_still() -> Plan {
    Walk {
        steps: 0,
        initial_double_support: 2.0,
        final_double_support: 0.0,
        ..Walk::default()
    }
    .plan()
}

/// A long walk: 30 steps at 0.05 s.
pub fn long_walk() -> Plan {
    Walk {
        steps: 30,
        sampling_time: 0.05,
        ..Walk::default()
    }
    .plan()
}

/// A plan no trajectory can meet: standing still with the DCM at the toes moving forward at
/// 0.3 m/s. One step later the DCM is past every sole, and as the DCM always diverges from
/// the VRP it can never come back over the feet to stop. (Feet far apart are not enough:
/// with ω free, the DCM can travel any distance in time by raising ω.)
pub fn unstoppable_push() -> Plan {
    let mut plan = standing_still();
    plan.initial_state.dcm = Some([0.12, 0.0, 0.53]);
    plan.initial_state.dcm_velocity = Some([0.3, 0.0, 0.0]);
    plan
}

/// A flat walk of `steps` steps sampled so that it has about `intervals` intervals
/// (for the benchmarks).
pub fn walk_with_intervals(intervals: usize) -> Plan {
    let steps = (intervals / 9).max(1);
    let walk = Walk {
        steps,
        ..Walk::default()
    };
    let horizon = walk.plan().grid().map_or(1.0, |g| g.end - g.start);
    Walk {
        sampling_time: horizon / intervals as f64,
        ..walk
    }
    .plan()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenarios_are_valid_with_the_stated_sizes() {
        let paper = paper_stairs();
        paper.validate().unwrap();
        assert_eq!(paper.grid().unwrap().intervals, 40);
        assert!((paper.grid().unwrap().end - 4.0).abs() < 1e-12);
        let heights: Vec<f64> = paper.contacts().map(|(_, c)| c.position[2]).collect();
        assert!(heights.iter().any(|h| (h - 0.15).abs() < 1e-12));
        for plan in [
            flat_walk(),
            stairs_down(),
            turning_walk(),
            lateral_step(),
            standing_still(),
            long_walk(),
        ] {
            plan.validate().unwrap();
        }
        assert_eq!(standing_still().phases().len(), 1);
        assert_eq!(
            long_walk()
                .feet
                .iter()
                .map(|f| f.contacts.len())
                .sum::<usize>(),
            32
        );
        for n in [40, 80, 160, 320, 640, 1280] {
            assert_eq!(walk_with_intervals(n).grid().unwrap().intervals, n);
        }
    }
}
