//! The plan loader never panics, whatever the text: valid plans with random values, and
//! plans broken by deletions, insertions and truncation.

use dcm_plan::plan_file::parse;
use proptest::prelude::*;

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
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn valid_shaped_plans_with_any_numbers(values in prop::collection::vec(prop_oneof![-10.0..10.0f64, Just(0.0), Just(f64::NAN), Just(f64::INFINITY), Just(1e-12), Just(1e300)], 11), yaw in -7.0..7.0f64) {
        let text = plan_text(&values, yaw).replace("NaN", ".nan").replace("inf", ".inf");
        match parse(&text, "p.yaml", 20_001) {
            Ok(plan) => prop_assert!(plan.validate().is_ok()),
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
}
