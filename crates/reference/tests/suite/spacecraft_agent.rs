//! The per-agent spacecraft core (`control::formation::SpacecraftAgent`) on a scenario fixture.

use control::formation::{SpacecraftAgent, SpacecraftSetup, integrate_xi, received_xi};
use control::spacecraft::{self, SpacecraftControl};
use control::virtual_structure::{self, CoordinationVector};
use laws::formation::Resolved as Formation;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

const NO_CONTROL: SpacecraftControl = SpacecraftControl {
    force: Vector3::new(0.0, 0.0, 0.0),
    torque: Vector3::new(0.0, 0.0, 0.0),
};

mod tests {
    use super::*;

    fn formation() -> Formation {
        let text = include_str!("../../../laws/tests/fixtures/valid/formation-full.toml");
        let s = laws::Scenario::from_toml_str(text, "formation-full.toml").unwrap();
        laws::formation::of(&s).unwrap().resolved().clone()
    }

    /// Spacecraft `i` of `f` at t = 0, plant step `dt`, control period `period_ticks` ticks.
    fn spacecraft(f: &Formation, i: usize, dt: f64, period_ticks: u64) -> SpacecraftAgent {
        let setup = SpacecraftSetup {
            params: f.vehicles[i],
            tracking: f.tracking[i],
            place: f.places[i],
            gains: f.gains,
            dt,
            period_ticks,
        };
        SpacecraftAgent::new(setup, f.initial[i], f.initial_state(i))
    }

    fn at(x: f64, yaw: f64) -> CoordinationVector {
        CoordinationVector::at_rest(
            Vector3::new(x, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            Vector3::repeat(1.0),
        )
    }

    #[test]
    fn a_period_of_ticks_ends_on_the_updates_next_xi_and_holds_before_the_first_update() {
        let f = formation();
        let mut agent = spacecraft(&f, 1, 0.1, 5);
        let x0 = *agent.xi();
        agent.step_plant();
        assert_eq!(*agent.xi(), x0, "no update yet: ξ held");
        assert_eq!(*agent.control(), NO_CONTROL);
        let update = agent.control_update(vec![(1.0, at(3.0, 0.1))], &f.patterns[0]);
        let mut seen = Vec::new();
        for _ in 0..5 {
            agent.step_plant();
            seen.push(*agent.xi());
        }
        assert_eq!(seen[4], update.next_xi, "the segment ends on next_xi");
        assert!(
            seen.windows(2).all(|w| w[0] != w[1]),
            "ξ moves at every tick"
        );
        agent.step_plant();
        assert_eq!(*agent.xi(), update.next_xi, "held after the segment");
        // the held control is the update's
        assert_eq!(*agent.control(), update.control);
    }

    #[test]
    fn integrate_xi_is_one_step_per_tick_normally_and_stays_stable_when_feedback_is_stiff() {
        let f = formation();
        let neighbour = at(1.0, 0.2);
        let refs = [(1.0, &neighbour)];
        let start = at(0.0, 0.0);
        let p = &f.patterns[0];
        let plain = integrate_xi(&start, &refs, p, 0.0, &f.gains, 0.1, 3);
        let mut xi = start;
        for value in &plain {
            xi = virtual_structure::step(&xi, &refs, p, 0.0, &f.gains, 0.1);
            assert_eq!(*value, xi);
        }
        // Γ = D_G + K_F e_T with a huge tracking error: one RK4 step of a whole period blows up,
        // the sub-stepped integration decays
        let mut stiff = f.gains;
        stiff.formation_feedback = Matrix3::identity() * 10.0;
        let mut moving = start;
        moving.angular_velocity = Vector3::new(0.0, 0.0, 0.01);
        moving.velocity = Vector3::new(0.1, 0.0, 0.0);
        let e_t = 100.0;
        let one = virtual_structure::step(&moving, &refs, p, e_t, &stiff, 0.6);
        assert!(
            one.velocity.norm() > 10.0 * moving.velocity.norm(),
            "{}",
            one.velocity
        );
        let sub = integrate_xi(&moving, &refs, p, e_t, &stiff, 0.1, 6);
        let end = sub.last().unwrap();
        assert!(
            end.velocity.norm() < 1e-3 * moving.velocity.norm(),
            "{}",
            end.velocity
        );
        assert!(end.angular_velocity.norm() < moving.angular_velocity.norm());
    }

    #[test]
    fn a_zero_quaternion_is_not_a_coordination_vector() {
        assert!(
            received_xi(&[0.0; 19]).is_none(),
            "a zero quaternion is not a coordination vector"
        );
    }

    #[test]
    fn the_snapshot_measures_goal_sync_and_tracking() {
        let f = formation();
        let mut agent = spacecraft(&f, 0, 0.1, 4);
        let p = f.patterns[0];
        let s = agent.snapshot_against(&p);
        let goal = f.initial[0].difference(&p.to_coordination_vector()).norm();
        assert_eq!(s.measures.goal_error, goal);
        assert_eq!(
            s.measures.sync_error, 0.0,
            "nothing compared before the first update"
        );
        let expected = spacecraft::tracking_error(
            &f.initial_state(0),
            &spacecraft::desired_state(&f.initial[0], &f.places[0]),
        );
        assert_eq!(s.measures.tracking_error, expected.squared_norm.sqrt());
        assert_eq!(s.sample.tracking_error, s.measures.tracking_error);
        assert_eq!(
            (
                s.sample.state.len(),
                s.sample.desired.len(),
                s.sample.controls.len()
            ),
            (13, 13, 6)
        );
        let n = at(2.0, 0.0);
        agent.control_update(vec![(1.0, n)], &p);
        let after = agent.snapshot_against(&p);
        assert_eq!(
            after.measures.sync_error,
            f.initial[0].difference(&n).norm()
        );
    }
}
