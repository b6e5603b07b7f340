//! The specification of one simulated trial.

use recording::{Goal, GoalConfig, Importance};
use serde::{Deserialize, Serialize};

use crate::{Error, RigParams, SensorNoise};

/// Everything needed to simulate one trial (interaction), deterministically.
///
/// World frame: z up; the tray starts centred at [`StartPose::position`] on
/// the table, the dyad facing [`StartPose::heading_deg`] (by default the
/// origin and +x, toward the middle goal of the paper's layout). See
/// [`RigParams`] for the carrying configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSpec {
    /// Trial identifier, unique in a dataset.
    pub id: String,
    /// Index of the trial in its study, from 0.
    pub index: usize,
    /// Dyad identifier.
    pub dyad: String,
    /// The goals, world frame (tray-centre positions to reach).
    pub goals: Vec<Goal>,
    /// Goal configuration of partner 1 and 2.
    pub partners: [GoalConfig; 2],
    /// Traits of partner 1 and 2.
    pub traits: [agents::PartnerTraits; 2],
    /// The rig.
    #[serde(default)]
    pub rig: RigParams,
    /// Sensor noise.
    #[serde(default)]
    pub noise: SensorNoise,
    /// Time of the start beep, s from the start of the recording.
    pub beep_time: f64,
    /// Time limit, s; a trial that reaches it is kept and flagged `timed_out`.
    pub max_duration: f64,
    /// Arrival radius around a goal (tray centre), m.
    pub arrival_radius: f64,
    /// Multiplier of both partners' gait amplitudes (1.0 = default).
    pub gait_scale: f64,
    /// Multiplier of both partners' grasp-force drift and per-trial offset
    /// spread (1.0 = default).
    pub grasp_drift_scale: f64,
    /// Probability that the two partners' gaits lock (same step frequency,
    /// small phase difference) in this trial (lit: 40-70 %, Lanini 2017).
    #[serde(default = "default_gait_lock")]
    pub gait_lock_probability: f64,
    /// The trial protocol (when the tray is lifted relative to the beep).
    #[serde(default)]
    pub protocol: Protocol,
    /// Where the tray starts and which way the dyad faces (default: the
    /// origin, facing +x).
    #[serde(default)]
    pub start: StartPose,
    /// The seed of every random draw of the trial.
    pub seed: u64,
}

/// Largest start heading the partner model supports, degrees (see
/// [`TrialSpec::validate`]).
pub const MAX_HEADING_DEG: f64 = 80.0;

/// The start of a trial: the table, the tray on it and the dyad facing
/// `heading_deg`. Table and tray are turned together about the vertical
/// through `position`; the partners stand at the tray's ends, so they face
/// the heading too.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StartPose {
    /// Tray centre (and table centre), world frame, m.
    pub position: [f64; 2],
    /// Direction the dyad faces, degrees from +x, positive to the left
    /// (counter-clockwise seen from above).
    pub heading_deg: f64,
}

impl StartPose {
    /// Heading as a unit vector `[cos, sin]`.
    #[must_use]
    pub fn forward(&self) -> [f64; 2] {
        let r = self.heading_deg.to_radians();
        [r.cos(), r.sin()]
    }

    /// The world point at `distance` m from the start, `angle_deg` from the
    /// heading (positive to the left).
    #[must_use]
    pub fn ahead(&self, distance: f64, angle_deg: f64) -> [f64; 2] {
        let r = (self.heading_deg + angle_deg).to_radians();
        [
            self.position[0] + distance * r.cos(),
            self.position[1] + distance * r.sin(),
        ]
    }

    /// `true` for the origin facing +x (the rig is then built exactly as
    /// before start poses existed: same bytes).
    #[must_use]
    pub fn is_default(&self) -> bool {
        *self == StartPose::default()
    }
}

/// When the partners lift the tray, relative to the beep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LiftTiming {
    /// The paper's protocol (section 3.1.1): the partners lift the tray and
    /// hold it still; the beep starts the movement toward a goal, so the
    /// idle span (beep to first reaction) never contains the lift. The lift
    /// happens in a pre-roll that is simulated but not recorded.
    #[default]
    BeforeBeep,
    /// The tray rests on the table until the beep; each partner lifts after
    /// its reaction to it (the lift lies inside the idle span).
    AfterBeep,
}

/// The trial protocol.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Protocol {
    /// When the tray is lifted.
    pub lift: LiftTiming,
    /// With `lift = before_beep`: simulated time before the recording
    /// starts, s; the lift cue comes at its start (the lift takes about
    /// 0.7 s after a reaction time, then the grip settles while the tray is
    /// held still).
    pub preroll: f64,
}

impl Default for Protocol {
    fn default() -> Self {
        Protocol {
            lift: LiftTiming::BeforeBeep,
            preroll: 2.0,
        }
    }
}

impl Protocol {
    /// Simulated seconds before the recording starts.
    #[must_use]
    pub fn preroll_time(&self) -> f64 {
        match self.lift {
            LiftTiming::BeforeBeep => self.preroll,
            LiftTiming::AfterBeep => 0.0,
        }
    }
}

fn default_gait_lock() -> f64 {
    0.55
}

/// `n` goals on a circle of `distance` m around the origin at the given
/// angles (degrees, 0 = +x, positive to the left), named `g1`, `g2`, ...
#[must_use]
pub fn goals_at(distance: f64, angles_deg: &[f64]) -> Vec<Goal> {
    angles_deg
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let r = a.to_radians();
            Goal {
                name: format!("g{}", i + 1),
                position: [distance * r.cos(), distance * r.sin()],
            }
        })
        .collect()
}

/// The paper's layout (section 3.1.1): 3 goals 2.4 m away at -40°, 0°, +40°
/// (g1 right, g2 ahead, g3 left).
#[must_use]
pub fn paper_goals() -> Vec<Goal> {
    goals_at(2.4, &[-40.0, 0.0, 40.0])
}

impl TrialSpec {
    /// A trial in the paper's layout with default traits, rig and noise.
    #[must_use]
    pub fn new(id: impl Into<String>, partners: [GoalConfig; 2], seed: u64) -> Self {
        TrialSpec {
            id: id.into(),
            index: 0,
            dyad: "d0".into(),
            goals: paper_goals(),
            partners,
            traits: Default::default(),
            rig: RigParams::default(),
            noise: SensorNoise::default(),
            beep_time: 1.0,
            max_duration: 20.0,
            arrival_radius: 0.15,
            gait_scale: 1.0,
            grasp_drift_scale: 1.0,
            gait_lock_probability: default_gait_lock(),
            protocol: Protocol::default(),
            start: StartPose::default(),
            seed,
        }
    }

    /// Checks every field; the error names the field and what was expected.
    pub fn validate(&self) -> Result<(), Error> {
        let bad = |field: String, message: String| Err(Error::InvalidSpec { field, message });
        if self.goals.is_empty() {
            return bad("goals".into(), "expected at least one goal".into());
        }
        if !(self.protocol.preroll.is_finite() && (0.5..=30.0).contains(&self.protocol.preroll)) {
            return bad(
                "protocol.preroll".into(),
                format!(
                    "{} s: expected 0.5..=30 s (time to lift and settle before the recording)",
                    self.protocol.preroll
                ),
            );
        }
        let sp = &self.start;
        if !(sp
            .position
            .iter()
            .all(|v| v.is_finite() && v.abs() <= 1000.0))
        {
            return bad(
                "start.position".into(),
                format!("{:?}: expected finite metres within ±1000", sp.position),
            );
        }
        // The partner model takes the +x side of the tray as the side it
        // faces when it grasps (agents/src/partner.rs, `Partner::step`, first
        // step, and the gait's fore-aft axis): a heading beyond ±90° would make
        // both partners face backwards. Within ±80° the +x side is the
        // heading's side with a margin against rounding.
        if !(sp.heading_deg.is_finite() && sp.heading_deg.abs() <= MAX_HEADING_DEG) {
            return bad(
                "start.heading_deg".into(),
                format!(
                    "{}: expected degrees in -{MAX_HEADING_DEG} ..= {MAX_HEADING_DEG} (the partner \
                     model faces the +x side of the tray when it grasps; goals may lie in any \
                     direction from the start)",
                    sp.heading_deg
                ),
            );
        }
        if self.goals.len() > 250 {
            return bad(
                "goals".into(),
                format!("{} goals: expected at most 250", self.goals.len()),
            );
        }
        for (i, g) in self.goals.iter().enumerate() {
            if !g.position.iter().all(|v| v.is_finite()) {
                return bad(
                    format!("goals[{i}].position"),
                    "expected finite coordinates".into(),
                );
            }
        }
        for (k, p) in self.partners.iter().enumerate() {
            match (p.importance, p.goal) {
                (Importance::Follower, None) => {}
                (Importance::Follower, Some(g)) => {
                    return bad(
                        format!("partners[{k}].goal"),
                        format!("a follower has no goal, found {g}"),
                    )
                }
                (_, None) => {
                    return bad(
                        format!("partners[{k}].goal"),
                        "a hard or soft partner needs a goal (1-based)".into(),
                    )
                }
                (_, Some(g)) if g == 0 || g > self.goals.len() => {
                    return bad(
                        format!("partners[{k}].goal"),
                        format!("goal {g} does not exist: expected 1..={}", self.goals.len()),
                    )
                }
                _ => {}
            }
        }
        for (k, t) in self.traits.iter().enumerate() {
            t.validate().map_err(|e| Error::Partner {
                trial: self.id.clone(),
                partner: k + 1,
                error: e,
            })?;
        }
        self.rig.validate()?;
        self.noise.validate(self.rig.log_rate_hz)?;
        let check = |field: &str, v: f64, ok: bool, expected: &str| {
            if ok {
                Ok(())
            } else {
                bad(field.into(), format!("{v} is invalid: expected {expected}"))
            }
        };
        check(
            "beep_time",
            self.beep_time,
            self.beep_time.is_finite() && self.beep_time >= 0.0,
            "a finite value >= 0",
        )?;
        check(
            "max_duration",
            self.max_duration,
            self.max_duration.is_finite()
                && self.max_duration > self.beep_time
                && self.max_duration <= 600.0,
            "a value in (beep_time, 600] s",
        )?;
        check(
            "arrival_radius",
            self.arrival_radius,
            self.arrival_radius.is_finite() && self.arrival_radius > 0.0,
            "a finite value > 0",
        )?;
        check(
            "gait_scale",
            self.gait_scale,
            self.gait_scale.is_finite() && self.gait_scale >= 0.0,
            "a finite value >= 0",
        )?;
        check(
            "grasp_drift_scale",
            self.grasp_drift_scale,
            self.grasp_drift_scale.is_finite() && self.grasp_drift_scale >= 0.0,
            "a finite value >= 0",
        )?;
        check(
            "gait_lock_probability",
            self.gait_lock_probability,
            (0.0..=1.0).contains(&self.gait_lock_probability),
            "a value in [0, 1]",
        )?;
        Ok(())
    }
}

/// A seed for one purpose of one trial: `splitmix64(seed ^ fnv1a(purpose))`.
/// Distinct purposes give independent streams; the result depends on nothing
/// but its arguments (no global state, no thread dependence).
#[must_use]
pub fn derive_seed(seed: u64, purpose: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in purpose.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    splitmix64(seed ^ h)
}

fn splitmix64(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}
