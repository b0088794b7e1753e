//! [`At`]: a value and where it is written in the scenario file.

use std::borrow::Cow;
use std::ops::{Deref, DerefMut, Range};

use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// A value of the scenario file with the byte span it was read from, for the checks that need
/// other keys and must point at this one (a check of the value alone is its type's, and toml
/// already points at the value then).
///
/// Compares, serializes and describes itself (JSON Schema) as the bare value: a resolved
/// scenario written back and read again is equal to the first, wherever its values now stand.
/// A value that was not read from a file (a default) has the empty span `0..0`.
#[derive(Debug, Clone, Copy, Default)]
pub struct At<T> {
    span: (usize, usize),
    value: T,
}

impl<T> At<T> {
    /// `value` written at `span`.
    pub fn new(span: Range<usize>, value: T) -> Self {
        Self {
            span: (span.start, span.end),
            value,
        }
    }

    /// A value that no file gave (a default filled in).
    pub fn unwritten(value: T) -> Self {
        Self::new(0..0, value)
    }

    /// Where the value is written: a byte range of the file.
    pub fn span(&self) -> Range<usize> {
        self.span.0..self.span.1
    }

    /// The value, by move.
    pub fn into_inner(self) -> T {
        self.value
    }
}

impl<T> Deref for At<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.value
    }
}

impl<T> DerefMut for At<T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.value
    }
}

impl<T: PartialEq> PartialEq for At<T> {
    fn eq(&self, other: &Self) -> bool {
        self.value == other.value
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for At<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let spanned = toml::Spanned::<T>::deserialize(d)?;
        let span = spanned.span();
        Ok(Self::new(span, spanned.into_inner()))
    }
}

impl<T: Serialize> Serialize for At<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.value.serialize(s)
    }
}

impl<T: JsonSchema> JsonSchema for At<T> {
    fn inline_schema() -> bool {
        T::inline_schema()
    }
    fn schema_name() -> Cow<'static, str> {
        T::schema_name()
    }
    fn schema_id() -> Cow<'static, str> {
        T::schema_id()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        T::json_schema(generator)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize, Serialize, PartialEq)]
    struct Doc {
        x: At<f64>,
        list: Vec<At<i64>>,
    }

    #[test]
    fn values_keep_their_spans_and_compare_without_them() {
        let text = "x = 2.5\nlist = [1, 22]\n";
        let d: Doc = toml::from_str(text).unwrap();
        assert_eq!(&text[d.x.span()], "2.5");
        assert_eq!(&text[d.list[1].span()], "22");
        let written = toml::to_string(&d).unwrap();
        let again: Doc = toml::from_str(&written).unwrap();
        assert_eq!(again, d);
        assert_eq!(*again.x, 2.5);
        assert_eq!(At::unwritten(2.5).span(), 0..0);
    }
}
