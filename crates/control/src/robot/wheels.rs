//! The low-level loop of the testbed robots (Sec. 5.3.1, Fig. 5.11): the tracker's `v^c, ω^c`
//! are converted by `K_1` to commanded left and right wheel voltages `V_l^c, V_r^c`, a PID loop
//! per wheel drives each motor so that its actual voltage `V^a` follows, and the actual voltages
//! are converted back by `K_2` to the robot's actual `v^a, ω^a`, which move the kinematic robot
//! (5.43).
//!
//! The text names the structure and nothing else: every number here (track width, `K_1`, the
//! motor's time constant, the PID gains, the voltage limit, the loop rate) is the project's
//! choice. Conversions: a wheel's rim speed is `v ∓ ω b/2` (left, right; `b` the track width)
//! and `V = K_1 · speed`; `K_2` is the exact inverse of `K_1`, so the loop holds `v^a = v^c`,
//! `ω^a = ω^c` in steady state. Each motor is first order, `τ_m V̇^a = u − V^a`, integrated
//! exactly over a step with `u` held; `u = k_p e + k_i ∫e + k_d ė` on `e = V^c − V^a`, clipped
//! to `±voltage_limit`, the integral frozen while `u` is clipped (anti-windup).

use crate::uav::VelocityCommand;

/// The parameters of the wheel loop of Fig. 5.11 (all the project's choice).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WheelLoop {
    /// Distance `b` between the wheels (m).
    pub track_width_m: f64,
    /// `K_1`: volts per m/s of wheel rim speed (`K_2 = 1/K_1`).
    pub volts_per_mps: f64,
    /// `τ_m` of each motor (s).
    pub time_constant_s: f64,
    /// Proportional gain (V/V).
    pub kp: f64,
    /// Integral gain (1/s).
    pub ki: f64,
    /// Derivative gain (s).
    pub kd: f64,
    /// `|u| ≤` this (V).
    pub voltage_limit_v: f64,
}

/// The state of the two wheel loops: `[left, right]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WheelState {
    /// `V_l^a, V_r^a` (V).
    pub actual_v: [f64; 2],
    /// `∫ e dt` per wheel (V·s).
    integral: [f64; 2],
    /// `e` at the previous step, none before the first.
    previous_error: Option<[f64; 2]>,
}

impl WheelLoop {
    /// `K_1`: `(v, ω)` to `[V_l, V_r]`.
    pub fn wheel_voltages(&self, c: VelocityCommand) -> [f64; 2] {
        let half = 0.5 * self.track_width_m * c.omega;
        [
            self.volts_per_mps * (c.v - half),
            self.volts_per_mps * (c.v + half),
        ]
    }

    /// `K_2`: `[V_l, V_r]` to `(v, ω)`.
    pub fn body_velocity(&self, volts: [f64; 2]) -> VelocityCommand {
        let [l, r] = volts.map(|v| v / self.volts_per_mps);
        VelocityCommand {
            v: 0.5 * (l + r),
            omega: (r - l) / self.track_width_m,
        }
    }

    /// The wheels turning at `(v, ω)`, their loops at rest there: the integral holds the
    /// voltage the motors need (none needed at rest, or without an integral term).
    pub fn state_at(&self, velocity: VelocityCommand) -> WheelState {
        let actual_v = self.wheel_voltages(velocity);
        let integral = if self.ki > 0.0 {
            actual_v.map(|v| v / self.ki)
        } else {
            [0.0; 2]
        };
        WheelState {
            actual_v,
            integral,
            previous_error: None,
        }
    }

    /// One step of `dt_s` of both loops towards `command`; returns the actual `(v^a, ω^a)` at the
    /// end of the step.
    ///
    /// ```
    /// use control::robot::WheelLoop;
    /// use control::uav::VelocityCommand;
    /// let wheels = WheelLoop { track_width_m: 0.3, volts_per_mps: 20.0, time_constant_s: 0.05,
    ///     kp: 1.0, ki: 20.0, kd: 0.0, voltage_limit_v: 12.0 };
    /// let mut state = wheels.state_at(VelocityCommand { v: 0.0, omega: 0.0 });
    /// let command = VelocityCommand { v: 0.2, omega: 1.0 };
    /// let mut actual = VelocityCommand { v: 0.0, omega: 0.0 };
    /// for _ in 0..300 { actual = wheels.step(&mut state, command, 0.01); }
    /// assert!((actual.v - 0.2).abs() < 1e-6 && (actual.omega - 1.0).abs() < 1e-6);
    /// ```
    pub fn step(
        &self,
        state: &mut WheelState,
        command: VelocityCommand,
        dt_s: f64,
    ) -> VelocityCommand {
        let target = self.wheel_voltages(command);
        let decay = (-dt_s / self.time_constant_s).exp();
        let mut error = [0.0; 2];
        for w in 0..2 {
            let e = target[w] - state.actual_v[w];
            error[w] = e;
            let rate = state.previous_error.map_or(0.0, |p| (e - p[w]) / dt_s);
            let integral = state.integral[w] + e * dt_s;
            let raw = self.kp * e + self.ki * integral + self.kd * rate;
            let u = raw.clamp(-self.voltage_limit_v, self.voltage_limit_v);
            if u == raw {
                state.integral[w] = integral;
            }
            state.actual_v[w] = u + (state.actual_v[w] - u) * decay;
        }
        state.previous_error = Some(error);
        self.body_velocity(state.actual_v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wheels() -> WheelLoop {
        WheelLoop {
            track_width_m: 0.3,
            volts_per_mps: 20.0,
            time_constant_s: 0.05,
            kp: 1.0,
            ki: 20.0,
            kd: 0.001,
            voltage_limit_v: 12.0,
        }
    }

    #[test]
    fn k2_inverts_k1() {
        let w = wheels();
        for (v, omega) in [(0.1, 0.0), (0.24, -2.0), (0.075, 1.3)] {
            let back = w.body_velocity(w.wheel_voltages(VelocityCommand { v, omega }));
            assert!((back.v - v).abs() < 1e-12 && (back.omega - omega).abs() < 1e-12);
        }
    }

    #[test]
    fn the_loop_lags_a_step_then_holds_it_without_error() {
        let w = wheels();
        let mut s = w.state_at(VelocityCommand { v: 0.1, omega: 0.0 });
        let command = VelocityCommand { v: 0.2, omega: 0.5 };
        // At rest at 0.1 m/s, the loop holds it.
        let held = w.step(&mut s.clone(), VelocityCommand { v: 0.1, omega: 0.0 }, 0.01);
        assert!(
            (held.v - 0.1).abs() < 1e-12 && held.omega.abs() < 1e-12,
            "{held:?}"
        );
        let first = w.step(&mut s, command, 0.01);
        // One step in, the wheels have moved towards the command but not reached it.
        assert!(first.v > 0.1 && first.v < 0.2, "{first:?}");
        assert!(first.omega > 0.0 && first.omega < 0.5, "{first:?}");
        let mut last = first;
        for _ in 0..500 {
            last = w.step(&mut s, command, 0.01);
        }
        assert!((last.v - 0.2).abs() < 1e-9 && (last.omega - 0.5).abs() < 1e-9);
    }

    #[test]
    fn the_voltage_limit_caps_the_wheel_speed() {
        let w = WheelLoop {
            voltage_limit_v: 2.0,
            ..wheels()
        };
        let mut s = w.state_at(VelocityCommand { v: 0.0, omega: 0.0 });
        let mut last = VelocityCommand { v: 0.0, omega: 0.0 };
        for _ in 0..1000 {
            last = w.step(
                &mut s,
                VelocityCommand {
                    v: 0.24,
                    omega: 0.0,
                },
                0.01,
            );
        }
        // 2 V is 0.1 m/s of rim speed: the command of 0.24 m/s is out of reach.
        assert!((last.v - 0.1).abs() < 1e-9, "{last:?}");
    }
}
