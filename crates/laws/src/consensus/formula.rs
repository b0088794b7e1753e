//! Formulas of time `t` written in a scenario, such as the common input u(t) of (3.7).

use std::fmt;

use exmex::prelude::*;

/// Why a formula was rejected.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum FormulaError {
    /// The text is not an expression exmex understands.
    #[error(
        "\"{formula}\" does not parse ({reason}): expected an expression of t such as \"abs(sin(t))/5\""
    )]
    Syntax {
        /// The formula as written.
        formula: String,
        /// The parser's explanation.
        reason: String,
    },
    /// The expression uses a variable other than `t`.
    #[error(
        "\"{formula}\" uses the variable `{variable}`: the only variable allowed is `t` (time in seconds)"
    )]
    UnknownVariable {
        /// The formula as written.
        formula: String,
        /// The first variable that is not `t`.
        variable: String,
    },
}

/// A validated formula of the time `t` in seconds, keeping its source text.
///
/// Formulas use exmex's float operators: `+ - * / ^`, `abs sin cos tan exp ln log sqrt …` and
/// the constants `PI` and `E`. The only variable is `t`; a formula may also be constant.
///
/// ```
/// use laws::consensus::Formula;
/// let u = Formula::parse("abs(sin(t))/5").unwrap();
/// assert_eq!(u.source(), "abs(sin(t))/5");
/// assert!((u.eval(-std::f64::consts::FRAC_PI_2) - 0.2).abs() < 1e-15);
/// assert!(Formula::parse("x + 1").is_err());
/// ```
#[derive(Clone)]
pub struct Formula {
    source: String,
    expr: FlatEx<f64>,
    uses_t: bool,
}

impl Formula {
    /// Parses `source`, accepting only the variable `t`.
    pub fn parse(source: &str) -> Result<Self, FormulaError> {
        let expr = FlatEx::<f64>::parse(source).map_err(|e| FormulaError::Syntax {
            formula: source.to_string(),
            reason: e.to_string(),
        })?;
        if let Some(variable) = expr.var_names().iter().find(|v| v.as_str() != "t") {
            return Err(FormulaError::UnknownVariable {
                formula: source.to_string(),
                variable: variable.clone(),
            });
        }
        let uses_t = !expr.var_names().is_empty();
        Ok(Self {
            source: source.to_string(),
            expr,
            uses_t,
        })
    }

    /// The value at time `t` seconds. Non-finite where the formula is (e.g. `1/t` at 0).
    pub fn eval(&self, t: f64) -> f64 {
        let vars: &[f64] = if self.uses_t { &[t] } else { &[] };
        // Invariant: the formula has exactly the variables passed (none, or `t`), so exmex's
        // only evaluation error, a wrong number of variables, cannot occur; NaN would be
        // rejected downstream as a non-finite value.
        self.expr.eval(vars).unwrap_or(f64::NAN)
    }

    /// The formula as written in the scenario.
    pub fn source(&self) -> &str {
        &self.source
    }
}

impl fmt::Debug for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_tuple("Formula").field(&self.source).finish()
    }
}

impl fmt::Display for Formula {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.source)
    }
}

impl serde::Serialize for Formula {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.source)
    }
}

impl<'de> serde::Deserialize<'de> for Formula {
    /// A formula written as a string; one that does not parse or names another variable is
    /// refused where it is written.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        // Refused inside the visitor, so that toml points at the formula itself.
        struct Text;
        impl serde::de::Visitor<'_> for Text {
            type Value = Formula;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a formula of t, as a string")
            }
            fn visit_str<E: serde::de::Error>(self, source: &str) -> Result<Formula, E> {
                Formula::parse(source)
                    .map_err(|e| E::custom(scenario::Invalid::shape(format!("formula {e}"))))
            }
        }
        d.deserialize_str(Text)
    }
}

impl schemars::JsonSchema for Formula {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Formula".into()
    }
    fn json_schema(_: &mut schemars::SchemaGenerator) -> schemars::Schema {
        schemars::json_schema!({
            "type": "string",
            "description": "A formula of the time t in seconds, such as \"abs(sin(t))/5\": + - * / ^, abs sin cos tan exp ln log sqrt, PI and E."
        })
    }
}

impl PartialEq for Formula {
    /// Two formulas are equal when they were written the same way.
    fn eq(&self, other: &Self) -> bool {
        self.source == other.source
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_the_inputs_of_fig_3_8() {
        let tau = Formula::parse("abs(sin(t))/5").unwrap();
        let s = Formula::parse("abs(cos(t))/4").unwrap();
        for t in [0.0, 0.3, 1.7, 4.0, 39.9] {
            assert!((tau.eval(t) - t.sin().abs() / 5.0).abs() < 1e-15);
            assert!((s.eval(t) - t.cos().abs() / 4.0).abs() < 1e-15);
        }
    }

    #[test]
    fn constants_and_powers_work_without_t() {
        let c = Formula::parse("2^3 + PI").unwrap();
        assert!((c.eval(123.0) - (8.0 + std::f64::consts::PI)).abs() < 1e-12);
    }

    #[test]
    fn bad_formulas_say_why() {
        let e = Formula::parse("abs(sin(t)").unwrap_err();
        assert!(matches!(e, FormulaError::Syntax { .. }), "{e}");
        let e = Formula::parse("t + y").unwrap_err();
        assert_eq!(
            e.to_string(),
            "\"t + y\" uses the variable `y`: the only variable allowed is `t` (time in seconds)"
        );
    }

    #[test]
    fn formulas_can_be_shared_between_threads() {
        fn assert_send_sync<T: Send + Sync + Clone + fmt::Debug>() {}
        assert_send_sync::<Formula>();
    }
}
