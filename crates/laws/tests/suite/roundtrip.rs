//! Property: for any valid scenario, parsing `to_resolved_toml()` gives the same scenario.

use laws::Scenario;
use proptest::prelude::*;

/// A random valid scenario, as TOML text.
fn scenario_text() -> impl Strategy<Value = String> {
    (1usize..=12, 1usize..=3, any::<bool>(), any::<bool>(), 0u64..1_000_000, any::<bool>())
        .prop_flat_map(|(n, p, discrete, switching, seed, fixed_delay)| {
            let edges = proptest::collection::vec((1..=n, 1..=n, 0.01f64..5.0), 0..(2 * n));
            let sets = proptest::collection::vec(edges, 1..4);
            let initial = proptest::collection::vec(proptest::collection::vec(-10.0f64..10.0, p), n);
            let link = (0.0f64..=1.0, 0.0f64..0.1, 0.0f64..0.1, 0.0f64..0.05);
            (Just((n, p, discrete, switching, seed, fixed_delay)), sets, initial, link, 0.01f64..1.5)
        })
        .prop_map(|((n, p, discrete, switching, seed, fixed_delay), sets, initial, link, gamma)| {
            let graph = |edges: &Vec<(usize, usize, f64)>| {
                let mut seen = Vec::new();
                let list: Vec<String> = edges
                    .iter()
                    .filter(|(f, t, _)| f != t)
                    .filter(|(f, t, _)| {
                        let fresh = !seen.contains(&(*f, *t));
                        seen.push((*f, *t));
                        fresh
                    })
                    .map(|(f, t, w)| format!("[{f}, {t}, {w:?}]"))
                    .collect();
                format!("edges = [{}]", list.join(", "))
            };
            let topology = if switching {
                let gs: Vec<String> = sets.iter().map(|e| format!("{{ {} }}", graph(e))).collect();
                format!(
                    "agents = {n}\ngraphs = [{}]\nswitching = {{ mode = \"random\", dwell = [0.01, 0.05] }}\n",
                    gs.join(", ")
                )
            } else {
                format!("agents = {n}\n{}\n", graph(&sets[0]))
            };
            let rows: Vec<String> = initial.iter().map(|r| format!("{r:?}")).collect();
            let law = if discrete {
                "scheme = \"discrete\"\nself_weight = 0.5\n".to_string()
            } else {
                let input = (0..p).map(|k| format!("\"{k}*sin(t)/3\"")).collect::<Vec<_>>().join(", ");
                format!("gamma = {gamma:?}\ninput = [{input}]\n")
            };
            // Both forms of a delay: a number, or a uniform range.
            let delay = if fixed_delay {
                format!("{:?}", link.1)
            } else {
                format!("{{ min = {:?}, max = 0.2 }}", link.1)
            };
            format!(
                "name = \"prop\"\n[run]\ndt = 0.01\nduration = 1.0\nseed = {seed}\n\
                 [topology]\n{topology}\
                 [links]\ndropout = {:?}\ndelay = {delay}\njitter = {:?}\nnoise = {:?}\n\
                 [consensus]\n{law}initial = [{}]\n",
                link.0,
                link.2,
                link.3,
                rows.join(", ")
            )
        })
}

proptest! {
    #[test]
    fn resolved_toml_round_trips(text in scenario_text()) {
        let s = Scenario::from_toml_str(&text, "prop.toml").map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        let resolved = s.to_resolved_toml();
        let again = Scenario::from_toml_str(&resolved, "resolved.toml")
            .map_err(|e| TestCaseError::fail(format!("{e}\n{resolved}")))?;
        prop_assert_eq!(&again, &s);
        prop_assert_eq!(again.to_resolved_toml(), resolved, "writing again changed the text");
    }
}
