//! Values that may be written in more than one shape (a number or a table, a number or a
//! list), deserialized by hand so that spans survive and errors say which shapes are allowed.

use std::fmt;

use serde::Deserialize;
use serde::de::value::{MapAccessDeserializer, SeqAccessDeserializer};
use serde::de::{self, Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use toml::Spanned;

/// `delay = 0.1` or `delay = { min = 0.05, max = 0.2 }` (seconds).
#[derive(Debug)]
pub(crate) enum RawDelay {
    /// A fixed delay.
    Fixed(f64),
    /// A uniform distribution.
    Range(RawDelayRange),
}

/// `{ min = …, max = … }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDelayRange {
    pub min: Spanned<f64>,
    pub max: Spanned<f64>,
}

impl<'de> Deserialize<'de> for RawDelay {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawDelay;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a delay in seconds, or { min = seconds, max = seconds }")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawDelay, E> {
                Ok(RawDelay::Fixed(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawDelay, E> {
                Ok(RawDelay::Fixed(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawDelay, E> {
                Ok(RawDelay::Fixed(v as f64))
            }
            fn visit_map<A: MapAccess<'de>>(self, m: A) -> Result<RawDelay, A::Error> {
                RawDelayRange::deserialize(MapAccessDeserializer::new(m)).map(RawDelay::Range)
            }
        }
        d.deserialize_any(V)
    }
}

/// A number, or a list of numbers: `periods = 0.1` or `periods = [0.1, 0.2]`; also one entry
/// of `initial` (a scalar ξ_i(0) or a row).
#[derive(Debug)]
pub(crate) enum RawNumOrList {
    /// One number.
    Num(f64),
    /// A list of numbers, each with its span.
    List(Vec<Spanned<f64>>),
}

impl<'de> Deserialize<'de> for RawNumOrList {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawNumOrList;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or a list of numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<RawNumOrList, E> {
                Ok(RawNumOrList::Num(v))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<RawNumOrList, E> {
                Ok(RawNumOrList::Num(v as f64))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<RawNumOrList, E> {
                Ok(RawNumOrList::Num(v as f64))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, s: A) -> Result<RawNumOrList, A::Error> {
                Vec::deserialize(SeqAccessDeserializer::new(s)).map(RawNumOrList::List)
            }
        }
        d.deserialize_any(V)
    }
}

/// One edge `[from, to, weight]` of an edge list, 1-based agents.
#[derive(Debug)]
pub(crate) struct RawEdge {
    pub from: Spanned<i64>,
    pub to: Spanned<i64>,
    pub weight: Spanned<f64>,
}

impl<'de> Deserialize<'de> for RawEdge {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawEdge;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an edge [from, to, weight]")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<RawEdge, A::Error> {
                let from = s
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(0, &self))?;
                let to = s
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(1, &self))?;
                let weight = s
                    .next_element()?
                    .ok_or_else(|| de::Error::invalid_length(2, &self))?;
                if s.next_element::<IgnoredAny>()?.is_some() {
                    return Err(de::Error::custom(
                        "an edge has exactly three entries: [from, to, weight]",
                    ));
                }
                Ok(RawEdge { from, to, weight })
            }
        }
        d.deserialize_seq(V)
    }
}
