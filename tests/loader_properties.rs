//! The plan loader never panics, whatever the text: valid plans with random values, and
//! plans broken by deletions, insertions and truncation. The properties about parsed plans
//! count the cases that parsed, and fail when too few did.

use dcm_plan::plan_file::parse;
use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, TestCaseError, TestRunner};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The fewest cases of each property that must reach its check, about half of those that do
/// (measured over 5 runs: 115 to 127 of 400; 220 to 245 of 400; all 24 plus the stored
/// regression case): a property whose cases never reach it checks nothing.
const PARSED_ANY_NUMBERS: usize = 60;
const PARSED_PLAUSIBLE: usize = 120;
const SOLVED_PLAUSIBLE: usize = 16;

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

/// The configuration of the properties below, over `cases` generated cases.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::SourceParallel(
            "proptest-regressions",
        ))),
        source_file: Some(file!()),
        ..ProptestConfig::default()
    }
}

/// Runs `property` over `cases` cases of `strategy`, and returns how many of them it counted
/// (`property` returns whether the case reached the check that matters: a plan that parsed).
fn run_counting<S: Strategy>(
    cases: u32,
    strategy: S,
    property: impl Fn(S::Value) -> Result<bool, TestCaseError>,
) -> usize {
    let counted = AtomicUsize::new(0);
    let mut runner = TestRunner::new(config(cases));
    let result = runner.run(&strategy, |value| {
        if property(value)? {
            counted.fetch_add(1, Ordering::Relaxed);
        }
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    counted.into_inner()
}

#[test]
fn valid_shaped_plans_with_any_numbers() {
    // Each value a plausible one (the base plan's, scaled by 0.8 to 1.2) or, one time in 11,
    // any number: about a third of the plans have none but plausible values.
    let base = [0.53, 0.1, 9.81, 0.2, 0.08, 0.0, 0.0, 1.6, 0.0, 1.6, 100.0];
    let value = |plausible: f64| {
        prop_oneof![
            10 => (0.8..1.2f64).prop_map(move |f| plausible * f),
            1 => prop_oneof![
                -10.0..10.0f64,
                Just(0.0),
                Just(f64::NAN),
                Just(f64::INFINITY),
                Just(1e-12),
                Just(1e300)
            ],
        ]
    };
    let values: Vec<_> = base.iter().map(|b| value(*b)).collect();
    let parsed = run_counting(400, (values, -7.0..7.0f64), |(values, yaw)| {
        let text = plan_text(&values, yaw)
            .replace("NaN", ".nan")
            .replace("inf", ".inf");
        match parse(&text, "p.yaml", 20_001) {
            Ok(plan) => {
                prop_assert!(plan.validate().is_ok());
                // A plan the loader accepts transcribes without panicking.
                prop_assert!(dcm_planner::Planner::default().transcribe(&plan).is_ok());
                Ok(true)
            }
            Err(e) => {
                prop_assert!(e.to_string().starts_with("p.yaml"));
                prop_assert!(e.field.is_some(), "every value error names its field: {e}");
                Ok(false)
            }
        }
    });
    // The check on parsed plans must have run (before the plausible values, none parsed).
    assert!(parsed >= PARSED_ANY_NUMBERS, "{parsed} of 400 cases parsed");
}

proptest! {
    #![proptest_config(config(400))]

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
}

#[test]
fn plausible_plans_load_and_transcribe() {
    let strategy = (
        (
            0.2..1.2f64,
            0.01..0.3f64,
            1.0..20.0f64,
            0.05..0.4f64,
            0.03..0.2f64,
        ),
        (
            -0.3..0.3f64,
            -0.1..0.1f64,
            -3.2..3.2f64,
            0.5..3.0f64,
            0.5..3.0f64,
        ),
    );
    let parsed = run_counting(
        400,
        strategy,
        |(
            (com_height, sampling_time, gravity, length, width),
            (x, z, yaw, left_end, right_end),
        )| {
            let text = plan_text(
                &[
                    com_height,
                    sampling_time,
                    gravity,
                    length,
                    width,
                    x,
                    0.0,
                    left_end,
                    z,
                    right_end,
                    10.0,
                ],
                yaw,
            );
            match parse(&text, "p.yaml", 20_001) {
                Ok(plan) => {
                    let t = dcm_planner::Planner::default().transcribe(&plan);
                    prop_assert!(t.is_ok(), "{:?}", t.err());
                    Ok(true)
                }
                // Only the initial eCMP can be outside the first support here (feet at
                // different heights or turned): a clear validation error, never a panic.
                Err(e) => {
                    prop_assert!(e.field.is_some(), "{e}");
                    Ok(false)
                }
            }
        },
    );
    assert!(parsed >= PARSED_PLAUSIBLE, "{parsed} of 400 cases parsed");
}

/// Random plausible plans solve to a checked trajectory or fail with the solver's status:
/// never a panic, never an unchecked trajectory.
#[test]
fn plausible_plans_plan_or_fail_cleanly() {
    let strategy = (
        0.3..1.0f64,
        0.05..0.2f64,
        -0.15..0.15f64,
        -0.05..0.05f64,
        -0.5..0.5f64,
        0.8..2.0f64,
        0.8..2.0f64,
    );
    let solved = run_counting(
        24,
        strategy,
        |(com_height, sampling_time, x, z, yaw, left_end, right_end)| {
            let text = plan_text(
                &[
                    com_height,
                    sampling_time,
                    9.81,
                    0.2,
                    0.08,
                    x,
                    0.0,
                    left_end,
                    z,
                    right_end,
                    100.0,
                ],
                yaw,
            );
            let Ok(plan) = parse(&text, "p.yaml", 20_001) else {
                return Ok(false);
            };
            match dcm_planner::Planner::default().plan(&plan) {
                Ok(t) => {
                    prop_assert!(dcm_planner::verify::verify(&plan, &t).max() <= 1e-6);
                    Ok(true)
                }
                Err(dcm_planner::PlanError::NotSolved { status, .. }) => {
                    prop_assert!(!status.is_optimal());
                    Ok(false)
                }
                Err(other) => Err(TestCaseError::fail(other.to_string())),
            }
        },
    );
    assert!(
        solved >= SOLVED_PLAUSIBLE,
        "{solved} of 24 cases solved and were checked"
    );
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
