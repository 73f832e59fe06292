//! Gaits that are valid but that a robot is unlikely to walk: steps longer than its legs
//! reach, double supports too short for the time grid to see, and crossed legs.

use super::{Contact, Plan, round_time};

/// A step longer than this many CoM heights is beyond what legs reach (a leg about as long
/// as the CoM is high, swung from under the hip to either side).
pub(crate) const PLAUSIBLE_STEP_PER_COM_HEIGHT: f64 = 2.0;

impl Plan {
    /// What about the gait looks implausible: each step (a foot going from one contact to
    /// its next) longer than `2·com_height` on the ground, and each double support shorter
    /// than `sampling_time` (the grid may step over it: the eCMP then jumps between two
    /// feet from one node to the next).
    pub fn gait_warnings(&self) -> Vec<String> {
        let mut out = self.long_steps();
        out.extend(self.short_double_supports());
        out.extend(self.crossed_feet());
        out
    }

    /// Feet named `left` and `right` on the ground together with the left one's origin to
    /// the right of the right one's (in the right foot's frame): crossed legs.
    fn crossed_feet(&self) -> Vec<String> {
        let index = |name: &str| self.feet.iter().position(|f| f.name == name);
        let (Some(l), Some(r)) = (index("left"), index("right")) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for (i, left) in self.feet[l].contacts.iter().enumerate() {
            for (j, right) in self.feet[r].contacts.iter().enumerate() {
                let from = left.activation.max(right.activation);
                if from >= left.deactivation.min(right.deactivation) - super::TIME_EPSILON {
                    continue;
                }
                let (s, c) = right.yaw.sin_cos();
                let across = -s * (left.position[0] - right.position[0])
                    + c * (left.position[1] - right.position[1]);
                if across < 0.0 {
                    out.push(format!(
                        "`contacts.left[{i}]` stands {:.3} m to the right of `contacts.right[{j}]` (from {} s): the legs would cross",
                        -across,
                        round_time(from)
                    ));
                }
            }
        }
        out
    }

    fn long_steps(&self) -> Vec<String> {
        let limit = PLAUSIBLE_STEP_PER_COM_HEIGHT * self.com_height;
        let mut out = Vec::new();
        for foot in &self.feet {
            let mut order: Vec<(usize, &Contact)> = foot.contacts.iter().enumerate().collect();
            order.sort_by(|a, b| a.1.activation.total_cmp(&b.1.activation));
            for pair in order.windows(2) {
                let ((i, from), (j, to)) = (pair[0], pair[1]);
                let length =
                    (to.position[0] - from.position[0]).hypot(to.position[1] - from.position[1]);
                if length > limit {
                    out.push(format!(
                        "`contacts.{name}[{j}]` is a step of {length:.3} m from `contacts.{name}[{i}]`, longer than 2·com_height ({limit:.3} m): no leg reaches that far",
                        name = foot.name
                    ));
                }
            }
        }
        out
    }

    fn short_double_supports(&self) -> Vec<String> {
        self.phases()
            .iter()
            .filter(|p| p.is_double_support())
            .filter(|p| p.end - p.start < self.sampling_time - super::TIME_EPSILON)
            .map(|p| {
                format!(
                    "the double support from {} to {} s lasts {} s, less than sampling_time ({} s): the grid may step over it and the eCMP jump from one foot to the other between two nodes",
                    round_time(p.start),
                    round_time(p.end),
                    round_time(p.end - p.start),
                    self.sampling_time
                )
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use crate::scenarios::Walk;

    #[test]
    fn a_long_step_and_a_short_double_support_are_warned_about() {
        let walk = Walk {
            steps: 4,
            ..Walk::default()
        }
        .plan();
        assert!(
            walk.gait_warnings().is_empty(),
            "{:?}",
            walk.gait_warnings()
        );
        // The right foot's second contact 1.05 m ahead of its first (2·0.53 = 1.06 allows
        // it), then the left's 1.2 m.
        let mut long = walk.clone();
        long.feet[1].contacts[1].position[0] = long.feet[1].contacts[0].position[0] + 1.05;
        assert!(
            long.gait_warnings().is_empty(),
            "{:?}",
            long.gait_warnings()
        );
        long.feet[0].contacts[1].position[0] = long.feet[0].contacts[0].position[0] + 1.2;
        let w = long.gait_warnings().join("\n");
        assert!(
            w.contains("`contacts.left[1]` is a step of 1.200 m from `contacts.left[0]`"),
            "{w}"
        );
        // A double support of 0.05 s at δt 0.1: the right foot lands 0.05 s before the left
        // lifts.
        let mut short = walk.clone();
        let lift = short.feet[0].contacts[0].deactivation;
        let right = &mut short.feet[1].contacts[1];
        let early = right.activation - (lift - 0.05);
        right.activation -= early;
        let w = short.gait_warnings().join("\n");
        assert!(
            w.contains("lasts 0.05 s, less than sampling_time (0.1 s)"),
            "{w}"
        );
        // The left foot's second contact 0.1 m to the right of the right foot's second one,
        // the soles apart (2 cm across), while both stand: crossed legs.
        let mut crossed = walk.clone();
        let right = crossed.feet[1].contacts[1].position;
        crossed.feet[0].contacts[1].position[1] = right[1] - 0.1;
        let w = crossed.gait_warnings().join("\n");
        assert!(
            w.contains("`contacts.left[1]` stands 0.100 m to the right of `contacts.right[1]`"),
            "{w}"
        );
    }
}
