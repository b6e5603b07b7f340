//! Parameters of the rig (tray, table, sample rates) and of its sensors.

use serde::{Deserialize, Serialize};

use crate::Error;

/// The physical rig: tray, table, handles, physics and log rates.
///
/// Carrying configuration: the tray's long axis lies along world **y**; the
/// partners stand side by side at its two ends, both facing **+x** (toward
/// the middle goal). Partner 1 (`handles[0]`) holds the right handle
/// (`y = -handle_offset`), partner 2 the left one (`y = +handle_offset`). A
/// g1-vs-g3 conflict therefore stretches the tray along its axis, g3-vs-g1
/// compresses it.
///
/// Defaults: the paper's 2.1 kg wooden tray (section 3.1.1); its size, the
/// table and the rates are estimates (200 Hz logging as in the paper,
/// physics at 1 kHz).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RigParams {
    /// Tray mass, kg (paper: 2.1).
    pub tray_mass: f64,
    /// Tray size `[x (depth), y (length, handle to handle), z (thickness)]`, m.
    pub tray_size: [f64; 3],
    /// Distance of each handle (grasp point) from the tray centre along the
    /// tray axis, m; the handles are at `(0, ∓handle_offset, 0)` in the tray frame.
    pub handle_offset: f64,
    /// Height of the table top above the floor, m.
    pub table_height: f64,
    /// Table top size `[x, y]`, m.
    pub table_size: [f64; 2],
    /// Friction coefficient tray-table.
    pub friction: f64,
    /// Physics time step, s (1 ms).
    pub physics_dt: f64,
    /// Log (recording) rate, Hz (paper: 200). `1 / (physics_dt * log_rate)`
    /// must be an integer (the decimation factor).
    pub log_rate_hz: f64,
    /// Cut-off of the anti-alias low-pass applied before decimation, Hz
    /// (below the log Nyquist frequency).
    pub anti_alias_cutoff_hz: f64,
    /// Recording time kept after the tray has come to rest at a goal, s.
    pub hold_after_arrival: f64,
    /// Tray speed below which the tray counts as held still, m/s.
    pub rest_speed: f64,
    /// Speed above which the state counts as exploded, m/s.
    pub max_speed: f64,
    /// Force magnitude above which the state counts as exploded, N.
    pub max_force: f64,
}

impl Default for RigParams {
    fn default() -> Self {
        RigParams {
            tray_mass: 2.1,
            tray_size: [0.40, 0.60, 0.03],
            handle_offset: 0.33,
            table_height: 0.75,
            table_size: [0.8, 1.0],
            friction: 0.6,
            physics_dt: 0.001,
            log_rate_hz: 200.0,
            anti_alias_cutoff_hz: 60.0,
            hold_after_arrival: 0.75,
            rest_speed: 0.06,
            max_speed: 20.0,
            max_force: 5000.0,
        }
    }
}

impl RigParams {
    /// Decimation factor physics steps per log sample.
    #[must_use]
    pub fn decimation(&self) -> usize {
        (1.0 / (self.physics_dt * self.log_rate_hz)).round() as usize
    }

    /// Checks the fields; the error names the field.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field: &str, expected: &str, value: f64| {
            Err(Error::InvalidSpec {
                field: format!("rig.{field}"),
                message: format!("{value} is invalid: expected {expected}"),
            })
        };
        let pos = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(field, "a finite value > 0", v)
            }
        };
        pos("tray_mass", self.tray_mass)?;
        for (i, s) in self.tray_size.iter().enumerate() {
            pos(&format!("tray_size[{i}]"), *s)?;
        }
        pos("handle_offset", self.handle_offset)?;
        pos("table_height", self.table_height)?;
        pos("table_size[0]", self.table_size[0])?;
        pos("table_size[1]", self.table_size[1])?;
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return bad("friction", "a finite value >= 0", self.friction);
        }
        pos("physics_dt", self.physics_dt)?;
        pos("log_rate_hz", self.log_rate_hz)?;
        let ratio = 1.0 / (self.physics_dt * self.log_rate_hz);
        if (ratio - ratio.round()).abs() > 1e-6 || ratio.round() < 1.0 {
            return bad(
                "log_rate_hz",
                "a rate that divides the physics rate 1/physics_dt",
                self.log_rate_hz,
            );
        }
        if !(self.anti_alias_cutoff_hz > 0.0 && self.anti_alias_cutoff_hz < 0.5 * self.log_rate_hz)
        {
            return bad(
                "anti_alias_cutoff_hz",
                "a value in (0, log_rate_hz / 2)",
                self.anti_alias_cutoff_hz,
            );
        }
        if !(self.hold_after_arrival.is_finite() && self.hold_after_arrival >= 0.0) {
            return bad(
                "hold_after_arrival",
                "a finite value >= 0",
                self.hold_after_arrival,
            );
        }
        pos("rest_speed", self.rest_speed)?;
        pos("max_speed", self.max_speed)?;
        pos("max_force", self.max_force)?;
        Ok(())
    }
}

/// Sensor noise of the rig, as a real one has it.
///
/// Defaults (design card): ATI Mini45-class F/T sensors (sigma 0.02 N on x/y,
/// 0.05 N on z, drift ~0.2 N per 10 min, a residual offset after each tare),
/// optical motion capture (0.05-0.1 mm), a MEMS IMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorNoise {
    /// F/T white noise sigma per sensor axis `[x, y, z]`, N, at the log rate.
    pub force_sigma: [f64; 3],
    /// Sigma of the residual F/T offset left after taring, N (per axis, per trial).
    pub force_tare_sigma: f64,
    /// Sigma of the F/T drift rate, N/s (0.2 N per 10 min -> ~3.3e-4).
    pub force_drift_rate_sigma: f64,
    /// Motion-capture position noise sigma, m.
    pub mocap_sigma: f64,
    /// Cut-off of the 2nd-order Butterworth applied forward-backward to
    /// mocap positions before the central difference that gives velocity, Hz.
    pub velocity_cutoff_hz: f64,
    /// IMU accelerometer white noise sigma, m/s².
    pub imu_accel_sigma: f64,
    /// IMU accelerometer bias sigma (per axis, per trial), m/s².
    pub imu_accel_bias_sigma: f64,
    /// IMU gyro white noise sigma, rad/s.
    pub imu_gyro_sigma: f64,
    /// IMU gyro bias sigma (per axis, per trial), rad/s.
    pub imu_gyro_bias_sigma: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        SensorNoise {
            force_sigma: [0.02, 0.02, 0.05],
            force_tare_sigma: 0.05,
            force_drift_rate_sigma: 3.3e-4,
            mocap_sigma: 7.5e-5,
            velocity_cutoff_hz: 8.0,
            imu_accel_sigma: 0.03,
            imu_accel_bias_sigma: 0.02,
            imu_gyro_sigma: 0.005,
            imu_gyro_bias_sigma: 0.002,
        }
    }
}

impl SensorNoise {
    /// A noise-free rig (velocity filter kept).
    #[must_use]
    pub fn none() -> Self {
        SensorNoise {
            force_sigma: [0.0; 3],
            force_tare_sigma: 0.0,
            force_drift_rate_sigma: 0.0,
            mocap_sigma: 0.0,
            imu_accel_sigma: 0.0,
            imu_accel_bias_sigma: 0.0,
            imu_gyro_sigma: 0.0,
            imu_gyro_bias_sigma: 0.0,
            ..SensorNoise::default()
        }
    }

    /// Checks the fields; the error names the field.
    pub fn validate(&self, log_rate_hz: f64) -> Result<(), Error> {
        let fields = [
            ("force_sigma[0]", self.force_sigma[0]),
            ("force_sigma[1]", self.force_sigma[1]),
            ("force_sigma[2]", self.force_sigma[2]),
            ("force_tare_sigma", self.force_tare_sigma),
            ("force_drift_rate_sigma", self.force_drift_rate_sigma),
            ("mocap_sigma", self.mocap_sigma),
            ("imu_accel_sigma", self.imu_accel_sigma),
            ("imu_accel_bias_sigma", self.imu_accel_bias_sigma),
            ("imu_gyro_sigma", self.imu_gyro_sigma),
            ("imu_gyro_bias_sigma", self.imu_gyro_bias_sigma),
        ];
        for (field, v) in fields {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidSpec {
                    field: format!("noise.{field}"),
                    message: format!("{v} is invalid: expected a finite value >= 0"),
                });
            }
        }
        let c = self.velocity_cutoff_hz;
        if !(c > 0.0 && c < 0.5 * log_rate_hz) {
            return Err(Error::InvalidSpec {
                field: "noise.velocity_cutoff_hz".into(),
                message: format!("{c} is invalid: expected a value in (0, log_rate_hz / 2)"),
            });
        }
        Ok(())
    }
}
