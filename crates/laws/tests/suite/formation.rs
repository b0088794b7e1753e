//! The spacecraft formation's tables resolved (defaults, inheritance, the rise-time design,
//! the supervisor in ticks), its agents built, and its part of the run folder on a run driven
//! here tick by tick (every agent hears its ring neighbours' current ξ; the reception rules of
//! a real run are the simulator's, tested with it).

use std::cell::RefCell;

use control::law::{Heard, Step};
use control::spacecraft::GyroscopicTerm;
use control::virtual_structure::XI_LEN;
use laws::formation::{self, FormationLaw};
use laws::{AnyLaw, Body, Compared, LawSpec, Processes, RunView, Scenario};
use nalgebra::{Matrix3, Vector3};
use rundata::{Collect, Event, EventKind, Figure, Sample};
use scenario::FormationCase;
use wire::AgentId;

fn fixture(name: &str) -> Scenario {
    let path = format!("{}/tests/fixtures/valid/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    Scenario::from_toml_str(&text, name).unwrap_or_else(|e| panic!("{e}"))
}

fn law(s: &Scenario) -> &FormationLaw {
    formation::of(s).expect("a formation")
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn the_least_formation_takes_its_agents_from_its_places_and_designs_its_gains() {
    let s = fixture("formation-minimal.toml");
    let f = law(&s).resolved();
    assert_eq!((s.topology.agents(), f.agents()), (3, 3));
    // rise time 10 s: ω_n = 0.18, k₂ = ω_n², k₁ = 2ω_n (ζ = 1)
    let t = &f.tracking[2];
    assert!(close(t.position_stiffness[(1, 1)], 0.18 * 0.18));
    assert!(close(t.rate_damping[(0, 0)], 0.36) && t.rate_damping[(0, 1)] == 0.0);
    assert_eq!(t.gyroscopic, GyroscopicTerm::AsPrinted);
    // rise time 20 s for the goal gains; the rest at their defaults
    let g = &f.gains;
    assert!(close(g.goal_stiffness[(2, 2)], 0.09 * 0.09) && close(g.goal_damping[(0, 0)], 0.18));
    assert_eq!(
        (g.virtual_mass, g.virtual_inertia),
        (1.0, Matrix3::identity())
    );
    assert_eq!(g.formation_feedback, Matrix3::zeros());
    assert_eq!(f.vehicles[1].inertia, Matrix3::identity() * 20.0);
    assert!(!f.is_saturated() && f.case() == FormationCase::One);
    // one position error for all; the spacecraft start at rest off their place-holders by it
    let x = f.initial_state(1);
    assert_eq!(x.velocity, Vector3::zeros());
    assert_eq!(
        x.position,
        f.places[1].position + Vector3::new(1.0, 0.0, 0.0)
    );
    // the supervisor's defaults: every 10 ticks, 10 ticks ahead, no hold, thresholds 0.1
    let c = law(&s).sequencer().unwrap();
    assert_eq!(
        (
            c.patterns,
            c.check_every_ticks,
            c.lookahead_ticks,
            c.hold_ticks
        ),
        (1, 10, 10, 0)
    );
    assert_eq!(c.thresholds.goal, 0.1);
    let m = s.law.spec().measures();
    assert_eq!(m, scenario::Measures::Formation);
}

#[test]
fn overrides_inherit_what_they_do_not_give_and_patterns_the_previous_pattern() {
    let s = fixture("formation-full.toml");
    let f = law(&s).resolved();
    let masses: Vec<f64> = f.vehicles.iter().map(|v| v.mass).collect();
    assert_eq!(masses, [1500.0, 150.0, 150.0, 150.0]);
    assert_eq!(f.vehicles[0].force_limit, Some(Vector3::repeat(2.0)));
    assert_eq!(f.vehicles[2].force_limit, Some(Vector3::repeat(1.0)));
    assert_eq!(f.vehicles[3].torque_limit.unwrap().z, 0.0002);
    // agent 1: its own k_q and K_ω over [vehicle.tracking]'s K_r and K_v
    let t1 = &f.tracking[0];
    assert_eq!(t1.attitude_stiffness, 5.0);
    assert_eq!(t1.rate_damping, Matrix3::identity() * 60.0);
    assert_eq!(t1.position_stiffness, Matrix3::identity() * 0.01);
    assert_eq!(t1.velocity_damping[(2, 2)], 0.25);
    // agent 3: its own design (30 s, ζ = 0.8) over every given gain; the gyroscopic term kept
    let w = 1.8 / 30.0;
    let t3 = &f.tracking[2];
    assert!(close(t3.position_stiffness[(0, 0)], w * w));
    assert!(close(t3.velocity_damping[(0, 0)], 2.0 * 0.8 * w));
    assert_eq!(t3.gyroscopic, GyroscopicTerm::Exact);
    assert_eq!(f.tracking[1].rate_damping[(2, 2)], 8.0);
    // patterns: each takes the parts it does not give from the one before
    let p = &f.patterns;
    assert_eq!(p.len(), 3);
    assert_eq!(p[1].attitude, p[0].attitude);
    assert_eq!(p[1].expansion, Vector3::new(1.1, 1.1, 1.0));
    assert_eq!(p[2].expansion, p[1].expansion);
    assert_eq!(p[2].position, Vector3::new(10.0, 0.0, 0.0));
    let c = f.sequencer;
    assert_eq!(
        (c.check_every_ticks, c.lookahead_ticks, c.hold_ticks),
        (10, 5, 50)
    );
    assert_eq!(f.case(), FormationCase::Three);
}

#[test]
fn the_resolved_toml_states_the_defaults_that_depend_on_the_rest() {
    let s = fixture("formation-minimal.toml");
    let text = s.to_resolved_toml();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let sequencer = &table["sequencer"];
    assert_eq!(sequencer["check_every"].as_float(), Some(1.0));
    assert_eq!(sequencer["lookahead"].as_float(), Some(1.0));
    assert_eq!(
        table["vehicle"]["tracking"]["damping_ratio"].as_float(),
        Some(1.0)
    );
    assert_eq!(
        table["vehicle"]["tracking"]["gyroscopic"].as_str(),
        Some("as-printed")
    );
    // derived values are not written: the designed gains stay a rise time
    assert!(table["formation"]["gains"].get("goal_stiffness").is_none());
}

#[test]
fn the_cases_derived_for_the_claims_are_the_scenarios_their_tables_say() {
    let s = fixture("formation-full.toml");
    let mut derived = s.clone();
    let AnyLaw::Formation(f) = &mut derived.law else {
        panic!("a formation")
    };
    f.remove_limits();
    f.set_formation_feedback(Matrix3::from_diagonal(&Vector3::new(0.0, 0.5, 2.0)));
    assert_eq!(f.resolved().case(), FormationCase::Four);
    let again = Scenario::from_toml_str(&derived.to_resolved_toml(), "derived.toml").unwrap();
    assert_eq!(again, derived, "the tables and what they resolve to agree");
}

#[test]
fn its_agents_are_spacecraft_publishing_coordination_vectors() {
    let s = fixture("formation-full.toml");
    let spec = s.law.spec();
    assert_eq!(spec.processes(), Processes::Agents { state_len: XI_LEN });
    assert_eq!(
        (spec.body(), spec.compared()),
        (Some(Body::Spacecraft), Compared::Position(3))
    );
    let columns = spec.columns(&s);
    assert_eq!(columns.len(), 19 + 13 + 13 + 6 + 3);
    assert_eq!(
        (columns[0].as_str(), columns[21].as_str()),
        ("xi_r_F_x", "state_r_z")
    );
    assert_eq!(columns.last().map(String::as_str), Some("sync_error"));
    for agent in AgentId::all(4) {
        let law = laws::build_law(&s, agent, None).unwrap();
        assert_eq!(law.state().len(), XI_LEN);
        let bad = rules::Resumed {
            xi: law.state(),
            vehicle_state: None,
        };
        let e = laws::build_law(&s, agent, Some(bad)).err().unwrap();
        assert!(e.to_string().contains("13-number state"), "{e}");
    }
}

#[test]
fn claims_about_other_subjects_or_cases_the_formation_cannot_derive_are_refused() {
    let s = fixture("formation-minimal.toml");
    let spec = s.law.spec();
    assert!(
        spec.check_claim(scenario::ClaimId::Fig46Synchronised)
            .is_ok()
    );
    let why = spec
        .check_claim(scenario::ClaimId::Fig44LargeGammaStops)
        .unwrap_err();
    assert!(why.contains("[virtual_structure]"), "{why}");
    let why = spec
        .check_claim(scenario::ClaimId::Fig49TauZSaturationMitigated)
        .unwrap_err();
    assert!(why.contains("names spacecraft #1–#9"), "{why}");
}

/// The run of `s`, every agent hearing its in-neighbours' current ξ at its updates.
fn drive(s: &Scenario) -> Collect {
    let n = s.topology.agents();
    let schedule = rules::Schedule::of(s);
    let graph = &s.topology.graphs()[0];
    let mut agents: Vec<_> = AgentId::all(n)
        .map(|a| laws::build_law(s, a, None).unwrap())
        .collect();
    let mut out = Collect::default();
    out.events.push(Event {
        time: 0.0,
        tick: 0,
        kind: EventKind::PatternStart { index: 1 },
    });
    for k in 0..=schedule.ticks() {
        let time = schedule.time(k);
        let states: Vec<Vec<f64>> = agents.iter().map(|a| a.state().to_vec()).collect();
        for (i, law) in agents.iter_mut().enumerate() {
            let agent = AgentId::from_index(i);
            let snapshot = law.snapshot(0);
            out.samples.push(Sample {
                agent,
                tick: k,
                time,
                xi: snapshot.xi,
                vehicle: snapshot.vehicle,
            });
            if k < schedule.ticks() && schedule.updates_at(agent, k) {
                let heard: Vec<Heard<'_>> = graph
                    .in_neighbours(i)
                    .iter()
                    .map(|e| Heard {
                        sender: AgentId::from_index(e.from),
                        weight: e.weight,
                        value: &states[e.from],
                    })
                    .collect();
                let step = Step {
                    tick: k,
                    time,
                    h: schedule.step_secs(agent),
                    pattern: 0,
                };
                law.update(&step, &heard);
            }
        }
        agents.iter_mut().for_each(|a| a.advance());
    }
    out
}

const SATURATED: &str = "name = \"trio\"\n[run]\ndt = 0.1\nduration = 20\n[vehicle]\nmodel = \"spacecraft\"\nmass = 10\ninertia = 2\nforce_limit = 0.02\ntorque_limit = 0.001\n[vehicle.tracking]\nrise_time = 5\n[formation]\nplaces = [[0, 0, 10], [10, 0, 0], [-10, 0, 0]]\nposition_errors = [0.5, 0, 0]\n[formation.gains]\nrise_time = 10\nsync_stiffness = 0.03\nsync_damping = 0.1\n[[pattern]]\nattitude = { axis = [0, 0, 1], angle_deg = 20 }\n[expect]\npatterns_completed = 1\ntracking_within = 10\n[claims]\nheld = [\"fig-4.6-cases-1-and-2-identical\", \"fig-4.6-synchronised\"]\n";

#[test]
fn a_run_folder_has_the_formation_block_its_checks_figures_and_derived_cases() {
    let s = Scenario::from_toml_str(SATURATED, "trio.toml").unwrap_or_else(|e| panic!("{e}"));
    let run = drive(&s);
    let asked = RefCell::new(Vec::new());
    let simulate = |derived: &Scenario| {
        let f = formation::of(derived).unwrap().resolved();
        asked.borrow_mut().push((derived.name.clone(), f.case()));
        Ok(drive(derived))
    };
    let alive = [true; 3];
    let view = RunView {
        scenario: &s,
        samples: &run.samples,
        events: &run.events,
        alive: &alive,
        simulate: &simulate,
    };
    let report = s.law.spec().report(&view);
    let (key, block) = &report.blocks[0];
    assert_eq!(*key, "formation");
    assert_eq!(
        (
            block["patterns_total"].as_u64(),
            block["patterns_completed"].as_u64()
        ),
        (Some(1), Some(0))
    );
    assert_eq!(block["saturated"], true);
    assert_eq!(block["vehicles"].as_array().unwrap().len(), 3);
    assert!(
        block.get("relative").is_none(),
        "Fig. 4.8 needs nine spacecraft"
    );
    // saturated, the spacecraft lag behind the turning structure: the error grows past the
    // initial 0.5 m; the block's largest is its largest spacecraft's
    let max = block["max_position_error_m"].as_f64().unwrap();
    let largest = block["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["max_position_error_m"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(max > 0.5 && max == largest, "{max} {largest}");
    let checks: Vec<(&str, bool)> = report
        .checks
        .iter()
        .map(|c| (c.name.as_str(), c.passed))
        .collect();
    // The formation's own keys, then a check per claim the file lists (the law's).
    assert_eq!(
        checks,
        [
            ("patterns_completed", false),
            ("tracking_within", true),
            ("claim:fig-4.6-cases-1-and-2-identical", true),
            ("claim:fig-4.6-synchronised", true)
        ]
    );
    let files: Vec<&str> = report.figures.iter().map(Figure::file).collect();
    assert_eq!(
        files,
        [
            "coordination-error.png",
            "tracking-errors.png",
            "control-effort.png",
            "trajectories.png"
        ]
    );
    assert!(
        report.lines[0].starts_with("  patterns completed: 0 of 1;"),
        "{}",
        report.lines[0]
    );
    // case 2 is compared with case 1, its scenario without limits: simulated once, and the
    // coordination vectors do not feel the saturation without formation feedback
    assert_eq!(
        *asked.borrow(),
        [("trio-as-case-1".to_string(), FormationCase::One)]
    );
    let identical = &report.claims[0];
    assert_eq!(identical.id, "fig-4.6-cases-1-and-2-identical");
    assert!(identical.holds && identical.as_expected(), "{identical:?}");
    assert_eq!(report.claims[1].id, "fig-4.6-synchronised");
    // without limits, the largest error is the initial one, and it decays
    let mut free = s.clone();
    let AnyLaw::Formation(f) = &mut free.law else {
        panic!("a formation")
    };
    f.remove_limits();
    let run = drive(&free);
    let view = RunView {
        scenario: &free,
        samples: &run.samples,
        events: &run.events,
        ..view
    };
    let d = formation::summary(&view, law(&free).resolved())
        .details
        .unwrap();
    assert!(
        close(d.max_position_error_m, 0.5),
        "{}",
        d.max_position_error_m
    );
    assert!(
        d.final_position_error_m < 0.1 * d.max_position_error_m,
        "{d:?}"
    );
}

#[test]
fn a_claim_whose_cases_cannot_be_simulated_does_not_hold_and_says_why() {
    let s = Scenario::from_toml_str(SATURATED, "trio.toml").unwrap();
    let run = drive(&s);
    let simulate = |_: &Scenario| Err("no simulator here".to_string());
    let view = RunView {
        scenario: &s,
        samples: &run.samples,
        events: &run.events,
        alive: &[true; 3],
        simulate: &simulate,
    };
    let claims = s.law.spec().report(&view).claims;
    assert!(!claims[0].holds && !claims[0].as_expected());
    assert!(
        claims[0].statement.contains("no simulator here"),
        "{}",
        claims[0].statement
    );
}
