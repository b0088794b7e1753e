//! Finds the first non-finite number (NaN, +∞, −∞) anywhere in a serializable value.
//!
//! Implemented as a `serde` serializer that writes nothing and only looks at every `f32`/`f64`
//! it is shown, so that a field added to a message later is checked without anyone having to
//! remember to add it here.

use serde::ser::{self, Serialize};

/// Where a non-finite number was found: the innermost named field around it (struct field or
/// enum variant field), and its index if it sits in a sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NonFiniteAt {
    /// Name of the innermost named field containing the number (e.g. `"time"`, `"xi"`).
    pub field: &'static str,
    /// Index in the innermost sequence, if the number is an element of one.
    pub index: Option<usize>,
}

/// Returns where the first non-finite number in `value` is, or `None` if all are finite.
pub(crate) fn first_non_finite<T: Serialize + ?Sized>(value: &T) -> Option<NonFiniteAt> {
    let mut check = FiniteCheck {
        field: "",
        index: None,
    };
    match value.serialize(&mut check) {
        Ok(()) => None,
        Err(Stop::NonFinite(at)) => Some(at),
        // A custom serializer error cannot come from derived impls; report it as unlocated.
        Err(Stop::Custom) => Some(NonFiniteAt {
            field: "",
            index: None,
        }),
    }
}

struct FiniteCheck {
    field: &'static str,
    index: Option<usize>,
}

#[derive(Debug)]
enum Stop {
    NonFinite(NonFiniteAt),
    Custom,
}

impl std::fmt::Display for Stop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("non-finite number")
    }
}

impl std::error::Error for Stop {}

impl ser::Error for Stop {
    fn custom<T: std::fmt::Display>(_msg: T) -> Self {
        Stop::Custom
    }
}

impl FiniteCheck {
    fn number(&self, finite: bool) -> Result<(), Stop> {
        if finite {
            Ok(())
        } else {
            Err(Stop::NonFinite(NonFiniteAt {
                field: self.field,
                index: self.index,
            }))
        }
    }

    /// Serializes a named field, restoring the location afterwards.
    fn named<T: Serialize + ?Sized>(&mut self, name: &'static str, value: &T) -> Result<(), Stop> {
        let saved = (self.field, self.index);
        self.field = name;
        self.index = None;
        let result = value.serialize(&mut *self);
        (self.field, self.index) = saved;
        result
    }

    /// Serializes the next element of a sequence, counting its index.
    fn element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        let saved = self.index;
        let result = value.serialize(&mut *self);
        self.index = saved;
        result
    }
}

macro_rules! ignore {
    ($($method:ident: $ty:ty),* $(,)?) => {
        $(fn $method(self, _v: $ty) -> Result<(), Stop> { Ok(()) })*
    };
}

impl<'a> ser::Serializer for &'a mut FiniteCheck {
    type Ok = ();
    type Error = Stop;
    type SerializeSeq = Seq<'a>;
    type SerializeTuple = Seq<'a>;
    type SerializeTupleStruct = Seq<'a>;
    type SerializeTupleVariant = Seq<'a>;
    type SerializeMap = Seq<'a>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    ignore!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_i128: i128, serialize_u8: u8, serialize_u16: u16,
        serialize_u32: u32, serialize_u64: u64, serialize_u128: u128, serialize_char: char,
        serialize_str: &str, serialize_bytes: &[u8], serialize_unit_struct: &'static str);

    fn serialize_f32(self, v: f32) -> Result<(), Stop> {
        self.number(v.is_finite())
    }
    fn serialize_f64(self, v: f64) -> Result<(), Stop> {
        self.number(v.is_finite())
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
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.named(variant, value)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Seq<'a>, Stop> {
        Ok(Seq {
            check: self,
            next: 0,
        })
    }
    fn serialize_tuple(self, len: usize) -> Result<Seq<'a>, Stop> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_struct(self, _: &'static str, len: usize) -> Result<Seq<'a>, Stop> {
        self.serialize_seq(Some(len))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        len: usize,
    ) -> Result<Seq<'a>, Stop> {
        self.field = variant;
        self.index = None;
        self.serialize_seq(Some(len))
    }
    fn serialize_map(self, len: Option<usize>) -> Result<Seq<'a>, Stop> {
        self.serialize_seq(len)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Stop> {
        Ok(self)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self, Stop> {
        Ok(self)
    }
}

/// Sequences, tuples and maps: elements get their index as location.
struct Seq<'a> {
    check: &'a mut FiniteCheck,
    next: usize,
}

impl Seq<'_> {
    fn visit<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.check.index = Some(self.next);
        self.next += 1;
        self.check.element(value)
    }
}

impl ser::SerializeSeq for Seq<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.visit(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTuple for Seq<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.visit(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTupleStruct for Seq<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.visit(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeTupleVariant for Seq<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.visit(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeMap for Seq<'_> {
    type Ok = ();
    type Error = Stop;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Stop> {
        self.check.element(key)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Stop> {
        self.visit(value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStruct for &mut FiniteCheck {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        name: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.named(name, value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

impl ser::SerializeStructVariant for &mut FiniteCheck {
    type Ok = ();
    type Error = Stop;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        name: &'static str,
        value: &T,
    ) -> Result<(), Stop> {
        self.named(name, value)
    }
    fn end(self) -> Result<(), Stop> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Serialize)]
    struct Inner {
        a: f64,
        list: Vec<f64>,
    }

    #[derive(Serialize)]
    enum Outer {
        Plain { x: f32, inner: Option<Inner> },
        Tuple(f64, f64),
        Newtype(Vec<f64>),
    }

    #[test]
    fn finite_values_pass() {
        let value = Outer::Plain {
            x: 1.0,
            inner: Some(Inner {
                a: -0.0,
                list: vec![f64::MAX, f64::MIN_POSITIVE, 3.0],
            }),
        };
        assert_eq!(first_non_finite(&value), None);
        assert_eq!(first_non_finite(&Outer::Tuple(1.0, 2.0)), None);
    }

    #[test]
    fn non_finite_values_are_located() {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let value = Outer::Plain {
                x: 0.0,
                inner: Some(Inner {
                    a: 1.0,
                    list: vec![0.0, 1.0, bad],
                }),
            };
            assert_eq!(
                first_non_finite(&value),
                Some(NonFiniteAt {
                    field: "list",
                    index: Some(2)
                })
            );
            let value = Outer::Plain {
                x: 0.0,
                inner: Some(Inner {
                    a: bad,
                    list: vec![],
                }),
            };
            assert_eq!(
                first_non_finite(&value),
                Some(NonFiniteAt {
                    field: "a",
                    index: None
                })
            );
            assert_eq!(
                first_non_finite(&Outer::Tuple(0.0, bad)),
                Some(NonFiniteAt {
                    field: "Tuple",
                    index: Some(1)
                })
            );
            assert_eq!(
                first_non_finite(&Outer::Newtype(vec![bad])),
                Some(NonFiniteAt {
                    field: "Newtype",
                    index: Some(0)
                })
            );
        }
        let value = Outer::Plain {
            x: f32::NAN,
            inner: None,
        };
        assert_eq!(
            first_non_finite(&value),
            Some(NonFiniteAt {
                field: "x",
                index: None
            })
        );
    }
}
