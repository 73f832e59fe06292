//! The plan file's schema as a tree of plain values, both ways: a [`Plan`] as the tree the
//! YAML file would hold, and a tree (from Python dicts, JSON, …) read with the file's own
//! validation and messages.

use super::{PlanFileError, parse};
use crate::plan::{AdjustmentBox, Integrator, Plan, Sole, SwingSettings};
use std::fmt::Write;

/// A value of the plan file's schema, as a YAML document holds it.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `null`.
    Null,
    /// `true` or `false` (the schema has none; the reader says what it expected instead).
    Bool(bool),
    /// A number (NaN and the infinities included).
    Number(f64),
    /// A string.
    Text(String),
    /// A list.
    List(Vec<Value>),
    /// A mapping, in order.
    Map(Vec<(String, Value)>),
}

impl Value {
    /// The value as YAML text: one line of flow style, numbers written to round-trip
    /// exactly.
    pub fn to_yaml(&self) -> String {
        let mut out = String::new();
        self.write(&mut out);
        out
    }

    /// The value as YAML text in block style, an entry a line, where a mapping or list is
    /// the whole document or would not fit in `width` characters on its line: plan files
    /// for people to read (a contact a line). Numbers round-trip exactly, as in
    /// [`Value::to_yaml`].
    pub fn to_yaml_block(&self, width: usize) -> String {
        let mut out = String::new();
        match self {
            Value::Map(_) | Value::List(_) => self.write_block(0, width, &mut out),
            _ => {
                self.write_flow(true, &mut out);
                out.push('\n');
            }
        }
        out
    }

    fn flow(&self) -> String {
        let mut out = String::new();
        self.write_flow(true, &mut out);
        out
    }

    /// Block style at `indent`, each entry ending its line.
    fn write_block(&self, indent: usize, width: usize, out: &mut String) {
        let pad = " ".repeat(indent);
        let entry = |lead: String, value: &Value, out: &mut String| {
            let flow = value.flow();
            let nested = matches!(value, Value::Map(e) if !e.is_empty())
                || matches!(value, Value::List(l) if !l.is_empty());
            if nested && lead.chars().count() + 1 + flow.chars().count() > width {
                out.push_str(lead.trim_end());
                out.push('\n');
                value.write_block(indent + 2, width, out);
            } else {
                out.push_str(&lead);
                out.push_str(&flow);
                out.push('\n');
            }
        };
        match self {
            Value::Map(entries) => {
                for (key, value) in entries {
                    let mut lead = pad.clone();
                    write_key(key, true, &mut lead);
                    lead.push_str(": ");
                    entry(lead, value, out);
                }
            }
            Value::List(items) => {
                for item in items {
                    entry(format!("{pad}- "), item, out);
                }
            }
            other => {
                out.push_str(&pad);
                other.write_flow(true, out);
                out.push('\n');
            }
        }
    }

    fn write(&self, out: &mut String) {
        self.write_flow(false, out)
    }

    /// Flow style; `plain_keys`: keys that read as themselves unquoted are left so.
    fn write_flow(&self, plain_keys: bool, out: &mut String) {
        match self {
            Value::Null => out.push_str("null"),
            Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
            Value::Number(v) if v.is_nan() => out.push_str(".nan"),
            Value::Number(v) if v.is_infinite() => {
                out.push_str(if *v > 0.0 { ".inf" } else { "-.inf" })
            }
            // `{:?}` is the shortest text that reads back to the same f64.
            Value::Number(v) => write!(out, "{v:?}").expect("writing to a String"),
            Value::Text(s) => quoted(s, out),
            Value::List(items) => {
                out.push('[');
                for (i, item) in items.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    item.write_flow(plain_keys, out);
                }
                out.push(']');
            }
            Value::Map(entries) => {
                out.push('{');
                for (i, (key, value)) in entries.iter().enumerate() {
                    if i > 0 {
                        out.push_str(", ");
                    }
                    write_key(key, plain_keys, out);
                    out.push_str(": ");
                    value.write_flow(plain_keys, out);
                }
                out.push('}');
            }
        }
    }
}

/// A mapping's key: plain when `plain` allows and YAML reads it back as the same string
/// (a name of letters, digits and `_`, not a word YAML reads as a boolean or null).
fn write_key(key: &str, plain: bool, out: &mut String) {
    let reads_back = key.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !matches!(
            key.to_ascii_lowercase().as_str(),
            "true" | "false" | "null" | "yes" | "no" | "on" | "off" | "y" | "n"
        );
    if plain && reads_back {
        out.push_str(key);
    } else {
        quoted(key, out);
    }
}

/// `s` as a YAML double-quoted scalar.
fn quoted(s: &str, out: &mut String) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => write!(out, "\\U{:08x}", c as u32).expect("writing to a String"),
            c => out.push(c),
        }
    }
    out.push('"');
}

/// Reads a plan from `value` (the YAML schema as a tree), validated as a file is, with the
/// file's messages; `name` stands for the file in them. Errors name the field, not a line:
/// the tree has none.
pub fn from_value(value: &Value, name: &str, max_nodes: usize) -> Result<Plan, PlanFileError> {
    if !matches!(value, Value::Map(_)) {
        return Err(PlanFileError {
            file: name.to_string(),
            field: None,
            position: None,
            message:
                "a plan is a mapping of its fields (`com_height`, `sampling_time`, `contacts`, …)"
                    .into(),
        });
    }
    parse(&value.to_yaml(), name, max_nodes).map_err(|e| PlanFileError {
        position: None,
        ..e
    })
}

fn number(v: f64) -> Value {
    Value::Number(v)
}

fn numbers(v: &[f64]) -> Value {
    Value::List(v.iter().copied().map(number).collect())
}

fn map(entries: Vec<(&str, Value)>) -> Value {
    Value::Map(
        entries
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
    )
}

fn sole(s: &Sole) -> Value {
    map(vec![(
        "corners",
        Value::List(s.corners.iter().map(|c| numbers(c)).collect()),
    )])
}

/// `plan` as the tree of its YAML file: every field written out, so that reading it back
/// ([`from_value`], or [`parse`] of [`Value::to_yaml`]) gives the same plan.
pub fn to_value(plan: &Plan) -> Value {
    let mut entries = vec![
        ("com_height", number(plan.com_height)),
        ("sampling_time", number(plan.sampling_time)),
        ("gravity", number(plan.gravity)),
        (
            "integrator",
            Value::Text(
                match plan.integrator {
                    Integrator::Euler => "euler",
                    Integrator::Exact => "exact",
                }
                .into(),
            ),
        ),
        ("foot", sole(&plan.sole)),
        ("support_margin", number(plan.support_margin)),
    ];
    let own: Vec<(String, Value)> = plan
        .feet
        .iter()
        .filter_map(|f| f.sole.as_ref().map(|s| (f.name.clone(), sole(s))))
        .collect();
    if !own.is_empty() {
        entries.push(("soles", Value::Map(own)));
    }
    let contacts = plan
        .feet
        .iter()
        .map(|f| {
            let list = f.contacts.iter().map(|c| {
                let mut entries = vec![
                    ("position", numbers(&c.position)),
                    ("yaw", number(c.yaw)),
                    ("activation", number(c.activation)),
                    ("deactivation", number(c.deactivation)),
                ];
                if let Some(b) = c.adjust {
                    entries.push(("adjust", adjustment_box(&b, vec![])));
                }
                map(entries)
            });
            (f.name.clone(), Value::List(list.collect()))
        })
        .collect();
    entries.push(("contacts", Value::Map(contacts)));
    let s = &plan.initial_state;
    let initial: Vec<(&str, Value)> = [
        s.dcm.map(|v| ("dcm", numbers(&v))),
        s.dcm_velocity.map(|v| ("dcm_velocity", numbers(&v))),
        s.omega.map(|v| ("omega", number(v))),
    ]
    .into_iter()
    .flatten()
    .collect();
    if !initial.is_empty() {
        entries.push(("initial_state", map(initial)));
    }
    let w = &plan.weights;
    entries.push((
        "weights",
        map(vec![
            ("dcm_tracking", numbers(&w.dcm_tracking)),
            ("dcm_terminal", numbers(&w.dcm_terminal)),
            ("omega_dot", number(w.omega_dot)),
            ("dcm_rate", numbers(&w.dcm_rate)),
            ("vrp_rate", numbers(&w.vrp_rate)),
            ("omega_dot_rate", number(w.omega_dot_rate)),
        ]),
    ));
    if let Some(samples) = &plan.dcm_reference {
        let list = samples
            .iter()
            .map(|r| map(vec![("t", number(r.t)), ("dcm", numbers(&r.dcm))]));
        entries.push(("dcm_reference", Value::List(list.collect())));
    }
    if let Some(omega) = plan.limits.omega {
        entries.push(("limits", map(vec![("omega", numbers(&omega))])));
    }
    if let Some(s) = plan.step_adjustment {
        entries.push((
            "step_adjustment",
            adjustment_box(
                &s.bounds,
                vec![
                    ("weight", number(s.weight)),
                    ("clearance", number(s.clearance)),
                    ("max_speed", number(s.max_speed)),
                    ("timing", numbers(&s.timing)),
                    ("timing_weight", number(s.timing_weight)),
                ],
            ),
        ));
    }
    if plan.swing != SwingSettings::default() {
        let s = &plan.swing;
        entries.push((
            "swing",
            map(vec![
                ("height", number(s.height)),
                ("apex", number(s.apex)),
                ("landing_velocity", number(s.landing_velocity)),
            ]),
        ));
    }
    map(entries)
}

fn adjustment_box(b: &AdjustmentBox, more: Vec<(&str, Value)>) -> Value {
    let mut entries = vec![("x", numbers(&b.x)), ("y", numbers(&b.y))];
    entries.extend(more);
    map(entries)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::DEFAULT_MAX_NODES;

    fn bundled() -> Vec<(String, Plan)> {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/plans");
        let mut plans: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
            .map(|p| {
                let plan = super::super::load(&p, DEFAULT_MAX_NODES).unwrap();
                (p.display().to_string(), plan)
            })
            .collect();
        plans.sort_by(|a, b| a.0.cmp(&b.0));
        assert!(plans.len() >= 7);
        plans
    }

    #[test]
    fn every_bundled_plan_reads_back_from_its_tree_unchanged() {
        for (name, plan) in bundled() {
            let value = to_value(&plan);
            let back = from_value(&value, "<tree>", DEFAULT_MAX_NODES).unwrap();
            assert_eq!(back, plan, "{name}");
        }
    }

    #[test]
    fn numbers_and_names_survive_the_text_exactly() {
        let mut plan = bundled().remove(0).1;
        plan.com_height = 0.1 + 0.2; // 0.30000000000000004
        plan.weights.omega_dot = 1e-300;
        plan.feet[0].name = "a \"quoted\" \\ foot\twith\u{7f} controls, ünïcode".into();
        let back = from_value(&to_value(&plan), "<tree>", DEFAULT_MAX_NODES).unwrap();
        assert_eq!(back, plan);
    }

    #[test]
    fn step_timing_reads_back_and_defaults_to_off() {
        let mut plan = bundled().remove(0).1;
        plan.step_adjustment = Some(crate::plan::StepAdjustment {
            timing: [-0.2, 0.1],
            timing_weight: 3.5,
            ..Default::default()
        });
        let text = to_value(&plan).to_yaml_block(100);
        assert!(text.contains("timing"), "{text}");
        assert_eq!(parse(&text, "<block>", DEFAULT_MAX_NODES).unwrap(), plan);
        let short = text
            .lines()
            .filter(|l| !l.contains("timing"))
            .collect::<Vec<_>>()
            .join("\n");
        let read = parse(&short, "<block>", DEFAULT_MAX_NODES).unwrap();
        let s = read.step_adjustment.unwrap();
        assert_eq!((s.timing, s.timing_weight), ([0.0, 0.0], 1.0));
        assert!(!s.moves_timing());
    }

    #[test]
    fn every_bundled_plan_reads_back_from_its_block_text_unchanged() {
        for (name, plan) in bundled() {
            let text = to_value(&plan).to_yaml_block(100);
            let back = parse(&text, "<block>", DEFAULT_MAX_NODES).unwrap();
            assert_eq!(back, plan, "{name}");
            assert!(text.lines().count() > 10, "{name}: {text}");
        }
        let mut plan = bundled().remove(0).1;
        plan.feet[0].name = "yes".into();
        plan.feet[1].name = "a \"quoted\": foot".into();
        // A plan file's feet are read in the order of their names.
        plan.feet.sort_by(|a, b| a.name.cmp(&b.name));
        let text = to_value(&plan).to_yaml_block(100);
        assert_eq!(
            parse(&text, "<block>", DEFAULT_MAX_NODES).unwrap(),
            plan,
            "{text}"
        );
    }

    #[test]
    fn a_wrong_integrator_is_named_with_the_accepted_names() {
        let plan = bundled().remove(0).1;
        let Value::Map(mut entries) = to_value(&plan) else {
            unreachable!()
        };
        entries.retain(|(k, _)| k != "integrator");
        entries.push(("integrator".into(), Value::Null));
        for (bad, shown) in [
            (Value::Number(3.0), "3"),
            (Value::Number(0.5), "0.5"),
            (Value::Text("rk4".into()), "rk4"),
            (Value::Bool(true), "true"),
        ] {
            entries.last_mut().unwrap().1 = bad.clone();
            let e =
                from_value(&Value::Map(entries.clone()), "<dict>", DEFAULT_MAX_NODES).unwrap_err();
            assert_eq!(e.field.as_deref(), Some("integrator"), "{bad:?}: {e}");
            assert_eq!(
                e.message,
                format!("expected `euler` or `exact`, got `{shown}`"),
                "{bad:?}"
            );
        }
        let mut text: String = to_value(&plan)
            .to_yaml_block(100)
            .lines()
            .filter(|l| !l.starts_with("integrator:"))
            .map(|l| format!("{l}\n"))
            .collect();
        text.push_str("integrator: 3\n");
        let e = parse(&text, "<file>", DEFAULT_MAX_NODES).unwrap_err();
        assert_eq!(e.field.as_deref(), Some("integrator"), "{e}");
        assert_eq!(e.message, "expected `euler` or `exact`, got `3`", "{e}");
    }

    #[test]
    fn a_wrong_tree_gets_the_file_messages_without_a_line() {
        let plan = bundled().remove(0).1;
        let Value::Map(mut entries) = to_value(&plan) else {
            unreachable!()
        };
        let at = entries.iter().position(|(k, _)| k == "com_height").unwrap();
        for (bad, words) in [
            (Value::Bool(true), "expected a number"),
            (Value::Text("high".into()), "expected a number"),
            (Value::Number(f64::NAN), "finite"),
            (Value::Number(-1.0), "> 0"),
        ] {
            entries[at].1 = bad.clone();
            let e =
                from_value(&Value::Map(entries.clone()), "<dict>", DEFAULT_MAX_NODES).unwrap_err();
            assert_eq!(e.field.as_deref(), Some("com_height"), "{bad:?}: {e}");
            assert_eq!(e.position, None);
            assert!(
                e.to_string().starts_with("<dict>: field `com_height`: "),
                "{e}"
            );
            assert!(e.message.contains(words), "{bad:?}: {e}");
        }
        let e = from_value(&Value::List(vec![]), "<dict>", DEFAULT_MAX_NODES).unwrap_err();
        assert!(e.message.contains("mapping"), "{e}");
        let e = from_value(
            &Value::Map(vec![("com_height".into(), Value::Number(0.5))]),
            "<dict>",
            DEFAULT_MAX_NODES,
        )
        .unwrap_err();
        assert!(e.message.contains("missing field"), "{e}");
    }
}
