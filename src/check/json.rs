//! The referee's JSON: strict parsing (duplicate keys reported, shared with
//! the world-file reader in `crate::json`) and Python's equality on JSON
//! values.

use serde_json::Value;

use crate::geometry::Point;

/// Parses strict JSON, collecting duplicate object keys (see
/// [`crate::json::parse_strict`]).
pub(super) fn parse_strict_json(text: &str) -> (Result<Value, serde_json::Error>, Vec<String>) {
    crate::json::parse_strict(text)
}

pub(super) fn is_str(value: Option<&Value>, s: &str) -> bool {
    value.and_then(Value::as_str) == Some(s)
}

/// A `[lng, lat]` pair of numbers (booleans are not numbers).
pub(super) fn position(value: &Value) -> Option<Point> {
    match value.as_array()?.as_slice() {
        [x, y] => Some(Point::new(x.as_f64()?, y.as_f64()?)),
        _ => None,
    }
}

/// A JSON number (or boolean, which Python treats as 0 or 1) for Python's
/// `==`: integers and floats compare by exact value.
#[derive(Clone, Copy)]
enum PyNumber {
    Int(i128),
    Float(f64),
}

impl PartialEq for PyNumber {
    fn eq(&self, other: &PyNumber) -> bool {
        use PyNumber::*;
        let int_float =
            |i: i128, f: f64| f.fract() == 0.0 && f.abs() < 2f64.powi(126) && f as i128 == i;
        match (*self, *other) {
            (Int(a), Int(b)) => a == b,
            (Float(a), Float(b)) => a == b,
            (Int(i), Float(f)) | (Float(f), Int(i)) => int_float(i, f),
        }
    }
}

fn py_number(value: &Value) -> Option<PyNumber> {
    match value {
        Value::Bool(b) => Some(PyNumber::Int(i128::from(*b))),
        Value::Number(n) => Some(if let Some(u) = n.as_u64() {
            PyNumber::Int(i128::from(u))
        } else if let Some(i) = n.as_i64() {
            PyNumber::Int(i128::from(i))
        } else {
            PyNumber::Float(n.as_f64()?)
        }),
        _ => None,
    }
}

/// Python's `==` on parsed JSON values (so `1 == 1.0 == true`).
pub(super) fn py_eq(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Null, Value::Null) => true,
        (Value::String(x), Value::String(y)) => x == y,
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| py_eq(p, q))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len() && x.iter().all(|(k, v)| y.get(k).is_some_and(|w| py_eq(v, w)))
        }
        _ => match (py_number(a), py_number(b)) {
            (Some(x), Some(y)) => x == y,
            _ => false,
        },
    }
}
