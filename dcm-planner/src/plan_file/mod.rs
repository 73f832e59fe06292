//! The footstep plan file (the README's YAML schema): YAML through serde into a [`Plan`],
//! with every error located at the file, field, line and column it concerns. Behind the
//! default feature `yaml`.

use crate::plan::{
    AdjustmentBox, Contact, Foot, InitialState, Integrator, Limits, Plan, ReferenceSample, Sole,
    StepAdjustment, SwingSettings, Weights,
};
use serde::Deserialize;
use serde_saphyr::{Location, Spanned};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

mod document;
pub use document::{Value, from_value, to_value};

/// A plan file that cannot be used, with where and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.render())]
#[non_exhaustive]
pub struct PlanFileError {
    /// The file.
    pub file: String,
    /// The field's path (`contacts.left[1].activation`), when known.
    pub field: Option<String>,
    /// 1-based line and column, when known.
    pub position: Option<(u64, u64)>,
    /// What is wrong.
    pub message: String,
}

impl PlanFileError {
    fn render(&self) -> String {
        let mut out = self.file.clone();
        if let Some((line, column)) = self.position {
            out.push_str(&format!(":{line}:{column}"));
        }
        out.push_str(": ");
        if let Some(field) = &self.field {
            out.push_str(&format!("field `{field}`: "));
        }
        out.push_str(&self.message);
        out
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanFile {
    com_height: Spanned<f64>,
    sampling_time: Spanned<f64>,
    #[serde(default)]
    gravity: Option<Spanned<f64>>,
    #[serde(default)]
    integrator: Option<Spanned<IntegratorName>>,
    #[serde(default)]
    foot: Option<Spanned<SoleFile>>,
    #[serde(default)]
    soles: Option<Spanned<BTreeMap<String, Spanned<SoleFile>>>>,
    #[serde(default)]
    support_margin: Option<Spanned<f64>>,
    contacts: Spanned<BTreeMap<String, Vec<Spanned<ContactFile>>>>,
    #[serde(default)]
    initial_state: Option<Spanned<InitialStateFile>>,
    #[serde(default)]
    weights: Option<Spanned<WeightsFile>>,
    #[serde(default)]
    dcm_reference: Option<Spanned<Vec<Spanned<ReferenceSampleFile>>>>,
    #[serde(default)]
    limits: Option<Spanned<LimitsFile>>,
    #[serde(default)]
    step_adjustment: Option<Spanned<StepAdjustmentFile>>,
    #[serde(default)]
    swing: Option<Spanned<SwingFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SwingFile {
    #[serde(default)]
    height: Option<Spanned<f64>>,
    #[serde(default)]
    apex: Option<Spanned<f64>>,
    #[serde(default)]
    landing_velocity: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StepAdjustmentFile {
    #[serde(default)]
    x: Option<Spanned<[f64; 2]>>,
    #[serde(default)]
    y: Option<Spanned<[f64; 2]>>,
    #[serde(default)]
    weight: Option<Spanned<f64>>,
    #[serde(default)]
    clearance: Option<Spanned<f64>>,
    #[serde(default)]
    max_speed: Option<Spanned<f64>>,
    #[serde(default)]
    timing: Option<Spanned<[f64; 2]>>,
    #[serde(default)]
    timing_weight: Option<Spanned<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct AdjustFile {
    x: Spanned<[f64; 2]>,
    y: Spanned<[f64; 2]>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReferenceSampleFile {
    t: Spanned<f64>,
    dcm: Spanned<Vec3>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LimitsFile {
    #[serde(default)]
    omega: Option<Spanned<[f64; 2]>>,
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum IntegratorName {
    Euler,
    Exact,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SoleFile {
    #[serde(default)]
    length: Option<Spanned<f64>>,
    #[serde(default)]
    width: Option<Spanned<f64>>,
    #[serde(default)]
    corners: Option<Spanned<Vec<[f64; 2]>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ContactFile {
    position: Spanned<Vec3>,
    #[serde(default)]
    yaw: Option<Spanned<f64>>,
    activation: Spanned<f64>,
    deactivation: Spanned<f64>,
    #[serde(default)]
    adjust: Option<Spanned<AdjustFile>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialStateFile {
    #[serde(default)]
    dcm: Option<Spanned<Vec3>>,
    #[serde(default)]
    dcm_velocity: Option<Spanned<Vec3>>,
    #[serde(default)]
    omega: Option<Spanned<f64>>,
}

/// Three numbers `[x, y, z]`; a list of another length is an error at the list itself.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(try_from = "Vec<f64>")]
struct Vec3([f64; 3]);

impl TryFrom<Vec<f64>> for Vec3 {
    type Error = String;
    fn try_from(v: Vec<f64>) -> Result<Self, String> {
        <[f64; 3]>::try_from(v.as_slice())
            .map(Vec3)
            .map_err(|_| format!("expected 3 numbers [x, y, z], got {}", v.len()))
    }
}

#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(untagged)]
enum WeightValue {
    Scalar(f64),
    Diagonal([f64; 3]),
}

impl WeightValue {
    fn diagonal(self) -> [f64; 3] {
        match self {
            Self::Scalar(w) => [w; 3],
            Self::Diagonal(d) => d,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WeightsFile {
    #[serde(default)]
    dcm_tracking: Option<Spanned<WeightValue>>,
    #[serde(default)]
    dcm_terminal: Option<Spanned<WeightValue>>,
    #[serde(default)]
    omega_dot: Option<Spanned<f64>>,
    #[serde(default)]
    dcm_rate: Option<Spanned<WeightValue>>,
    #[serde(default)]
    vrp_rate: Option<Spanned<WeightValue>>,
    #[serde(default)]
    omega_dot_rate: Option<Spanned<f64>>,
}

/// Where each field of the file stands, by its path.
#[derive(Debug, Default)]
struct Locations(HashMap<String, Location>);

impl Locations {
    fn take<T>(&mut self, path: &str, value: Spanned<T>) -> T {
        self.0.insert(path.to_string(), value.referenced);
        value.value
    }
    /// The location of `path` or of its nearest located parent.
    fn find(&self, path: &str) -> Option<(u64, u64)> {
        let mut p = path.to_string();
        loop {
            if let Some(loc) = self.0.get(&p) {
                return Some((loc.line(), loc.column()));
            }
            let cut = p.rfind(['.', '['])?;
            p.truncate(cut);
        }
    }
}

/// Reads and validates a plan file; `max_nodes` caps the horizon.
pub fn load(path: &Path, max_nodes: usize) -> Result<Plan, PlanFileError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| PlanFileError {
        file: file.clone(),
        field: None,
        position: None,
        message: format!("cannot read the plan: {e}"),
    })?;
    let text = utf8(bytes, &file)?;
    parse(&text, &file, max_nodes)
}

/// The plan's bytes as text, or an error at the first byte that is not UTF-8 (its offset,
/// line and column).
pub fn utf8(bytes: Vec<u8>, file: &str) -> Result<String, PlanFileError> {
    String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let before = &e.as_bytes()[..offset];
        let line = before.iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        let line_start = before
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        // Columns count characters, as the YAML positions do.
        let column = String::from_utf8_lossy(&before[line_start..])
            .chars()
            .count() as u64
            + 1;
        PlanFileError {
            file: file.to_string(),
            field: None,
            position: Some((line, column)),
            message: format!(
                "the plan is not UTF-8 text: byte {offset} (0x{:02x}) is not valid UTF-8",
                e.as_bytes()[offset]
            ),
        }
    })
}

/// Parses and validates plan text; `file` names it in errors.
pub fn parse(text: &str, file: &str, max_nodes: usize) -> Result<Plan, PlanFileError> {
    // serde_path_to_error tracks the path of the value being deserialised, so that an error
    // names its field; serde-saphyr's own error carries the line and column.
    let mut path = String::new();
    let raw: PlanFile = serde_saphyr::with_deserializer_from_str(text, |de| {
        serde_path_to_error::deserialize(de).map_err(|e| {
            path = e.path().to_string();
            e.into_inner()
        })
    })
    .map_err(|e| syntax_error(file, &path, &e))?;
    let mut at = Locations::default();
    let plan = convert(raw, &mut at).map_err(|(field, message)| PlanFileError {
        file: file.to_string(),
        position: at.find(&field),
        field: Some(field),
        message,
    })?;
    plan.validate_with_max_nodes(max_nodes)
        .map_err(|e| PlanFileError {
            file: file.to_string(),
            position: at.find(&e.field).or_else(|| at.find("contacts")),
            field: Some(e.field),
            message: e.message,
        })?;
    Ok(plan)
}

/// `path` is serde_path_to_error's path of the failing value (`.` for the root), with a
/// `.value` segment for every `Spanned` wrapper on the way.
fn syntax_error(file: &str, path: &str, e: &serde_saphyr::Error) -> PlanFileError {
    let position = e.location().map(|l| (l.line(), l.column()));
    // The crate's message may carry its own location and a snippet: keep its first line,
    // without the location we print ourselves.
    let text = e.to_string();
    let mut message = text
        .lines()
        .next()
        .unwrap_or("invalid YAML")
        .trim()
        .to_string();
    if let Some(rest) = message.strip_prefix("error: ") {
        message = rest.to_string();
    }
    if message.starts_with("line ")
        && let Some((_, rest)) = message.split_once(": ")
    {
        message = rest.to_string();
    }
    if message.contains("untagged enum WeightValue") {
        message = "expected a weight: a number or a list of 3 numbers [x, y, z]".into();
    }
    // serde's "unknown variant `3.0`, expected `euler` or `exact`": what is accepted first,
    // then what was found (a whole number as it was written, without the tree's `.0`).
    if let Some(rest) = message.strip_prefix("unknown variant `")
        && let Some((found, expected)) = rest.split_once("`, expected ")
    {
        let found = match found.parse::<f64>() {
            Ok(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{x:.0}"),
            _ => found.to_string(),
        };
        message = format!("expected {expected}, got `{found}`");
    }
    // The parser's own words for what it expected, in the plan's terms.
    if message.starts_with("invalid floating point") || message == "expected string scalar" {
        message = "expected a number".into();
    } else if message.starts_with("budget breached") {
        message = "the YAML document is too large or too deeply nested to be a footstep plan (a safety limit of the reader)".into();
    } else if message.contains("from_str_multiple") || message.contains("multiple documents") {
        message =
            "the file holds more than one YAML document (`---`): a plan is one document".into();
    }
    // A `Spanned` list's items come as `value[0]`: the index belongs to the list's name.
    let path = path.replace(".value[", "[");
    let mut field: String = path
        .split('.')
        .filter(|segment| !segment.is_empty() && *segment != "value" && *segment != "?")
        .collect::<Vec<_>>()
        .join(".");
    // The parser's own words name its settings; say what is wrong in the file instead.
    if let Some(rest) = message.strip_prefix("duplicate mapping key: ") {
        let key = rest.split(',').next().unwrap_or(rest).trim().to_string();
        let within = if field.is_empty() {
            "the plan".to_string()
        } else {
            format!("`{field}`")
        };
        message = format!("the key `{key}` appears twice in {within}; each key may appear once");
        field = if field.is_empty() {
            key
        } else {
            format!("{field}.{key}")
        };
    } else if message.starts_with("expected mapping") {
        message = if field == "contacts" {
            "`contacts` maps foot names to lists of contacts (`left:` and `right:`, each a list of `- {position: ..., activation: ..., deactivation: ...}`), not a list".into()
        } else {
            "expected a mapping (`key: value` entries)".into()
        };
    }
    // A missing field is reported at the mapping that lacks it.
    if message.starts_with("missing field")
        && let Some(name) = message.split('`').nth(1)
    {
        field = if field.is_empty() {
            name.to_string()
        } else {
            format!("{field}.{name}")
        };
    }
    PlanFileError {
        file: file.to_string(),
        field: (!field.is_empty()).then_some(field),
        position,
        message,
    }
}

/// A sole from its `length`/`width` or `corners`, at the path `field`.
fn sole(sole_file: SoleFile, field: &str, at: &mut Locations) -> Result<Sole, (String, String)> {
    match (sole_file.length, sole_file.width, sole_file.corners) {
        (Some(l), Some(w), None) => {
            let (l, w) = (
                at.take(&format!("{field}.length"), l),
                at.take(&format!("{field}.width"), w),
            );
            for (name, v) in [("length", l), ("width", w)] {
                if !(v.is_finite() && v > 0.0) {
                    return Err((
                        format!("{field}.{name}"),
                        format!("must be a finite number > 0, got {v}"),
                    ));
                }
            }
            Ok(Sole::rectangle(l, w))
        }
        (None, None, Some(c)) => Ok(Sole {
            corners: at.take(&format!("{field}.corners"), c),
        }),
        (length, width, corners) => {
            let how =
                "give either `length` and `width` (a rectangle) or `corners` (a convex polygon)";
            let message = match (length.is_some(), width.is_some(), corners.is_some()) {
                (_, _, true) => format!("{how}, not both"),
                (true, false, false) => format!("`length` without `width`: {how}"),
                (false, true, false) => format!("`width` without `length`: {how}"),
                _ => format!("the sole has no shape: {how}"),
            };
            Err((field.to_string(), message))
        }
    }
}

fn convert(raw: PlanFile, at: &mut Locations) -> Result<Plan, (String, String)> {
    let (default_sole, own_soles) = soles(raw.foot, raw.soles, at)?;
    let feet = feet(raw.contacts, own_soles, default_sole.is_some(), at)?;
    // The plan's sole serves the feet without their own; with none, any foot's sole stands
    // in (it is never used).
    let sole = match default_sole {
        Some(s) => s,
        None => feet
            .iter()
            .find_map(|f| f.sole.clone())
            .unwrap_or_else(|| Sole::rectangle(0.2, 0.1)),
    };
    let mut plan = Plan::new(
        at.take("com_height", raw.com_height),
        at.take("sampling_time", raw.sampling_time),
        sole,
        feet,
    );
    if let Some(g) = raw.gravity {
        plan.gravity = at.take("gravity", g);
    }
    if let Some(m) = raw.support_margin {
        plan.support_margin = at.take("support_margin", m);
    }
    if let Some(i) = raw.integrator {
        plan.integrator = match at.take("integrator", i) {
            IntegratorName::Euler => Integrator::Euler,
            IntegratorName::Exact => Integrator::Exact,
        };
    }
    if let Some(s) = raw.initial_state {
        let s = at.take("initial_state", s);
        plan.initial_state = InitialState {
            dcm: s.dcm.map(|v| at.take("initial_state.dcm", v).0),
            dcm_velocity: s
                .dcm_velocity
                .map(|v| at.take("initial_state.dcm_velocity", v).0),
            omega: s.omega.map(|v| at.take("initial_state.omega", v)),
        };
    }
    if let Some(list) = raw.dcm_reference {
        plan.dcm_reference = Some(dcm_reference(list, at));
    }
    if let Some(limits) = raw.limits {
        let limits = at.take("limits", limits);
        plan.limits = Limits {
            omega: limits.omega.map(|o| at.take("limits.omega", o)),
        };
    }
    if let Some(s) = raw.step_adjustment {
        let s = at.take("step_adjustment", s);
        // Every field may be left out: a plan that wants only step timing writes `timing`.
        let d = StepAdjustment::default();
        let mut field = |name: &'static str, v: Option<Spanned<f64>>, default: f64| {
            v.map_or(default, |v| at.take(name, v))
        };
        let weight = field("step_adjustment.weight", s.weight, d.weight);
        let clearance = field("step_adjustment.clearance", s.clearance, d.clearance);
        let max_speed = field("step_adjustment.max_speed", s.max_speed, d.max_speed);
        let timing_weight = field(
            "step_adjustment.timing_weight",
            s.timing_weight,
            d.timing_weight,
        );
        let mut pair = |name: &'static str, v: Option<Spanned<[f64; 2]>>, default: [f64; 2]| {
            v.map_or(default, |v| at.take(name, v))
        };
        plan.step_adjustment = Some(StepAdjustment {
            bounds: AdjustmentBox {
                x: pair("step_adjustment.x", s.x, d.bounds.x),
                y: pair("step_adjustment.y", s.y, d.bounds.y),
            },
            weight,
            clearance,
            max_speed,
            timing: pair("step_adjustment.timing", s.timing, d.timing),
            timing_weight,
        });
    }
    if let Some(w) = raw.weights {
        plan.weights = weights(w, at);
    }
    if let Some(s) = raw.swing {
        let s = at.take("swing", s);
        let d = SwingSettings::default();
        plan.swing = SwingSettings {
            height: s.height.map_or(d.height, |v| at.take("swing.height", v)),
            apex: s.apex.map_or(d.apex, |v| at.take("swing.apex", v)),
            landing_velocity: s
                .landing_velocity
                .map_or(d.landing_velocity, |v| at.take("swing.landing_velocity", v)),
        };
    }
    Ok(plan)
}

/// The plan's sole (`foot`), if given, and the feet's own (`soles`), by foot name.
#[allow(clippy::type_complexity)]
fn soles(
    foot: Option<Spanned<SoleFile>>,
    soles: Option<Spanned<BTreeMap<String, Spanned<SoleFile>>>>,
    at: &mut Locations,
) -> Result<(Option<Sole>, BTreeMap<String, Sole>), (String, String)> {
    let default_sole = match foot {
        Some(f) => {
            let f = at.take("foot", f);
            Some(sole(f, "foot", at)?)
        }
        None => None,
    };
    let mut own_soles: BTreeMap<String, Sole> = BTreeMap::new();
    if let Some(given) = soles {
        for (name, s) in at.take("soles", given) {
            let field = format!("soles.{name}");
            let s = at.take(&field, s);
            own_soles.insert(name, sole(s, &field, at)?);
        }
    }
    Ok((default_sole, own_soles))
}

/// The feet with contacts, in name order, each with its own sole if it has one; every foot
/// needs one when the plan gives none, and every own sole a foot.
fn feet(
    contacts: Spanned<BTreeMap<String, Vec<Spanned<ContactFile>>>>,
    mut own_soles: BTreeMap<String, Sole>,
    has_default_sole: bool,
    at: &mut Locations,
) -> Result<Vec<Foot>, (String, String)> {
    let contacts = at.take("contacts", contacts);
    for name in own_soles.keys() {
        if !contacts.contains_key(name) {
            return Err((
                format!("soles.{name}"),
                format!("there is no foot `{name}` in `contacts`"),
            ));
        }
    }
    let mut feet = Vec::new();
    for (name, list) in contacts {
        let mut out = Vec::new();
        for (i, c) in list.into_iter().enumerate() {
            let p = format!("contacts.{name}[{i}]");
            let c = at.take(&p, c);
            out.push(Contact {
                position: at.take(&format!("{p}.position"), c.position).0,
                yaw: c.yaw.map_or(0.0, |y| at.take(&format!("{p}.yaw"), y)),
                activation: at.take(&format!("{p}.activation"), c.activation),
                deactivation: at.take(&format!("{p}.deactivation"), c.deactivation),
                adjust: c.adjust.map(|a| {
                    let a = at.take(&format!("{p}.adjust"), a);
                    AdjustmentBox {
                        x: at.take(&format!("{p}.adjust.x"), a.x),
                        y: at.take(&format!("{p}.adjust.y"), a.y),
                    }
                }),
            });
        }
        if !out.is_empty() {
            let sole = own_soles.remove(&name);
            if sole.is_none() && !has_default_sole {
                return Err((
                    "foot".into(),
                    format!(
                        "missing: give `foot` (the sole of every foot), or a sole for every foot in `soles` (`{name}` has none)"
                    ),
                ));
            }
            feet.push(Foot {
                name,
                contacts: out,
                sole,
            });
        }
    }
    Ok(feet)
}

/// The DCM reference's samples.
fn dcm_reference(
    list: Spanned<Vec<Spanned<ReferenceSampleFile>>>,
    at: &mut Locations,
) -> Vec<ReferenceSample> {
    let list = at.take("dcm_reference", list);
    let mut samples = Vec::with_capacity(list.len());
    for (i, sample) in list.into_iter().enumerate() {
        let p = format!("dcm_reference[{i}]");
        let sample = at.take(&p, sample);
        samples.push(ReferenceSample {
            t: at.take(&format!("{p}.t"), sample.t),
            dcm: at.take(&format!("{p}.dcm"), sample.dcm).0,
        });
    }
    samples
}

/// The weights, each the default where not given.
fn weights(w: Spanned<WeightsFile>, at: &mut Locations) -> Weights {
    let w = at.take("weights", w);
    let d = Weights::default();
    let mut diag = |name: &str, v: Option<Spanned<WeightValue>>, default: [f64; 3]| {
        v.map_or(default, |v| {
            at.take(&format!("weights.{name}"), v).diagonal()
        })
    };
    let dcm_tracking = diag("dcm_tracking", w.dcm_tracking, d.dcm_tracking);
    let dcm_terminal = diag("dcm_terminal", w.dcm_terminal, d.dcm_terminal);
    let dcm_rate = diag("dcm_rate", w.dcm_rate, d.dcm_rate);
    let vrp_rate = diag("vrp_rate", w.vrp_rate, d.vrp_rate);
    Weights {
        dcm_tracking,
        dcm_terminal,
        omega_dot: w
            .omega_dot
            .map_or(d.omega_dot, |v| at.take("weights.omega_dot", v)),
        dcm_rate,
        vrp_rate,
        omega_dot_rate: w
            .omega_dot_rate
            .map_or(d.omega_dot_rate, |v| at.take("weights.omega_dot_rate", v)),
    }
}
