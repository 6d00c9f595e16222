//! The check that a result holds no NaN or infinite number before it is written: a serde
//! serializer that visits every number of a value and names the first one that is not finite
//! (serde_json would silently write it as `null`).

use serde::Serialize;
use serde::ser;

/// The first non-finite number of `value`, as its path (`cases[2].std.sd`) and value.
pub fn first_non_finite<T: Serialize + ?Sized>(value: &T) -> Option<(String, f64)> {
    let mut c = Checker {
        path: Vec::new(),
        found: None,
    };
    let _ = value.serialize(&mut c);
    c.found
}

/// A result holding a number that is not finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{what}: {} is {value}, not a finite number (the simulation diverged or a statistic is \
     undefined); nothing was written",
    if path.is_empty() { "the value" } else { path }
)]
pub struct NonFinite {
    /// What was checked (e.g. the file).
    pub what: String,
    /// Path of the number in the value (`cases[2].std.sd`), empty for the value itself.
    pub path: String,
    /// The number.
    pub value: f64,
}

/// Err naming `what` (e.g. the file) and the first non-finite number of `value`.
pub fn check<T: Serialize + ?Sized>(what: &str, value: &T) -> Result<(), NonFinite> {
    match first_non_finite(value) {
        None => Ok(()),
        Some((path, value)) => Err(NonFinite {
            what: what.into(),
            path,
            value,
        }),
    }
}

struct Checker {
    path: Vec<String>,
    found: Option<(String, f64)>,
}

#[derive(Debug)]
struct Stop;

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("stop")
    }
}
impl std::error::Error for Stop {}
impl ser::Error for Stop {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        Stop
    }
}

impl Checker {
    fn float(&mut self, v: f64) -> Result<(), Stop> {
        if v.is_finite() {
            Ok(())
        } else {
            let mut p = String::new();
            for s in &self.path {
                if !s.starts_with('[') && !p.is_empty() {
                    p.push('.');
                }
                p.push_str(s);
            }
            self.found = Some((p, v));
            Err(Stop)
        }
    }
    fn nested<T: Serialize + ?Sized>(&mut self, key: String, v: &T) -> Result<(), Stop> {
        self.path.push(key);
        v.serialize(&mut *self)?;
        self.path.pop();
        Ok(())
    }
}

/// A sequence, tuple, map or struct being visited (counts its elements for the path).
struct Compound<'a> {
    c: &'a mut Checker,
    i: usize,
    key: Option<String>,
}

impl<'a> Compound<'a> {
    fn element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        let k = format!("[{}]", self.i);
        self.i += 1;
        self.c.nested(k, v)
    }
}

macro_rules! ok {
    ($($f:ident($t:ty)),*) => { $(fn $f(self, _: $t) -> Result<(), Stop> { Ok(()) })* };
}

impl<'a> ser::Serializer for &'a mut Checker {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;
    ok!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_unit_struct(&'static str)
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
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<(), Stop> {
        v.serialize(self)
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
        v: &T,
    ) -> Result<(), Stop> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Result<(), Stop> {
        self.nested(variant.to_string(), v)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Stop> {
        Ok(Compound {
            c: self,
            i: 0,
            key: None,
        })
    }
    fn serialize_tuple(self, n: usize) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(Some(n))
    }
    fn serialize_tuple_struct(self, _: &'static str, n: usize) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(Some(n))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        n: usize,
    ) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(Some(n))
    }
    fn serialize_map(self, n: Option<usize>) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(n)
    }
    fn serialize_struct(self, _: &'static str, n: usize) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(Some(n))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        n: usize,
    ) -> Result<Compound<'a>, Stop> {
        self.serialize_seq(Some(n))
    }
}

macro_rules! seq_like {
    ($($tr:ident :: $f:ident),*) => { $(
        impl ser::$tr for Compound<'_> {
            type Ok = ();
            type Error = Stop;
            fn $f<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
                self.element(v)
            }
            fn end(self) -> Result<(), Stop> {
                Ok(())
            }
        }
    )* };
}
seq_like!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Stop> {
        self.key = serde_json::to_value(k)
            .ok()
            .map(|v| v.as_str().map_or(v.to_string(), str::to_string));
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Stop> {
        match self.key.take() {
            Some(k) => self.c.nested(k, v),
            None => self.element(v),
        }
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

macro_rules! struct_like {
    ($($tr:ident),*) => { $(
        impl ser::$tr for Compound<'_> {
            type Ok = ();
            type Error = Stop;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                k: &'static str,
                v: &T,
            ) -> Result<(), Stop> {
                self.c.nested(k.to_string(), v)
            }
            fn end(self) -> Result<(), Stop> {
                Ok(())
            }
        }
    )* };
}
struct_like!(SerializeStruct, SerializeStructVariant);

#[cfg(test)]
mod tests {
    //! Source: issue 11 item 8 (a NaN or infinity in a result is an error, never `null` in
    //! JSON). Setup: nested structs, maps, lists and options with one bad number.
    //! Goal: the checker finds it and names its path; finite values pass.
    use super::*;

    #[derive(Serialize)]
    struct Inner {
        sd: f64,
        ci: (f64, f64),
    }
    #[derive(Serialize)]
    struct Outer {
        name: String,
        x: Option<f64>,
        cases: Vec<Inner>,
        map: std::collections::BTreeMap<String, f64>,
    }

    fn outer(bad: f64, where_: usize) -> Outer {
        let v = |k: usize| if k == where_ { bad } else { 1.0 };
        Outer {
            name: "a".into(),
            x: Some(v(0)),
            cases: vec![
                Inner {
                    sd: 1.0,
                    ci: (0.0, 1.0),
                },
                Inner {
                    sd: v(1),
                    ci: (0.0, v(2)),
                },
            ],
            map: [("k".to_string(), v(3))].into_iter().collect(),
        }
    }

    #[test]
    fn non_finite_numbers_are_found_with_their_path() {
        assert_eq!(first_non_finite(&outer(1.0, 9)), None);
        for (bad, at, path) in [
            (f64::NAN, 0, "x"),
            (f64::INFINITY, 1, "cases[1].sd"),
            (f64::NEG_INFINITY, 2, "cases[1].ci[1]"),
            (f64::NAN, 3, "map.k"),
        ] {
            let (p, v) = first_non_finite(&outer(bad, at)).expect("found");
            assert_eq!(p, path);
            assert!(!v.is_finite());
        }
        let e = check("summary.json", &outer(f64::NAN, 1)).unwrap_err();
        assert_eq!(e.path, "cases[1].sd");
        assert!(
            e.to_string().contains("summary.json: cases[1].sd is NaN"),
            "{e}"
        );
    }
}
