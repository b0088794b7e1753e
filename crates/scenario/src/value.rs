//! Values that check themselves as they are read: a field's type says its rule (`Positive`,
//! `Probability`, `Numbers<3>`, …), so a value read from a scenario file has passed it.
//!
//! Each check runs inside the type's serde visitor. toml attaches the span of the value being
//! read to an error raised there, also for an entry of a list; an error raised after
//! `Deserialize` returned (as `#[serde(try_from)]` does) is given the span of the whole list
//! instead. The error is an [`Invalid`], which [`crate::error::Source`] completes with the
//! value's key and what the key means. Checks that need other keys (N, dt, the duration, a
//! bound given elsewhere) are the section's `validate`, through `crate::check`, which builds the
//! same [`Invalid`].
//!
//! The shapes [`OneOrList`] and [`NumberOr`] read a key that may be written in more than one
//! form, told apart by the TOML type of the value. (`#[serde(untagged)]` and `serde_with` first
//! buffer the value in serde's `Content`, which loses toml's spans and the inner errors, such as
//! `unknown key `mx`` inside a delay table.) Every type also serializes, as written, for the
//! resolved TOML, and describes itself in the scenario's JSON Schema (`crate::schema`).

use std::fmt;
use std::marker::PhantomData;

use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, Deserializer, IntoDeserializer, MapAccess, SeqAccess, Visitor};
use serde::{Deserialize, Serialize};

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};

use crate::at::At;
use crate::error::Invalid;

/// A number type whose values obey a rule.
pub trait Checked: Sized {
    /// `x` as this type, or why it is not one.
    fn check(x: f64) -> Result<Self, Invalid>;
}

/// A checked number's value.
pub trait Number: Copy {
    /// The number.
    fn value(self) -> f64;
}

/// The number of an optional key.
pub trait Given {
    /// The number, if the key is given.
    fn value(&self) -> Option<f64>;
    /// The number, or `default` when the key is absent.
    fn value_or(&self, default: f64) -> f64 {
        self.value().unwrap_or(default)
    }
}

impl<N: Number> Given for Option<N> {
    fn value(&self) -> Option<f64> {
        self.map(Number::value)
    }
}

impl<N: Number> Given for Option<&At<N>> {
    fn value(&self) -> Option<f64> {
        self.map(|v| (**v).value())
    }
}

impl<N: Number> Given for Option<At<N>> {
    fn value(&self) -> Option<f64> {
        self.as_ref().map(|v| (**v).value())
    }
}

/// Reads a TOML integer or float as `T`, checked.
struct NumberVisitor<T>(PhantomData<T>);

impl<T: Checked> Visitor<'_> for NumberVisitor<T> {
    type Value = T;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a number")
    }
    fn visit_f64<E: de::Error>(self, x: f64) -> Result<T, E> {
        T::check(x).map_err(E::custom)
    }
    fn visit_i64<E: de::Error>(self, x: i64) -> Result<T, E> {
        self.visit_f64(x as f64)
    }
    fn visit_u64<E: de::Error>(self, x: u64) -> Result<T, E> {
        self.visit_f64(x as f64)
    }
}

/// `Ok(x)` when it is finite and `rule` holds, else an [`Invalid`] saying `problem`.
fn rule(x: f64, holds: bool, problem: &str) -> Result<f64, Invalid> {
    if !x.is_finite() {
        Err(Invalid::value(x, "is not a finite number").expecting(""))
    } else if holds {
        Ok(x)
    } else {
        Err(Invalid::value(x, problem).expecting(""))
    }
}

macro_rules! checked_number {
    ($(#[$doc:meta])* $name:ident, $schema:tt, |$x:ident| $check:expr) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq, Serialize)]
        #[serde(transparent)]
        pub struct $name(f64);

        impl $name {
            /// The number.
            pub fn get(self) -> f64 {
                self.0
            }

            /// A value the code vouches for (a default, or one derived from checked values);
            /// values read from a file pass [`Checked::check`].
            pub const fn known(x: f64) -> Self {
                Self(x)
            }
        }

        impl JsonSchema for $name {
            fn schema_name() -> std::borrow::Cow<'static, str> {
                stringify!($name).into()
            }
            fn json_schema(_: &mut SchemaGenerator) -> Schema {
                json_schema!($schema)
            }
        }

        impl Number for $name {
            fn value(self) -> f64 {
                self.get()
            }
        }

        impl Checked for $name {
            fn check($x: f64) -> Result<Self, Invalid> {
                $check.map(Self)
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                d.deserialize_any(NumberVisitor(PhantomData))
            }
        }
    };
}

checked_number!(
    /// Any finite number.
    Finite,
    { "type": "number" },
    |x| rule(x, true, "")
);
checked_number!(
    /// A finite number > 0.
    Positive,
    { "type": "number", "exclusiveMinimum": 0 },
    |x| rule(x, x > 0.0, "must be > 0")
);
checked_number!(
    /// A finite number ≥ 0.
    NonNegative,
    { "type": "number", "minimum": 0 },
    |x| rule(x, x >= 0.0, "is negative")
);
checked_number!(
    /// A number in (0, 1).
    OpenUnit,
    { "type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1 },
    |x| rule(x, x > 0.0 && x < 1.0, "must be in (0, 1)")
);
checked_number!(
    /// A number in [0, 1).
    Fraction,
    { "type": "number", "minimum": 0, "exclusiveMaximum": 1 },
    |x| rule(x, (0.0..1.0).contains(&x), "must be in [0, 1)")
);
checked_number!(
    /// A number > 1/2 (the CLF constants k₁ of Theorem 5.2.2 and k of (5.55)).
    AboveHalf,
    { "type": "number", "exclusiveMinimum": 0.5 },
    |x| rule(x, x > 0.5, "must be > 0.5")
);
checked_number!(
    /// A probability in [0, 1].
    Probability,
    { "type": "number", "minimum": 0, "maximum": 1 },
    |x| if (0.0..=1.0).contains(&x) {
        Ok(x)
    } else {
        Err(Invalid::value(x, "is outside [0, 1]").expecting("a probability"))
    }
);
checked_number!(
    /// The weight of an edge `[from, to, weight]`: finite and > 0 (a missing edge is no link).
    EdgeWeight,
    { "type": "number", "exclusiveMinimum": 0 },
    |x| if !x.is_finite() {
        Err(Invalid::value(x, "is not a finite number").expecting("a weight > 0").named("edge weight"))
    } else if x > 0.0 {
        Ok(x)
    } else {
        Err(Invalid::value(x, "must be > 0: leave the edge out for no link").named("edge weight"))
    }
);

/// Zero, the default of the kinds of number that allow it.
macro_rules! zero_default {
    ($($name:ident),*) => {$(
        impl Default for $name {
            fn default() -> Self {
                Self(0.0)
            }
        }
    )*};
}
zero_default!(Finite, NonNegative, Fraction, Probability);

/// A whole number in `MIN…MAX`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(transparent)]
pub struct WholeNumber<const MIN: i64, const MAX: i64>(i64);

/// A whole number ≥ 1.
pub type Count = WholeNumber<1, { i64::MAX }>;

impl<const MIN: i64, const MAX: i64> WholeNumber<MIN, MAX> {
    /// The number; ≥ 0 for the counts this crate reads (`MIN` ≥ 0).
    pub fn get(self) -> u64 {
        self.0.unsigned_abs()
    }

    /// A count the code vouches for (see [`Finite::known`]).
    pub fn known(k: usize) -> Self {
        Self(i64::try_from(k).unwrap_or(i64::MAX))
    }
}

impl<const MIN: i64, const MAX: i64> JsonSchema for WholeNumber<MIN, MAX> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("WholeNumber{MIN}to{MAX}").into()
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        let mut schema = json_schema!({ "type": "integer", "minimum": MIN });
        if MAX < i64::MAX {
            schema.insert("maximum".into(), MAX.into());
        }
        schema
    }
}

impl<'de, const MIN: i64, const MAX: i64> Deserialize<'de> for WholeNumber<MIN, MAX> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Whole<const MIN: i64, const MAX: i64>;
        impl<const MIN: i64, const MAX: i64> Visitor<'_> for Whole<MIN, MAX> {
            type Value = WholeNumber<MIN, MAX>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a whole number")
            }
            fn visit_i64<E: de::Error>(self, k: i64) -> Result<Self::Value, E> {
                if (MIN..=MAX).contains(&k) {
                    return Ok(WholeNumber(k));
                }
                let range = if MAX == i64::MAX {
                    format!("a whole number ≥ {MIN}")
                } else {
                    format!("a whole number in {MIN}…{MAX}")
                };
                Err(E::custom(Invalid::value(k, "").expecting(&range)))
            }
            fn visit_u64<E: de::Error>(self, k: u64) -> Result<Self::Value, E> {
                self.visit_i64(i64::try_from(k).unwrap_or(i64::MAX))
            }
        }
        d.deserialize_any(Whole::<MIN, MAX>)
    }
}

/// Exactly `N` values `[a, b, …]`, each checked by `T`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fixed<T, const N: usize>([T; N]);

impl<T: Serialize, const N: usize> Serialize for Fixed<T, N> {
    fn serialize<Z: serde::Serializer>(&self, serializer: Z) -> Result<Z::Ok, Z::Error> {
        serializer.collect_seq(&self.0)
    }
}

/// Exactly `N` finite numbers.
pub type Numbers<const N: usize> = Fixed<Finite, N>;

impl<T: Copy, const N: usize> Fixed<T, N> {
    /// The values.
    pub fn items(&self) -> [T; N] {
        self.0
    }

    /// Values the code vouches for (see [`Finite::known`]).
    pub fn known(items: [T; N]) -> Self {
        Self(items)
    }
}

impl<T: JsonSchema, const N: usize> JsonSchema for Fixed<T, N> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("{}x{N}", T::schema_name()).into()
    }
    fn inline_schema() -> bool {
        true
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let item = generator.subschema_for::<T>();
        json_schema!({ "type": "array", "items": item, "minItems": N, "maxItems": N })
    }
}

impl<const N: usize> Numbers<N> {
    /// The numbers.
    pub fn get(&self) -> [f64; N] {
        self.0.map(Finite::get)
    }

    /// Numbers the code vouches for (see [`Finite::known`]).
    pub fn of(xs: [f64; N]) -> Self {
        Self(xs.map(Finite::known))
    }
}

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Fixed<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct List<T, const N: usize>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for List<T, N> {
            type Value = Fixed<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, "a list of {N} values")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut items = Vec::with_capacity(N);
                while let Some(item) = seq.next_element()? {
                    items.push(item);
                }
                let found = match items.len() {
                    1 => "has 1 entry".to_string(),
                    k => format!("has {k} entries"),
                };
                <[T; N]>::try_from(items)
                    .map(Fixed)
                    .map_err(|_| de::Error::custom(Invalid::shape(found).counting(N)))
            }
        }
        d.deserialize_seq(List(PhantomData))
    }
}

/// One value for all, or a list of them: `periods = 0.1` or `periods = [0.1, 0.2]`, a matrix
/// `x`, `[a, b, c]` or rows, an attitude `{ … }` or `[{ … }, …]`. A TOML list is the list form;
/// any other value (a number, a string, a table) is the single form.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum OneOrList<T> {
    /// A single value.
    One(T),
    /// A list, each entry with its span.
    List(Vec<At<T>>),
}

impl<T: JsonSchema> JsonSchema for OneOrList<T> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("OneOrList{}", T::schema_name()).into()
    }
    fn inline_schema() -> bool {
        true
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let one = generator.subschema_for::<T>();
        json_schema!({ "anyOf": [one.clone(), { "type": "array", "items": one }] })
    }
}

impl<T> OneOrList<T> {
    /// Every value: the one, or each of the list.
    pub fn values(&self) -> Vec<&T> {
        match self {
            OneOrList::One(x) => vec![x],
            OneOrList::List(list) => list.iter().map(|x| &**x).collect(),
        }
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrList<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ShapeVisitor::<OneOrList<T>>(PhantomData))
    }
}

/// A number, or another form: `delay = 0.1` or `delay = { min, max }`, `sigma = 1.5` or
/// `sigma = "square"`. A TOML integer or float is the number form.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum NumberOr<N, T> {
    /// A number.
    Number(N),
    /// The other form.
    Other(T),
}

impl<N: JsonSchema, T: JsonSchema> JsonSchema for NumberOr<N, T> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("{}Or{}", N::schema_name(), T::schema_name()).into()
    }
    fn inline_schema() -> bool {
        true
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let number = generator.subschema_for::<N>();
        let other = generator.subschema_for::<T>();
        json_schema!({ "anyOf": [number, other] })
    }
}

impl<'de, N: Deserialize<'de>, T: Deserialize<'de>> Deserialize<'de> for NumberOr<N, T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(ShapeVisitor::<NumberOr<N, T>>(PhantomData))
    }
}

/// A value with more than one form: which form each TOML type is read as.
trait Shape<'de>: Sized {
    /// A TOML integer or float.
    fn number<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error>;
    /// A TOML string or table.
    fn scalar_or_table<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error>;
    /// A TOML list.
    fn list<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error>;
}

impl<'de, T: Deserialize<'de>> Shape<'de> for OneOrList<T> {
    fn number<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        T::deserialize(d).map(OneOrList::One)
    }
    fn scalar_or_table<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        T::deserialize(d).map(OneOrList::One)
    }
    fn list<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Vec::deserialize(d).map(OneOrList::List)
    }
}

impl<'de, N: Deserialize<'de>, T: Deserialize<'de>> Shape<'de> for NumberOr<N, T> {
    fn number<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        N::deserialize(d).map(NumberOr::Number)
    }
    fn scalar_or_table<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        T::deserialize(d).map(NumberOr::Other)
    }
    fn list<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        T::deserialize(d).map(NumberOr::Other)
    }
}

/// Hands each TOML type to its form of `V`, keeping toml's spans inside it.
struct ShapeVisitor<V>(PhantomData<V>);

impl<'de, V: Shape<'de>> Visitor<'de> for ShapeVisitor<V> {
    type Value = V;
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("one of the forms docs/SCENARIOS.md gives for this key")
    }
    fn visit_f64<E: de::Error>(self, x: f64) -> Result<V, E> {
        V::number(x.into_deserializer())
    }
    fn visit_i64<E: de::Error>(self, x: i64) -> Result<V, E> {
        V::number(x.into_deserializer())
    }
    fn visit_u64<E: de::Error>(self, x: u64) -> Result<V, E> {
        V::number(x.into_deserializer())
    }
    fn visit_bool<E: de::Error>(self, b: bool) -> Result<V, E> {
        V::scalar_or_table(b.into_deserializer())
    }
    fn visit_str<E: de::Error>(self, s: &str) -> Result<V, E> {
        V::scalar_or_table(s.into_deserializer())
    }
    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<V, A::Error> {
        V::scalar_or_table(MapAccessDeserializer::new(map))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, seq: A) -> Result<V, A::Error> {
        V::list(SeqAccessDeserializer::new(seq))
    }
}

/// No fourth entry in an edge `[from, to, weight]` (reading one is the error).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct NoMore;

impl<'de> Deserialize<'de> for NoMore {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Refuse;
        impl Visitor<'_> for Refuse {
            type Value = NoMore;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("no fourth entry: an edge has exactly three entries [from, to, weight]")
            }
        }
        d.deserialize_any(Refuse)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize)]
    struct Doc {
        one: Option<At<Positive>>,
        list: Option<Vec<At<NonNegative>>>,
        shape: Option<At<OneOrList<Positive>>>,
        row: Option<At<Numbers<3>>>,
        count: Option<At<Count>>,
    }

    /// The span toml gives an error for `text`, and the error's first words.
    fn error_at(text: &str) -> (std::ops::Range<usize>, String) {
        let e = toml::from_str::<Doc>(text).expect_err("the value should be refused");
        (e.span().unwrap_or(0..0), e.message().to_string())
    }

    #[test]
    fn a_refused_value_is_reported_at_its_own_span_even_inside_a_list() {
        assert_eq!(error_at("one = -1.0").0, 6..10);
        assert_eq!(error_at("list = [1.0, -2.0]").0, 13..17);
        assert_eq!(error_at("shape = [1, 0]").0, 12..13);
        assert_eq!(error_at("shape = 0").0, 8..9);
        assert_eq!(error_at("row = [1.0, 2.0]").0, 6..16);
        assert_eq!(error_at("count = 0").0, 8..9);
    }

    #[test]
    fn good_values_read_as_their_numbers() {
        let text = "one = 2\nlist = [0]\nshape = [1.5, 2]\nrow = [1, 2, 3]\ncount = 4";
        let d: Doc = toml::from_str(text).unwrap();
        assert_eq!(d.list.unwrap()[0].get(), 0.0);
        assert_eq!(d.one.unwrap().get(), 2.0);
        assert!(matches!(d.shape.unwrap().into_inner(), OneOrList::List(l) if l.len() == 2));
        assert_eq!(d.row.unwrap().get(), [1.0, 2.0, 3.0]);
        assert_eq!(d.count.unwrap().get(), 4);
    }

    #[test]
    fn rules_refuse_what_they_say() {
        assert!(Positive::check(0.0).is_err() && Positive::check(1e-300).is_ok());
        assert!(NonNegative::check(-0.1).is_err() && NonNegative::check(0.0).is_ok());
        assert!(OpenUnit::check(1.0).is_err() && OpenUnit::check(0.5).is_ok());
        assert!(Fraction::check(1.0).is_err() && Fraction::check(0.0).is_ok());
        assert!(AboveHalf::check(0.5).is_err() && AboveHalf::check(0.51).is_ok());
        assert!(Probability::check(1.5).is_err() && Probability::check(1.0).is_ok());
        assert!(Finite::check(f64::INFINITY).is_err() && Finite::check(f64::NAN).is_err());
        assert!(EdgeWeight::check(0.0).is_err() && Positive::check(f64::INFINITY).is_err());
    }
}
