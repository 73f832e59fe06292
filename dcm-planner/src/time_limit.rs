//! The one rule for a time limit, shared by the command's flags, the planner's and the
//! replanner's settings, the C API and Python: more than 0 s and at most
//! [`MAX_TIME_LIMIT_S`], so that a deadline `now + limit` is always a time the clock can hold.

use std::time::Duration;

/// The longest time limit accepted, in seconds (about 32 years): far beyond any plan, far
/// below what the clock overflows at (a `Duration` from about 1.8e19 s, an `Instant` sooner).
pub const MAX_TIME_LIMIT_S: f64 = 1e9;

/// Why a time limit was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a time limit must be more than 0 s and at most {MAX_TIME_LIMIT_S:e} s, got {0:?} s")]
#[non_exhaustive]
pub struct TimeLimitError(pub f64);

/// `seconds` as a time limit, if it is one (NaN, infinite, 0 or less, or more than
/// [`MAX_TIME_LIMIT_S`] is not).
pub fn time_limit(seconds: f64) -> Result<Duration, TimeLimitError> {
    if seconds > 0.0 && seconds <= MAX_TIME_LIMIT_S {
        // Below a nanosecond the clock reads 0: that is no limit to keep either.
        Some(Duration::from_secs_f64(seconds)).filter(|d| !d.is_zero())
    } else {
        None
    }
    .ok_or(TimeLimitError(seconds))
}

/// Checks a limit given as a [`Duration`] by the same rule.
pub fn check(limit: Duration) -> Result<(), TimeLimitError> {
    time_limit(limit.as_secs_f64()).map(drop)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bound_is_kept_and_everything_past_it_refused() {
        assert!(time_limit(1e-9).is_ok());
        assert!(time_limit(1e-12).is_err(), "reads as 0 s");
        assert!(time_limit(MAX_TIME_LIMIT_S).is_ok());
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 9.3e18, 1e300, f64::MAX] {
            assert!(time_limit(bad).is_err(), "{bad}");
        }
        assert!(check(Duration::from_secs(u64::MAX)).is_err());
        assert!(check(Duration::ZERO).is_err());
        let message = time_limit(1e300).unwrap_err().to_string();
        assert!(
            message.contains("at most 1e9 s") && message.contains("1e300"),
            "{message}"
        );
    }
}
