//! The robot's parameters: admittance, limits, rates, sensing.

use serde::{Deserialize, Serialize};

use crate::Error;

/// Parameters of the robot partner. All SI units; horizontal axes are world
/// x and y (the robot's base walks in the plane), vertical is world z.
///
/// Defaults: an admittance tuned as the pHRI carrying literature does for a
/// light object (virtual mass 8 kg, damping 20 N s/m per horizontal axis,
/// e.g. Ikeura & Inooka 1995, Duchaine & Gosselin 2007 use 2-20 kg and
/// 10-80 N s/m), a 200 Hz outer control loop with a 5 ms sensing delay (F/T
/// sensor plus bus), a force limit of 60 N at the wrist and a speed limit of
/// 1.0 m/s (above the 0.8 m/s people walk with the tray, below the ISO/TS
/// 15066 collaborative speeds that would need a risk assessment).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RobotParams {
    /// Outer (admittance and controller) loop rate, Hz: 200 or 1000.
    pub control_rate_hz: f64,
    /// Delay of the F/T sensor and of the tray-motion readings the outer
    /// loop sees, s (a whole number of physics steps).
    pub sensing_delay: f64,
    /// Virtual mass per horizontal axis `[x, y]`, kg.
    pub virtual_mass: [f64; 2],
    /// Virtual damping per horizontal axis `[x, y]`, N s/m.
    pub virtual_damping: [f64; 2],
    /// Deadband on the felt horizontal force, N (sensor noise and the
    /// person's steady grasp do not make the robot drift).
    pub force_deadband: f64,
    /// Largest force the wrist applies on the tray (magnitude, 3-D), N.
    pub max_force: f64,
    /// Largest speed of the end-effector reference (horizontal), m/s.
    pub max_speed: f64,
    /// Largest wrist torque (magnitude), N m.
    pub max_torque: f64,
    /// Stiffness of the inner position servo of the arm (1 kHz) toward the
    /// admittance reference, N/m.
    pub servo_stiffness: f64,
    /// Damping of the inner servo, N s/m.
    pub servo_damping: f64,
    /// Wrist stiffness keeping the tray level about its long axis, N m/rad.
    pub wrist_stiffness: f64,
    /// Wrist damping, N m s/rad.
    pub wrist_damping: f64,
    /// Arm reach from the base in the horizontal plane, m: the base walks
    /// so that the end-effector reference stays within it.
    pub reach: f64,
    /// Base speed limit, m/s.
    pub base_max_speed: f64,
    /// Time constant with which the base follows the end-effector, s.
    pub base_lag: f64,
    /// Delay from the lift cue (or the beep) to the start of the robot's
    /// lift, s.
    pub lift_delay: f64,
    /// Lift height, m.
    pub lift_height: f64,
    /// Lift duration (minimum-jerk), s.
    pub lift_duration: f64,
    /// Mass of the tray the robot carries, kg (identified beforehand; used
    /// for the weight feed-forward and for estimating the partner's force).
    pub tray_mass: f64,
    /// Cut-off of the low-pass on the tray acceleration estimate, Hz.
    pub accel_cutoff_hz: f64,
    /// White-noise sigma of the wrist F/T sensor per axis, N.
    pub ft_noise_sigma: f64,
    /// Largest lead speed a controller may command, m/s.
    pub lead_speed: f64,
    /// Largest rate of change of the lead velocity, m/s².
    pub lead_accel: f64,
    /// Distance to the target within which the lead slows down, m.
    pub lead_slowdown: f64,
}

impl Default for RobotParams {
    fn default() -> Self {
        RobotParams {
            control_rate_hz: 200.0,
            sensing_delay: 0.005,
            virtual_mass: [8.0, 8.0],
            virtual_damping: [20.0, 20.0],
            force_deadband: 1.0,
            max_force: 60.0,
            max_speed: 1.0,
            max_torque: 5.0,
            servo_stiffness: 1500.0,
            servo_damping: 60.0,
            wrist_stiffness: 3.0,
            wrist_damping: 0.15,
            reach: 0.35,
            base_max_speed: 1.2,
            base_lag: 0.3,
            lift_delay: 0.3,
            lift_height: 0.15,
            lift_duration: 0.7,
            tray_mass: 2.1,
            accel_cutoff_hz: 10.0,
            ft_noise_sigma: 0.2,
            lead_speed: 0.8,
            lead_accel: 0.8,
            lead_slowdown: 0.6,
        }
    }
}

impl RobotParams {
    /// Checks every field against its range, and the rates against the
    /// physics step `dt`; the error names the field.
    pub fn validate(&self, dt: f64) -> Result<(), Error> {
        let bad = |field: &str, v: f64, expected: &str| {
            Err(Error::Param {
                field: format!("robot.{field}"),
                message: format!("{v} is invalid: expected {expected}"),
            })
        };
        let pos = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(field, v, "a finite value > 0")
            }
        };
        if !(self.control_rate_hz == 200.0 || self.control_rate_hz == 1000.0) {
            return bad("control_rate_hz", self.control_rate_hz, "200 or 1000 Hz");
        }
        let ratio = 1.0 / (dt * self.control_rate_hz);
        if (ratio - ratio.round()).abs() > 1e-6 || ratio.round() < 1.0 {
            return bad(
                "control_rate_hz",
                self.control_rate_hz,
                "a rate that divides the physics rate",
            );
        }
        if !(self.sensing_delay.is_finite() && (0.0..=0.2).contains(&self.sensing_delay)) {
            return bad("sensing_delay", self.sensing_delay, "0 ..= 0.2 s");
        }
        for a in 0..2 {
            pos(&format!("virtual_mass[{a}]"), self.virtual_mass[a])?;
            pos(&format!("virtual_damping[{a}]"), self.virtual_damping[a])?;
        }
        if !(self.force_deadband.is_finite() && self.force_deadband >= 0.0) {
            return bad("force_deadband", self.force_deadband, "a finite value >= 0");
        }
        pos("max_force", self.max_force)?;
        if self.max_force < 1.5 * 9.81 * self.tray_mass / 2.0 {
            return bad(
                "max_force",
                self.max_force,
                "at least 1.5 x half the tray's weight",
            );
        }
        pos("max_speed", self.max_speed)?;
        pos("max_torque", self.max_torque)?;
        pos("servo_stiffness", self.servo_stiffness)?;
        pos("servo_damping", self.servo_damping)?;
        pos("wrist_stiffness", self.wrist_stiffness)?;
        pos("wrist_damping", self.wrist_damping)?;
        pos("reach", self.reach)?;
        pos("base_max_speed", self.base_max_speed)?;
        pos("base_lag", self.base_lag)?;
        if !(self.lift_delay.is_finite() && self.lift_delay >= 0.0) {
            return bad("lift_delay", self.lift_delay, "a finite value >= 0");
        }
        pos("lift_height", self.lift_height)?;
        pos("lift_duration", self.lift_duration)?;
        pos("tray_mass", self.tray_mass)?;
        pos("accel_cutoff_hz", self.accel_cutoff_hz)?;
        if !(self.ft_noise_sigma.is_finite() && self.ft_noise_sigma >= 0.0) {
            return bad("ft_noise_sigma", self.ft_noise_sigma, "a finite value >= 0");
        }
        pos("lead_speed", self.lead_speed)?;
        if self.lead_speed > self.max_speed {
            return bad("lead_speed", self.lead_speed, "at most max_speed");
        }
        pos("lead_accel", self.lead_accel)?;
        pos("lead_slowdown", self.lead_slowdown)?;
        Ok(())
    }

    /// Physics steps per control period for a physics step `dt`.
    #[must_use]
    pub fn period_steps(&self, dt: f64) -> usize {
        (1.0 / (dt * self.control_rate_hz)).round().max(1.0) as usize
    }

    /// The sensing delay in physics steps.
    #[must_use]
    pub fn delay_steps(&self, dt: f64) -> usize {
        (self.sensing_delay / dt).round() as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_bad_fields_are_named() {
        RobotParams::default().validate(0.001).unwrap();
        let p = RobotParams {
            control_rate_hz: 300.0,
            ..RobotParams::default()
        };
        let e = p.validate(0.001).unwrap_err().to_string();
        assert!(e.contains("robot.control_rate_hz"), "{e}");
        let p = RobotParams {
            virtual_damping: [20.0, -1.0],
            ..RobotParams::default()
        };
        let e = p.validate(0.001).unwrap_err().to_string();
        assert!(e.contains("robot.virtual_damping[1]"), "{e}");
        let p = RobotParams {
            lead_speed: 2.0,
            ..RobotParams::default()
        };
        assert!(p.validate(0.001).is_err());
        assert_eq!(RobotParams::default().period_steps(0.001), 5);
        assert_eq!(RobotParams::default().delay_steps(0.001), 5);
    }
}
