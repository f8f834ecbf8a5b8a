//! Strict JSON for job results: every number in a stored result is finite.
//!
//! serde_json writes NaN and ±∞ as `null` without a word, and SQLite stores a NaN bound to a
//! REAL column as NULL. A computation that went wrong would then be stored as an indicator
//! that "has no value", or refused by a NOT NULL column after the work was done. Job results
//! are therefore converted through [`to_value`] (and checked with [`check`]), which stop at
//! the first non-finite float and name its place (`records[0].indicators.fm4`), so the job
//! fails once with that message instead.
//!
//! Written by hand: no maintained crate gives serde_json a strict float mode (its serializer
//! turns a non-finite float into `null` before a custom formatter sees it). [`Walker`] is a
//! serializer that writes nothing and only follows the value's structure.

use std::fmt;

use serde::ser::{self, Serialize};

/// The first non-finite number of a value, and where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct NonFinite {
    /// Path from the root: `records[0].indicators.fm4` (empty for the root itself).
    pub path: String,
    /// The value (NaN, +∞ or −∞).
    pub value: f64,
}

impl fmt::Display for NonFinite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = if self.value.is_nan() {
            "NaN"
        } else if self.value > 0.0 {
            "+infinity"
        } else {
            "-infinity"
        };
        let at = if self.path.is_empty() {
            "the result"
        } else {
            &self.path
        };
        write!(f, "{at} is {what}")
    }
}

/// Why a value could not be converted.
#[derive(Debug, thiserror::Error)]
pub enum StrictJsonError {
    /// A number is not finite.
    #[error("{0}")]
    NonFinite(NonFinite),
    /// serde_json refused the value (a map key that is not a string, ...).
    #[error("{0}")]
    Json(#[from] serde_json::Error),
}

/// Converts `value` to JSON, refusing non-finite numbers (with their path).
pub fn to_value<T: Serialize + ?Sized>(value: &T) -> Result<serde_json::Value, StrictJsonError> {
    check(value).map_err(StrictJsonError::NonFinite)?;
    Ok(serde_json::to_value(value)?)
}

/// Checks that every float in `value` is finite.
pub fn check<T: Serialize + ?Sized>(value: &T) -> Result<(), NonFinite> {
    let mut path = Vec::new();
    match value.serialize(Walker { path: &mut path }) {
        Ok(()) => Ok(()),
        Err(Stop::Found(found)) => Err(found),
        // A custom error of some Serialize impl: not ours to judge (serde_json reports it).
        Err(Stop::Custom(_)) => Ok(()),
    }
}

/// One step of a path.
enum Step {
    Key(String),
    Index(usize),
}

fn render(path: &[Step]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) => {
                if !s.is_empty() {
                    s.push('.');
                }
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    s
}

/// Why the walk stopped.
#[derive(Debug)]
enum Stop {
    Found(NonFinite),
    Custom(String),
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Stop::Found(n) => n.fmt(f),
            Stop::Custom(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for Stop {}

impl ser::Error for Stop {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Stop::Custom(msg.to_string())
    }
}

/// A serializer that writes nothing and stops at the first non-finite float.
struct Walker<'p> {
    path: &'p mut Vec<Step>,
}

impl Walker<'_> {
    fn float(self, v: f64) -> Result<(), Stop> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(Stop::Found(NonFinite {
                path: render(self.path),
                value: v,
            }))
        }
    }

    fn at<T: Serialize + ?Sized>(&mut self, step: Step, value: &T) -> Result<(), Stop> {
        self.path.push(step);
        let r = value.serialize(Walker {
            path: &mut *self.path,
        });
        self.path.pop();
        r
    }
}

/// A map key as text (the walk only needs it for the path).
fn key_text<T: Serialize + ?Sized>(key: &T) -> String {
    match serde_json::to_value(key) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(other) => other.to_string(),
        Err(_) => "?".into(),
    }
}

macro_rules! ignore {
    ($($method:ident($ty:ty)),* $(,)?) => {
        $(fn $method(self, _v: $ty) -> Result<(), Stop> { Ok(()) })*
    };
}

impl<'p> ser::Serializer for Walker<'p> {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Compound<'p>;
    type SerializeTuple = Compound<'p>;
    type SerializeTupleStruct = Compound<'p>;
    type SerializeTupleVariant = Compound<'p>;
    type SerializeMap = Compound<'p>;
    type SerializeStruct = Compound<'p>;
    type SerializeStructVariant = Compound<'p>;

    ignore!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_i128(i128),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_u128(u128),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_unit_struct(&'static str),
    );

    fn serialize_f32(self, v: f32) -> Result<(), Stop> {
        self.float(f64::from(v))
    }
    fn serialize_f64(self, v: f64) -> Result<(), Stop> {
        self.float(v)
    }
    fn serialize_none(self) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<(), Stop> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Result<(), Stop> {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        mut self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.at(Step::Key(variant.into()), value)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'p>, Stop> {
        Ok(Compound::new(self, None))
    }
    fn serialize_tuple(self, _: usize) -> Result<Compound<'p>, Stop> {
        Ok(Compound::new(self, None))
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Compound<'p>, Stop> {
        Ok(Compound::new(self, None))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'p>, Stop> {
        Ok(Compound::new(self, Some(variant)))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'p>, Stop> {
        Ok(Compound::new(self, None))
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'p>, Stop> {
        Ok(Compound::new(self, None))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Compound<'p>, Stop> {
        Ok(Compound::new(self, Some(variant)))
    }
}

/// The walk inside a sequence, tuple, map or struct (a variant's name is one more step).
struct Compound<'p> {
    walker: Walker<'p>,
    index: usize,
    key: Option<String>,
    variant: bool,
}

impl<'p> Compound<'p> {
    fn new(walker: Walker<'p>, variant: Option<&'static str>) -> Compound<'p> {
        if let Some(v) = variant {
            walker.path.push(Step::Key(v.into()));
        }
        Compound {
            walker,
            index: 0,
            key: None,
            variant: variant.is_some(),
        }
    }

    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        let i = self.index;
        self.index += 1;
        self.walker.at(Step::Index(i), value)
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<(), Stop> {
        self.walker.at(Step::Key(key.into()), value)
    }

    fn end(self) -> Result<(), Stop> {
        if self.variant {
            self.walker.path.pop();
        }
        Ok(())
    }
}

/// The serde traits of a sequence, a tuple and a tuple struct or variant: each element is a
/// [`Compound::element`], the end a [`Compound::end`].
macro_rules! sequence_like {
    ($($trait:ident :: $method:ident),*) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = Stop;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
                self.element(value)
            }
            fn end(self) -> Result<(), Stop> {
                Compound::end(self)
            }
        }
    )*};
}

sequence_like!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Stop> {
        self.key = Some(key_text(key));
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        let key = self.key.take().unwrap_or_default();
        self.field(&key, value)
    }
    fn end(self) -> Result<(), Stop> {
        Compound::end(self)
    }
}

/// The serde traits of a struct and a struct variant: each field is a [`Compound::field`], the
/// end a [`Compound::end`].
macro_rules! struct_like {
    ($($trait:ident),*) => {$(
        impl ser::$trait for Compound<'_> {
            type Ok = ();
            type Error = Stop;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                key: &'static str,
                value: &T,
            ) -> Result<(), Stop> {
                self.field(key, value)
            }
            fn end(self) -> Result<(), Stop> {
                Compound::end(self)
            }
        }
    )*};
}

struct_like!(SerializeStruct, SerializeStructVariant);

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use serde::Serialize;

    use super::*;

    #[derive(Serialize)]
    struct Indicators {
        fm4: Option<f64>,
        m6a: f32,
    }

    #[derive(Serialize)]
    enum Shape {
        Point(f64),
        Pair(f64, f64),
        Named { x: f64 },
    }

    #[derive(Serialize)]
    struct Report {
        name: &'static str,
        records: Vec<Indicators>,
        extra: BTreeMap<String, Vec<f64>>,
        shape: Shape,
        tuple: (u8, f64),
    }

    fn report() -> Report {
        Report {
            name: "r",
            records: vec![
                Indicators {
                    fm4: Some(3.0),
                    m6a: 15.0,
                },
                Indicators {
                    fm4: None,
                    m6a: 2.5,
                },
            ],
            extra: BTreeMap::from([("line hz".to_string(), vec![1.0, 2.0])]),
            shape: Shape::Named { x: 1.0 },
            tuple: (1, 2.0),
        }
    }

    #[test]
    fn finite_values_convert_exactly_as_serde_json() {
        let r = report();
        assert_eq!(to_value(&r).unwrap(), serde_json::to_value(&r).unwrap());
        assert!(check(&1.0).is_ok());
        assert!(check(&"text").is_ok());
    }

    #[test]
    fn the_first_non_finite_number_is_named_with_its_path() {
        let mut r = report();
        r.records[1].fm4 = Some(f64::NAN);
        let e = check(&r).unwrap_err();
        assert_eq!(e.path, "records[1].fm4");
        assert_eq!(e.to_string(), "records[1].fm4 is NaN");

        let mut r = report();
        r.records[0].m6a = f32::NEG_INFINITY;
        assert_eq!(
            check(&r).unwrap_err().to_string(),
            "records[0].m6a is -infinity"
        );

        let mut r = report();
        r.extra.insert("z".into(), vec![0.0, f64::INFINITY]);
        assert_eq!(check(&r).unwrap_err().path, "extra.z[1]");

        let mut r = report();
        r.shape = Shape::Pair(1.0, f64::NAN);
        assert_eq!(check(&r).unwrap_err().path, "shape.Pair[1]");
        r.shape = Shape::Point(f64::INFINITY);
        assert_eq!(check(&r).unwrap_err().path, "shape.Point");
        r.shape = Shape::Named { x: f64::NAN };
        assert_eq!(check(&r).unwrap_err().path, "shape.Named.x");

        let mut r = report();
        r.tuple.1 = f64::NAN;
        assert_eq!(check(&r).unwrap_err().path, "tuple[1]");

        assert_eq!(
            check(&f64::NAN).unwrap_err().to_string(),
            "the result is NaN"
        );
        assert!(matches!(
            to_value(&vec![f64::INFINITY]),
            Err(StrictJsonError::NonFinite(NonFinite { ref path, .. })) if path == "[0]"
        ));
    }

    #[test]
    fn a_json_value_never_holds_a_non_finite_number() {
        // What serde_json does on its own: the reason this module exists.
        assert_eq!(
            serde_json::to_value(f64::NAN).unwrap(),
            serde_json::Value::Null
        );
        let v = serde_json::json!({"a": [1.0, {"b": 2.5}]});
        assert!(check(&v).is_ok());
    }
}
