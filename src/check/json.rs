//! Strict JSON (duplicate keys reported) and Python's equality on JSON values.

use std::cell::RefCell;
use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

use crate::geometry::Point;

/// Parses strict JSON (serde_json already refuses NaN, Infinity, trailing
/// commas, comments, control characters in strings and trailing data) and
/// collects duplicate object keys, which serde_json would silently accept;
/// as in Python, the last value of a duplicated key wins.
pub(super) fn parse_strict_json(text: &str) -> (Result<Value, serde_json::Error>, Vec<String>) {
    let duplicates = RefCell::new(Vec::new());
    let mut de = serde_json::Deserializer::from_str(text);
    let value = StrictValue(&duplicates).deserialize(&mut de).and_then(|v| de.end().map(|()| v));
    (value, duplicates.into_inner())
}

/// A `serde_json::Value` deserializer that records duplicate keys.
#[derive(Clone, Copy)]
struct StrictValue<'a>(&'a RefCell<Vec<String>>);

impl<'de> DeserializeSeed<'de> for StrictValue<'_> {
    type Value = Value;

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<Value, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for StrictValue<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<Value, E> {
        serde_json::Number::from_f64(v)
            .map(Value::Number)
            .ok_or_else(|| E::custom("a number that is not finite"))
    }

    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_owned()))
    }

    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element_seed(self)? {
            items.push(item);
        }
        Ok(Value::Array(items))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut object = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let value = map.next_value_seed(self)?;
            if let Some(_previous) = object.insert(key.clone(), value) {
                self.0.borrow_mut().push(key);
            }
        }
        Ok(Value::Object(object))
    }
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
