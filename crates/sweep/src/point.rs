//! A point's scenario — the base scenario's TOML table with the point's keys set — and its
//! identity, which names its run folder and decides whether it has run already.

use sha2::{Digest, Sha256};

use crate::grid::{Key, Point, cell_text};
use crate::{Mode, SweepError};

/// Sets the dotted `key` to `value` in `table`: the tables on the way are made when missing;
/// a key on the way that holds something other than a table is refused.
///
/// ```
/// let mut table: toml::Table = toml::from_str("[run]\nduration = 1.0\n").unwrap();
/// let key = sweep::Key::parse("topology.switching.dwell").unwrap();
/// sweep::point::set(&mut table, &key, toml::Value::Array(vec![0.5.into()])).unwrap();
/// assert_eq!(table["topology"]["switching"]["dwell"][0].as_float(), Some(0.5));
/// ```
pub fn set(table: &mut toml::Table, key: &Key, value: toml::Value) -> Result<(), SweepError> {
    let (last, path) = match key.segments().split_last() {
        Some(split) => split,
        // Invariant: `Key::parse` makes at least one segment.
        None => unreachable!("a key without segments"),
    };
    let mut here = table;
    for (depth, segment) in path.iter().enumerate() {
        let entry = here
            .entry(segment.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        here = match entry {
            toml::Value::Table(inner) => inner,
            other => {
                return Err(SweepError::NotATable {
                    key: key.to_string(),
                    at: key.segments()[..=depth].join("."),
                    holds: other.type_str(),
                });
            }
        };
    }
    here.insert(last.clone(), value);
    Ok(())
}

impl Point {
    /// `base` with this point's keys and seed set.
    pub fn table(&self, base: &toml::Table) -> Result<toml::Table, SweepError> {
        let mut table = base.clone();
        for (key, value) in &self.settings {
            set(&mut table, key, value.clone())?;
        }
        if let Some(seed) = self.seed {
            let key = Key::parse(Key::SEED)?;
            let seed = i64::try_from(seed).map_err(|_| SweepError::NoSeeds)?;
            set(&mut table, &key, toml::Value::Integer(seed))?;
        }
        Ok(table)
    }

    /// This point's scenario, parsed and validated: a value the scenario refuses is an error
    /// that names the point's settings and what is wrong, not a place in a generated file.
    pub fn scenario(&self, base: &toml::Table) -> Result<laws::Scenario, SweepError> {
        let table = self.table(base)?;
        let text = toml::to_string(&table).map_err(|e| SweepError::Invalid {
            point: self.label(),
            message: e.to_string(),
        })?;
        laws::Scenario::from_toml_str(&text, &self.label()).map_err(|e| SweepError::Invalid {
            point: self.label(),
            message: e.message,
        })
    }

    /// `links.dropout=0.2 consensus.gamma=1 run.seed=3`: the point as the user wrote it.
    pub fn label(&self) -> String {
        let mut parts: Vec<String> = self
            .settings
            .iter()
            .map(|(k, v)| format!("--set {k}={}", cell_text(v)))
            .collect();
        if let Some(seed) = self.seed {
            parts.push(format!("{}={seed}", Key::SEED));
        }
        parts.join(" ")
    }

    /// The name of the point's run folder: its settings, readable and safe as a file name
    /// (`links.dropout=0.2_run.seed=3`), then the first 16 hex digits of its [`identity`].
    pub fn folder_name(&self, identity: &str) -> String {
        let mut parts: Vec<String> = self
            .settings
            .iter()
            .map(|(k, v)| format!("{k}={}", cell_text(v)))
            .collect();
        if let Some(seed) = self.seed {
            parts.push(format!("seed={seed}"));
        }
        let readable: String = parts
            .join("_")
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || "._=,+-".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .take(MAX_READABLE)
            .collect();
        let short = &identity[..identity.len().min(16)];
        if readable.is_empty() {
            short.to_string()
        } else {
            format!("{readable}-{short}")
        }
    }
}

/// At most this many characters of a point's settings go into its folder's name.
const MAX_READABLE: usize = 96;

/// A point's identity: the SHA-256 (hex) of how it runs and its resolved scenario. Two points
/// with the same identity run the same run, so a run folder holding its identity's run is a
/// finished point; a changed base scenario or a build that resolves it differently is a new
/// point.
///
/// ```
/// let text = "name = \"two\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
/// let s = laws::Scenario::from_toml_str(text, "two.toml").unwrap();
/// let a = sweep::point::identity(sweep::Mode::Simulate, &s);
/// assert_eq!(a, sweep::point::identity(sweep::Mode::Simulate, &s.clone()));
/// assert_ne!(a, sweep::point::identity(sweep::Mode::Launch, &s));
/// ```
pub fn identity(mode: Mode, scenario: &laws::Scenario) -> String {
    let mut hash = Sha256::new();
    hash.update(mode.name().as_bytes());
    hash.update(b"\n");
    hash.update(scenario.to_resolved_toml().as_bytes());
    hash.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{Axis, Grid};

    const BASE: &str = "name = \"two\"\n[run]\nduration = 1.0\nseed = 9\n[links]\ndelay = 0.1\n[consensus]\ninitial = [0.0, 1.0]\n";

    fn base() -> toml::Table {
        toml::from_str(BASE).unwrap()
    }

    #[test]
    fn a_key_through_a_value_is_refused_naming_where() {
        let mut table = base();
        let key = Key::parse("links.delay.min").unwrap();
        let message = set(&mut table, &key, 0.1.into()).unwrap_err().to_string();
        assert!(
            message.contains("links.delay.min")
                && message.contains("links.delay is not a table")
                && message.contains("float"),
            "{message}"
        );
    }

    #[test]
    fn points_set_their_keys_and_seeds() {
        let grid = Grid::new(vec![Axis::parse("links.dropout=0,0.5").unwrap()], Some(2)).unwrap();
        let points = grid.points();
        let s = points[3].scenario(&base()).unwrap();
        assert_eq!(s.run.seed, 2);
        let link = control::links::LinkId { from: 0, to: 1 };
        assert_eq!(s.links.model(link).dropout, 0.5);
        assert_eq!(points[3].label(), "--set links.dropout=0.5 run.seed=2");
    }

    #[test]
    fn the_scenario_refuses_a_bad_value_naming_the_point_not_a_line() {
        let axis = Axis::parse("links.dropout=2").unwrap();
        let point = &Grid::new(vec![axis], None).unwrap().points()[0];
        let message = point.scenario(&base()).unwrap_err().to_string();
        assert!(message.contains("--set links.dropout=2"), "{message}");
        assert!(message.contains("dropout = 2"), "{message}");
        assert!(!message.contains(":1:"), "{message}");
        let axis = Axis::parse("links.dropotu=0.1").unwrap();
        let point = &Grid::new(vec![axis], None).unwrap().points()[0];
        let message = point.scenario(&base()).unwrap_err().to_string();
        assert!(message.contains("dropotu"), "{message}");
    }

    #[test]
    fn identity_follows_the_resolved_scenario_not_the_spelling() {
        let point = |text: &str| {
            let axis = Axis::parse(text).unwrap();
            Grid::new(vec![axis], None).unwrap().points().remove(0)
        };
        let id = |p: &Point| identity(Mode::Simulate, &p.scenario(&base()).unwrap());
        // 1 and 1.0 give the same scenario, hence the same run.
        assert_eq!(
            id(&point("consensus.gamma=1")),
            id(&point("consensus.gamma=1.0"))
        );
        assert_ne!(
            id(&point("consensus.gamma=1")),
            id(&point("consensus.gamma=2"))
        );
        let p = point("topology.switching.dwell=[0.2,1.0]");
        let name = p.folder_name(&"ab".repeat(32));
        assert_eq!(name, "topology.switching.dwell=_0.2,_1.0_-abababababababab");
    }
}
