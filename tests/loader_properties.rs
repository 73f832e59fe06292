//! The plan loader never panics, whatever the text: valid plans with random values, and
//! plans broken by deletions, insertions and truncation.

use dcm_plan::plan_file::parse;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

fn plan_text(values: &[f64], yaw: f64) -> String {
    format!(
        "com_height: {}\nsampling_time: {}\ngravity: {}\nfoot: {{length: {}, width: {}}}\ncontacts:\n  left:\n    - {{position: [{}, 0.07, 0.0], yaw: {yaw}, activation: {}, deactivation: {}}}\n  right:\n    - {{position: [0.0, -0.07, {}], activation: 0.0, deactivation: {}}}\nweights: {{vrp_rate: {}}}\n",
        values[0],
        values[1],
        values[2],
        values[3],
        values[4],
        values[5],
        values[6],
        values[7],
        values[8],
        values[9],
        values[10]
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel("proptest-regressions"))), ..ProptestConfig::default() })]

    #[test]
    fn valid_shaped_plans_with_any_numbers(values in prop::collection::vec(prop_oneof![-10.0..10.0f64, Just(0.0), Just(f64::NAN), Just(f64::INFINITY), Just(1e-12), Just(1e300)], 11), yaw in -7.0..7.0f64) {
        let text = plan_text(&values, yaw).replace("NaN", ".nan").replace("inf", ".inf");
        match parse(&text, "p.yaml", 20_001) {
            Ok(plan) => {
                prop_assert!(plan.validate().is_ok());
                // A plan the loader accepts transcribes without panicking.
                prop_assert!(dcm_planner::Planner::default().transcribe(&plan).is_ok());
            }
            Err(e) => {
                prop_assert!(e.to_string().starts_with("p.yaml"));
                prop_assert!(e.field.is_some(), "every value error names its field: {e}");
            }
        }
    }

    #[test]
    fn broken_text_never_panics(cut in 0usize..400, insert in "[ -~\\n\\t\\[\\]{}:,-]{0,12}", at in 0usize..400, drop_len in 0usize..20) {
        let base = plan_text(&[0.53, 0.1, 9.81, 0.2, 0.08, 0.0, 0.0, 1.6, 0.0, 1.6, 100.0], 0.0);
        let mut text: String = base.chars().take(cut.max(1)).collect();
        let at = at.min(text.len());
        let at = (0..=at).rev().find(|i| text.is_char_boundary(*i)).unwrap_or(0);
        text.insert_str(at, &insert);
        let end = (at + drop_len).min(text.len());
        if text.is_char_boundary(end) {
            text.replace_range(at..end, "");
        }
        let _ = parse(&text, "p.yaml", 20_001);
        let _ = parse(&format!("{text}{base}"), "p.yaml", 20_001);
    }

    #[test]
    fn plausible_plans_load_and_transcribe(
        com_height in 0.2..1.2f64,
        sampling_time in 0.01..0.3f64,
        gravity in 1.0..20.0f64,
        length in 0.05..0.4f64,
        width in 0.03..0.2f64,
        x in -0.3..0.3f64,
        z in -0.1..0.1f64,
        yaw in -3.2..3.2f64,
        left_end in 0.5..3.0f64,
        right_end in 0.5..3.0f64,
    ) {
        let text = plan_text(&[com_height, sampling_time, gravity, length, width, x, 0.0, left_end, z, right_end, 10.0], yaw);
        match parse(&text, "p.yaml", 20_001) {
            Ok(plan) => {
                let t = dcm_planner::Planner::default().transcribe(&plan);
                prop_assert!(t.is_ok(), "{:?}", t.err());
            }
            // Only the initial eCMP can be outside the first support here (feet at different
            // heights or turned): a clear validation error, never a panic.
            Err(e) => prop_assert!(e.field.is_some(), "{e}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel("proptest-regressions"))), ..ProptestConfig::default() })]

    /// Random plausible plans solve to a checked trajectory or fail with the solver's
    /// status: never a panic, never an unchecked trajectory.
    #[test]
    fn plausible_plans_plan_or_fail_cleanly(
        com_height in 0.3..1.0f64,
        sampling_time in 0.05..0.2f64,
        x in -0.15..0.15f64,
        z in -0.05..0.05f64,
        yaw in -0.5..0.5f64,
        left_end in 0.8..2.0f64,
        right_end in 0.8..2.0f64,
    ) {
        let text = plan_text(&[com_height, sampling_time, 9.81, 0.2, 0.08, x, 0.0, left_end, z, right_end, 100.0], yaw);
        if let Ok(plan) = parse(&text, "p.yaml", 20_001) {
            match dcm_planner::Planner::default().plan(&plan) {
                Ok(t) => prop_assert!(dcm_planner::verify::verify(&plan, &t).max() <= 1e-6),
                Err(dcm_planner::PlanError::NotSolved { status, .. }) => prop_assert!(!status.is_optimal()),
                Err(other) => prop_assert!(false, "{other}"),
            }
        }
    }
}

/// The case proptest once shrank to (a node count beyond `usize`), replayed by name too.
#[test]
fn the_stored_regression_is_a_located_error() {
    let values = [
        1e-12,
        1e-12,
        1e-12,
        3.108733344088263,
        2.3215761974750473,
        0.0,
        0.0,
        1e-12,
        1e-12,
        1e-12,
        1e-12,
    ];
    let e = parse(&plan_text(&values, 0.0), "p.yaml", 20_001).unwrap_err();
    assert!(e.field.is_some() && e.position.is_some(), "{e}");
}
