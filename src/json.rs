//! Strict JSON for the files people write by hand or by other tools: what
//! serde_json refuses (NaN, Infinity, trailing commas, comments, control
//! characters in strings, trailing data) plus a list of the object keys
//! that appear twice, which serde_json would silently accept (as in
//! Python, the last value of a duplicated key wins).
//!
//! Shared by the referee (`check`, which reports duplicates as the Python
//! referees do) and the world-file reader (`source::worldfile`, which
//! refuses them). Pure parsing, no I/O.

use std::cell::RefCell;
use std::fmt;

use serde::de::{self, DeserializeSeed, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

/// Parses strict JSON (serde_json already refuses NaN, Infinity, trailing
/// commas, comments, control characters in strings and trailing data) and
/// collects duplicate object keys, which serde_json would silently accept;
/// as in Python, the last value of a duplicated key wins.
pub fn parse_strict(text: &str) -> (Result<Value, serde_json::Error>, Vec<String>) {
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
