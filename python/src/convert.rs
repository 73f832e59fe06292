//! Plain conversions between Python objects and the library's values.

use numpy::{PyArray1, PyArrayMethods};
use planner::plan_file::Value;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{
    PyBool, PyDict, PyFloat, PyInt, PyList, PyMapping, PySequence, PyString, PyTuple,
};

/// Nesting deeper than this is no footstep plan (and a list that holds itself never ends).
const MAX_DEPTH: usize = 32;

/// A Python object (dicts, lists, tuples, numbers, strings, None; numpy arrays and scalars)
/// as a plan-file value; `path` names where it sits, for errors.
pub fn value(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<Value> {
    if depth > MAX_DEPTH {
        return Err(PyValueError::new_err(format!(
            "{path}: nested more than {MAX_DEPTH} levels deep: not a footstep plan"
        )));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::Text(s.to_cow()?.into_owned()));
    }
    if obj.is_instance_of::<PyInt>() {
        // Beyond f64's range an integer is infinite (and the plan's checks say so).
        return Ok(Value::Number(obj.extract::<f64>().unwrap_or_else(|_| {
            let negative = obj.lt(0).unwrap_or(false);
            if negative {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            }
        })));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(Value::Number(obj.extract::<f64>()?));
    }
    if let Ok(d) = obj.cast::<PyMapping>() {
        let mut entries = Vec::new();
        for item in d.items()?.iter() {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let Ok(key) = k.cast::<PyString>() else {
                return Err(PyTypeError::new_err(format!(
                    "{path}: the keys of a plan's mappings are strings, got {}",
                    type_name(&k)
                )));
            };
            let key = key.to_cow()?.into_owned();
            let inner = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            entries.push((key, value(&v, &inner, depth + 1)?));
        }
        return Ok(Value::Map(entries));
    }
    // numpy arrays and scalars become lists and floats.
    if obj.hasattr("tolist")? && obj.hasattr("dtype")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.hasattr("dtype")? {
            return value(&plain, path, depth + 1);
        }
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let seq = obj.cast::<PySequence>()?;
        let mut items = Vec::with_capacity(seq.len()?);
        for (i, item) in seq.try_iter()?.enumerate() {
            items.push(value(&item?, &format!("{path}[{i}]"), depth + 1)?);
        }
        return Ok(Value::List(items));
    }
    Err(PyTypeError::new_err(format!(
        "{}: a plan holds mappings, lists, numbers and strings, not {}",
        if path.is_empty() { "the plan" } else { path },
        type_name(obj)
    )))
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an object".into())
}

/// A plan-file value as plain Python objects.
pub fn python<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(x) => PyFloat::new(py, *x).into_any(),
        Value::Text(s) => PyString::new(py, s).into_any(),
        Value::List(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(python(py, item)?)?;
            }
            list.into_any()
        }
        Value::Map(entries) => {
            let dict = PyDict::new(py);
            for (k, item) in entries {
                dict.set_item(k, python(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A JSON value (a summary) as plain Python objects.
pub fn json<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => py.None().into_bound(py),
        J::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        J::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => u.into_pyobject(py)?.into_any(),
            (_, Some(i)) => i.into_pyobject(py)?.into_any(),
            _ => PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any(),
        },
        J::String(s) => PyString::new(py, s).into_any(),
        J::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json(py, item)?)?;
            }
            list.into_any()
        }
        J::Object(entries) => {
            let dict = PyDict::new(py);
            for (k, item) in entries {
                dict.set_item(k, json(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// A read-only `(n,)` array.
pub fn column<'py>(py: Python<'py>, values: Vec<f64>) -> PyResult<Bound<'py, PyAny>> {
    let a = PyArray1::from_vec(py, values);
    read_only(a.into_any())
}

/// A read-only `(n, 3)` array.
pub fn rows3<'py>(py: Python<'py>, values: Vec<[f64; 3]>) -> PyResult<Bound<'py, PyAny>> {
    let n = values.len();
    let flat: Vec<f64> = values.into_iter().flatten().collect();
    let a = PyArray1::from_vec(py, flat).reshape([n, 3])?;
    read_only(a.into_any())
}

/// A read-only `(n,)` array of booleans.
pub fn flags<'py>(py: Python<'py>, values: Vec<bool>) -> PyResult<Bound<'py, PyAny>> {
    read_only(PyArray1::from_vec(py, values).into_any())
}

fn read_only(a: Bound<'_, PyAny>) -> PyResult<Bound<'_, PyAny>> {
    let kwargs = PyDict::new(a.py());
    kwargs.set_item("write", false)?;
    a.call_method("setflags", (), Some(&kwargs))?;
    Ok(a)
}

/// `obj` as a float64 numpy array, if it holds real numbers only: no bool, string, None,
/// complex or object (numpy would read `True` as 1, `"1.0"` as 1, `None` as NaN and cut a
/// complex number to its real part).
fn real_array<'py>(obj: &Bound<'py, PyAny>) -> Option<Bound<'py, PyAny>> {
    if obj.is_instance_of::<PyBool>() || obj.is_instance_of::<PyString>() || obj.is_none() {
        return None;
    }
    let numpy = obj.py().import("numpy").ok()?;
    let array = numpy.call_method1("asarray", (obj,)).ok()?;
    let kind: String = array
        .getattr("dtype")
        .ok()?
        .getattr("kind")
        .ok()?
        .extract()
        .ok()?;
    // Signed and unsigned integers and floats only.
    if !matches!(kind.as_str(), "i" | "u" | "f") {
        return None;
    }
    array.call_method1("astype", ("float64",)).ok()
}

/// Three real numbers (a list, tuple or array), or a `TypeError`/`ValueError` naming `name`.
pub fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<nalgebra::Vector3<f64>> {
    let expected = || {
        PyTypeError::new_err(format!(
            "{name}: expected 3 real numbers (x, y, z), got {}",
            type_name(obj)
        ))
    };
    let array = real_array(obj).ok_or_else(expected)?;
    let v: Vec<f64> = array
        .call_method0("tolist")?
        .extract()
        .map_err(|_| expected())?;
    match v.as_slice() {
        [x, y, z] => Ok(nalgebra::Vector3::new(*x, *y, *z)),
        _ => Err(PyValueError::new_err(format!(
            "{name}: expected 3 numbers (x, y, z), got {}",
            v.len()
        ))),
    }
}

/// Times: one float, or a 1-D array of them (from anything numpy reads as one).
pub enum Times {
    /// One instant.
    One(f64),
    /// Many.
    Many(Vec<f64>),
}

/// Reads [`Times`] from `obj`: real numbers only (not a bool, a string, None or a complex
/// number), none of them NaN.
pub fn times(obj: &Bound<'_, PyAny>) -> PyResult<Times> {
    // One float or int (not a bool), read without numpy: sampling in a control loop.
    if obj.is_instance_of::<PyFloat>()
        || (obj.is_instance_of::<PyInt>() && !obj.is_instance_of::<PyBool>())
    {
        let t: f64 = obj.extract()?;
        if t.is_nan() {
            return Err(PyValueError::new_err("t: NaN is not a time"));
        }
        return Ok(Times::One(t));
    }
    let array = real_array(obj).ok_or_else(|| {
        PyTypeError::new_err(format!(
            "t: expected a float or a 1-D array of times, got {}",
            type_name(obj)
        ))
    })?;
    let ndim: usize = array.getattr("ndim")?.extract()?;
    let times = match ndim {
        0 => Times::One(array.call_method0("item")?.extract()?),
        1 => {
            // Any strides (a slice `x[::2]` is not contiguous).
            let a = array.cast::<PyArray1<f64>>()?;
            Times::Many(a.readonly().as_array().to_vec())
        }
        n => {
            return Err(PyValueError::new_err(format!(
                "t: expected a float or a 1-D array of times, got a {n}-D array"
            )));
        }
    };
    let nan = match &times {
        Times::One(t) => t.is_nan(),
        Times::Many(ts) => ts.iter().any(|t| t.is_nan()),
    };
    if nan {
        return Err(PyValueError::new_err("t: NaN is not a time"));
    }
    Ok(times)
}

/// A count (`max_iterations`, a node `k`): an integer ≥ `least`, or a `ValueError` naming
/// `name` (a negative one too, not an `OverflowError` that names nothing).
pub fn count(name: &str, value: i64, least: i64) -> PyResult<usize> {
    if value < least {
        return Err(PyValueError::new_err(format!(
            "{name}: expected an integer of at least {least}, got {value}"
        )));
    }
    usize::try_from(value)
        .map_err(|_| PyValueError::new_err(format!("{name}: {value} is too large")))
}

/// The column `name` of a table of `groups` (name, array): a group by its name, or one
/// column of an `(n, 3)` group by the CSV's name for it (`dcm_x`; `com_vel_*` for
/// `com_velocity`); a `KeyError` naming `what` else.
pub fn csv_column(
    py: Python<'_>,
    name: &str,
    groups: &[(&str, &Py<PyAny>)],
    what: &str,
) -> PyResult<Py<PyAny>> {
    if let Some((_, array)) = groups.iter().find(|(n, _)| *n == name) {
        return Ok(array.clone_ref(py));
    }
    let column = [("_x", 0usize), ("_y", 1), ("_z", 2)]
        .into_iter()
        .find_map(|(suffix, i)| {
            let group = name.strip_suffix(suffix)?;
            let group = if group == "com_vel" {
                "com_velocity"
            } else {
                group
            };
            let (_, array) = groups.iter().find(|(n, _)| *n == group)?;
            let ndim: usize = array.bind(py).getattr("ndim").ok()?.extract().ok()?;
            (ndim == 2).then_some((*array, i))
        });
    match column {
        Some((array, i)) => Ok(array
            .bind(py)
            .call_method1("__getitem__", ((py.Ellipsis(), i),))?
            .unbind()),
        None => Err(pyo3::exceptions::PyKeyError::new_err(format!(
            "the {what} has no column {name:?}"
        ))),
    }
}
