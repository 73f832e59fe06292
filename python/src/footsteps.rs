//! `footsteps(...)`: the library's footstep generator (what `dcm-plan steps` writes) as a
//! `Plan`, its refusals as `ValueError`s naming the argument.

use crate::errors;
use crate::plan::Plan;
use planner::footsteps::{self as generator, FootstepSettings, Stairs};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyString;

/// `to`: `(x, y)` or `(x, y, yaw)` (m, m, rad).
fn target(obj: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    let expected = "expected (x, y) or (x, y, yaw): m, m, rad";
    if obj.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!("to: {expected}, got a str")));
    }
    let v: Vec<f64> = obj
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("to: {expected}")))?;
    match v[..] {
        [x, y] => Ok([x, y, 0.0]),
        [x, y, yaw] => Ok([x, y, yaw]),
        _ => Err(errors::bad_argument(
            "to",
            format!("{expected}, got {} numbers", v.len()),
        )),
    }
}

/// `stairs`: `(steps, rise, tread)` (a count, m, m), or the command's text `"N:RISE:TREAD"`.
fn stairs(obj: &Bound<'_, PyAny>) -> PyResult<Stairs> {
    let expected = "expected (steps, rise, tread): a count, m (negative: down), m";
    let (steps, rise, tread): (Bound<'_, PyAny>, f64, f64) =
        if let Ok(text) = obj.cast::<PyString>() {
            let text = text.to_cow()?;
            let parts: Vec<&str> = text.split(':').map(str::trim).collect();
            let bad = || {
                errors::bad_argument(
                    "stairs",
                    format!("expected \"N:RISE:TREAD\" (a count, then m, m), got {text:?}"),
                )
            };
            let [n, rise, tread] = parts[..] else {
                return Err(bad());
            };
            let n: usize = n.parse().map_err(|_| bad())?;
            let rise: f64 = rise.parse().map_err(|_| bad())?;
            let tread: f64 = tread.parse().map_err(|_| bad())?;
            return Ok(Stairs {
                steps: n,
                rise,
                tread,
            });
        } else {
            // Any sequence of three: a tuple or a list.
            let items: Vec<Bound<'_, PyAny>> = obj
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("stairs: {expected}")))?;
            let [n, rise, tread] = &items[..] else {
                return Err(errors::bad_argument(
                    "stairs",
                    format!("{expected}, got {} numbers", items.len()),
                ));
            };
            let number = |v: &Bound<'_, PyAny>| {
                v.extract::<f64>()
                    .map_err(|_| PyTypeError::new_err(format!("stairs: {expected}")))
            };
            (n.clone(), number(rise)?, number(tread)?)
        };
    let steps: i64 = steps.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "stairs: {expected}; the count must be a whole number"
        ))
    })?;
    let steps = usize::try_from(steps).map_err(|_| {
        errors::bad_argument("stairs", format!("from 1 to 1000 steps, got {steps}"))
    })?;
    Ok(Stairs { steps, rise, tread })
}

/// What messages call a generated plan: the call that made it, with the arguments that are
/// not the defaults.
fn call_text(s: &FootstepSettings) -> String {
    let d = FootstepSettings::default();
    let mut args = Vec::new();
    if let Some([x, y, yaw]) = s.to {
        args.push(format!("to=({x}, {y}, {yaw})"));
    }
    if let Some(st) = s.stairs {
        args.push(format!("stairs=({}, {}, {})", st.steps, st.rise, st.tread));
    }
    for (name, v, default) in [
        ("step_length", s.step_length, d.step_length),
        ("width", s.width, d.width),
        ("step_time", s.step_time, d.step_time),
        ("double_support", s.double_support, d.double_support),
        ("max_turn", s.max_turn, d.max_turn),
    ] {
        if v != default {
            args.push(format!("{name}={v}"));
        }
    }
    if s.foot != d.foot {
        args.push(format!("foot=({}, {})", s.foot[0], s.foot[1]));
    }
    for (name, v, default) in [
        ("com_height", s.com_height, d.com_height),
        ("sampling_time", s.sampling_time, d.sampling_time),
    ] {
        if v != default {
            args.push(format!("{name}={v}"));
        }
    }
    format!("footsteps({})", args.join(", "))
}

/// The footstep plan of a walking command: from the origin (feet side by side, `width`
/// apart, facing +x) to the pose `to` = `(x, y)` or `(x, y, yaw)` (m, m, rad; default 1 m
/// straight ahead, or with `stairs` just past the last riser), turning on the spot, walking
/// straight and turning on the spot, alternating feet, with steps of at most `step_length`
/// (m) and `max_turn` (rad). `stairs=(steps, rise, tread)` (or `"N:RISE:TREAD"`) puts stairs
/// on the straight part (a negative rise goes down), each contact with a step-adjustment box
/// that keeps its sole on its tread. The same plan as `dcm-plan steps`; a setting that makes
/// no walk raises `ValueError` naming it.
#[pyfunction]
#[pyo3(signature = (
    *, to=None, stairs=None, step_length=0.2, width=0.14, step_time=0.8, double_support=0.2,
    max_turn=0.3, foot=(0.16, 0.072), com_height=0.53, sampling_time=0.1
))]
#[allow(clippy::too_many_arguments)]
pub fn footsteps(
    to: Option<&Bound<'_, PyAny>>,
    stairs: Option<&Bound<'_, PyAny>>,
    step_length: f64,
    width: f64,
    step_time: f64,
    double_support: f64,
    max_turn: f64,
    foot: (f64, f64),
    com_height: f64,
    sampling_time: f64,
) -> PyResult<Plan> {
    let mut s = FootstepSettings::default();
    s.to = to.map(target).transpose()?;
    s.stairs = stairs.map(self::stairs).transpose()?;
    s.step_length = step_length;
    s.width = width;
    s.step_time = step_time;
    s.double_support = double_support;
    s.max_turn = max_turn;
    s.foot = [foot.0, foot.1];
    s.com_height = com_height;
    s.sampling_time = sampling_time;
    let plan = generator::footsteps(&s).map_err(|e| errors::bad_argument(&e.field, &e.message))?;
    Ok(Plan::new(plan, call_text(&s)))
}
