//! The virtual partner: body, hand, gait, grasp, reaction delay and policy.
//!
//! # Model (see `docs/agent-model.md` for the mechanisms and their sources)
//!
//! * **Hand.** The force the partner applies on the tray at its handle is a
//!   spring-damper toward a hand target plus a grasp term and feed-forward
//!   load support: `F = K (h* - h) + B (dh* - dh) + g u + f_z z + pulse`,
//!   with `K = k_along u u' + k_lat w w' + k_vert z z'` in the tray frame
//!   (`u` the tray axis toward the partner, `w` horizontal across it) and
//!   `B = c K`. `f_z` is an integral (load-learning) term: it adapts to the
//!   share of the weight that the spring carries, with time constant
//!   `load_adaptation_time`, so after the lift each hand carries the weight
//!   share that physics gives it (half of 2.1 kg for a centred tray).
//! * **Hand target.** `h* = body + gait`; before the partner reacts to the
//!   beep the target slowly tracks the handle (hands resting on it), then the
//!   lift raises it by `lift_height` along a minimum-jerk profile.
//! * **Body.** Kinematic (not a physics body): its velocity follows a desired
//!   velocity: `v = lag(a_own v_goal(own) + a_inf v_goal(inferred)) +
//!   (1 - a_own - a_inf) v_follow + v_yield`, the goal-directed part through
//!   a first-order lag `body_lag`. `v_goal` is an accelerate-cruise-slow
//!   profile toward a goal (minimum-jerk ramp, slowing within
//!   `slowdown_distance`) walked along a heading that starts as the facing
//!   direction and turns toward the goal with `heading_lag`; `v_follow` an
//!   admittance on the felt horizontal
//!   force with a deadband, and `v_yield` makes the body give way when the
//!   felt force exceeds the leading strength. Both compliance terms act on
//!   the (lightly smoothed) current felt force: a loop through the reaction
//!   delay and the body lag with a useful gain would oscillate (loop gain
//!   `K G` of tens per second against a 0.25 s delay), and people do yield
//!   to a pull faster than they decide.
//! * **Gait.** Vertical and fore-aft hand-target oscillation at the step
//!   frequency, lateral (along the tray axis) at the stride frequency,
//!   amplitudes proportional to the body's walking speed (zero at rest).
//! * **Grasp.** A squeeze force along the tray axis: per-trial offset plus an
//!   Ornstein-Uhlenbeck drift, with a small cross-talk into the vertical; it
//!   builds up during the lift.
//! * **Senses.** Only what a person senses: the handle's position and
//!   velocity (proprioception), the tray's orientation at the wrist, and the
//!   force at its own hand (the reaction of what it applies). Decisions
//!   (follow, concede, pulse, infer) see these through a reaction delay drawn
//!   per trial (lognormal, mean `reaction_time`); intrinsic impedance acts at
//!   once. The partner's goal is never an input.
//! * **Policies.** *Hard*: `a_own = 1`; when its horizontal effort stays above
//!   `pulse_trigger_force` for `pulse_trigger_time` it stiffens and adds
//!   push-pull pulses toward its goal. *Soft*: `a_own = 1` at first; it
//!   integrates its opposing effort (leaky, `disagreement_time`) and past
//!   `concession_threshold` it ramps `a_own` to 0 and adopts the goal it
//!   infers from the felt force and the handle's motion (its own excluded).
//!   The opposing effort is the felt force across the own goal direction
//!   (a speed difference along it is not a goal conflict) while the tray
//!   makes progress toward the goal, and the whole felt force when it does
//!   not; nothing counts while the tray comes along toward the own goal.
//!   A hard partner does the same past `hard_concession_factor` times its
//!   threshold, with a memory that many times longer (a long struggle).
//!   At release the arm relaxes onto the handle beyond the follow deadband
//!   and both stop walking with one shared time constant.
//! * **Keeping formation while agreeing.** When the tray moves within ~14°
//!   of the way the partner walks, outside any push-pull and with little
//!   disagreement on its mind, the partner keeps the tray square (yaw
//!   keeping, `yaw_keeping_gain`: it steps toward where its handle would be
//!   had the tray kept its orientation, so the one ahead eases off) and
//!   keeps its stance along the tray axis (length keeping,
//!   `length_keeping_gain`: it steps in or out to relieve the change of the
//!   axial load since the lift, also at the goal, there by at most 4 cm).
//!   In a conflict neither acts: the partner holds its ground.
//!   *Follower*: `a_own = 0`, lower stiffness, follows the felt force; it infers the goal from the perceived direction
//!   and, once confident, assists toward it (`follower_assist`).
//!   Nothing in the policies names a winner or a time: who concedes and when
//!   comes out of the force exchange through the tray.
//! * **Protocol.** With `TrialContext::lift_cue` (the paper's protocol) the
//!   partner lifts on the cue, holds the tray still (`Phase::Hold`, no body
//!   compliance) and starts moving on its reaction to the beep; its intent is
//!   idle until that reaction. Without it the lift follows the beep.
//! * **Band-limited commands.** Voluntary stance corrections build up with
//!   `CORRECTION_ONSET` and side-steps are capped (`CORRECTION_SPEED_MAX`);
//!   pulses pass through `MUSCLE_ACTIVATION`. They used to switch within one
//!   step and jump the handle force by up to 26 N.
//! * **Own side.** `stance_reach` bounds the walking plan along the tray axis
//!   and makes the body step with a handle pulled past it; yaw keeping is
//!   always on, with a reference that follows the tray over `YAW_MEMORY`
//!   outside an agreement.
//! * **Concession and stalls.** A conceding partner's arm equilibrium moves
//!   onto the handle and `CONCEDE_LEAD` past it toward the adopted goal (the
//!   other's goal: halfway between the travel and the own goal mirrored
//!   about it); each concession raises the next threshold; urgency
//!   (`URGENCY_TIME`) grows while the tray does not come toward the own
//!   goal; a following partner in a stall takes the lead after its
//!   patience. `docs/agent-model.md` gives the sources and the measurements
//!   (`comanip stats`).

use nalgebra::{Vector2, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use recording::{GoalConfig, Importance, Label, Phase};

use crate::noise::{reaction_time, OrnsteinUhlenbeck};
use crate::{Error, PartnerTraits};

/// The per-trial context a partner needs besides its traits.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialContext {
    /// Goal positions (tray centre), world frame, metres; index i is goal i+1.
    pub goals: Vec<[f64; 2]>,
    /// Beep time, s.
    pub beep_time: f64,
    /// Arrival radius around a goal, m.
    pub arrival_radius: f64,
    /// Multiplier of the gait amplitudes.
    pub gait_scale: f64,
    /// Multiplier of the grasp drift and of the per-trial grasp-offset spread.
    pub grasp_drift_scale: f64,
    /// Control (physics) time step, s.
    pub dt: f64,
    /// Distance from the handle to the tray centre along the tray axis, m
    /// (the partner knows the tray it carries).
    pub handle_to_centre: f64,
    /// Time of the cue to lift the tray, s, in the paper's protocol: the
    /// partners lift after their own reaction to it and hold the tray still
    /// until the beep, which starts the movement toward a goal. `None`: the
    /// lift follows the reaction to the beep (the lift lies inside the idle
    /// span; the earlier protocol of this simulator).
    pub lift_cue: Option<f64>,
}

/// What the partner senses at one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensation {
    /// Time, s.
    pub time: f64,
    /// Handle (grasp point) position, world frame, m.
    pub handle_position: Vector3<f64>,
    /// Handle velocity, world frame, m/s.
    pub handle_velocity: Vector3<f64>,
    /// Unit vector along the tray's long axis from this handle toward the
    /// other one (felt at the wrist).
    pub tray_axis: Vector3<f64>,
    /// The tray's up axis (body z) in the world frame.
    pub tray_up: Vector3<f64>,
    /// The tray's angular velocity, world frame, rad/s.
    pub tray_angular_velocity: Vector3<f64>,
}

/// What the partner applies on the tray at its handle during the next step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandAction {
    /// Force on the tray at the handle, world frame, N.
    pub force: Vector3<f64>,
    /// Wrist torque on the tray, world frame, N m.
    pub torque: Vector3<f64>,
}

/// Delayed sensory sample used by the decision layer.
#[derive(Debug, Clone, Copy, Default)]
struct Percept {
    /// Own applied horizontal force (the felt force is its negative).
    applied: Vector2<f64>,
    /// Handle velocity, horizontal.
    velocity: Vector2<f64>,
    /// Tray centre estimate, horizontal.
    centre: Vector2<f64>,
}

/// A fixed-size delay line (allocated once).
#[derive(Debug, Clone)]
struct DelayLine {
    buf: Vec<Percept>,
    head: usize,
    delay: usize,
}

impl DelayLine {
    fn new(delay_steps: usize) -> Self {
        DelayLine {
            buf: vec![Percept::default(); delay_steps + 1],
            head: 0,
            delay: delay_steps,
        }
    }
    fn fill(&mut self, p: Percept) {
        self.buf.iter_mut().for_each(|b| *b = p);
    }
    /// Pushes `p` and returns the sample `delay` steps old.
    fn push(&mut self, p: Percept) -> Percept {
        self.head = (self.head + 1) % self.buf.len();
        self.buf[self.head] = p;
        let old = (self.head + self.buf.len() - self.delay) % self.buf.len();
        self.buf[old]
    }
}

/// A virtual partner for one trial. Build with [`Partner::new`], call
/// [`Partner::step`] once per physics step.
#[derive(Debug, Clone)]
pub struct Partner {
    t: PartnerTraits,
    ctx: TrialContext,
    config: GoalConfig,
    rng: ChaCha8Rng,
    /// 0-based own goal.
    own_goal: Option<usize>,
    /// Reaction to the beep (the intent is idle before it).
    onset: f64,
    /// Start of the lift.
    lift_onset: f64,
    /// Start of the own walking and of the body's compliance.
    move_onset: f64,
    /// The partner has reacted to the beep.
    reacted: bool,
    /// Activation (0..1) of the formation-keeping corrections (yaw and
    /// length keeping): follows `agreeing` with `CORRECTION_ONSET`.
    agree_w: f64,
    /// Activation (0..1) of setting the tray down at the goal.
    release_w: f64,
    /// How many times the partner gave up a goal it held (its own, or one
    /// it adopted): each time it commits harder to the next (a change of
    /// mind costs more the more often one has changed it).
    concessions: u32,
    /// Force of the push-pull pulse as the muscles deliver it, N.
    pulse_force: Vector2<f64>,
    /// Time the tray has not come toward the own goal, s (urgency).
    stuck_timer: f64,
    /// Time the partner has been in a stall (the dyad standing still, or, for
    /// a following partner, not heading where it believes), s.
    stall_timer: f64,
    /// How long this person tolerates a stall before taking the lead, s.
    patience: f64,
    perception: DelayLine,
    started: bool,
    // body and hand
    body: Vector2<f64>,
    body_vel: Vector2<f64>,
    walk_vel: Vector2<f64>,
    /// Walking direction (unit, horizontal): starts as the facing direction.
    heading: Vector2<f64>,
    /// The tray's long axis (toward the other handle) when the dyad last
    /// began to agree on the way: the orientation that yaw keeping holds.
    axis0: Vector2<f64>,
    felt_now: Vector2<f64>,
    /// Sidestep along the tray axis taken by length keeping since the
    /// release began, m (bounded by `RELEASE_STEP_MAX`).
    release_step: f64,
    /// The axial load (felt along the tray axis toward the partner) at the
    /// end of the lift: the grips' balance the dyad settled on, which length
    /// keeping leaves alone. `None` until the lift ends.
    axial_ref: Option<f64>,
    rest_target: Vector3<f64>,
    z_base: f64,
    load_ff: f64,
    last_force: Vector3<f64>,
    /// Horizontal spring-damper part of the last force: what the partner
    /// feels as interaction (its own grasp, load support and pulses are
    /// intentional and known to it, so they are not "felt").
    last_interaction: Vector2<f64>,
    stiffness_scale: f64,
    // gait
    step_frequency: f64,
    gait_phase: f64,
    // grasp
    grasp_offset: f64,
    grasp_drift: OrnsteinUhlenbeck,
    // policy
    a_own: f64,
    a_inf: f64,
    conceded_at: Option<f64>,
    /// The first concession of the trial (reported in the outcome).
    first_concession: Option<f64>,
    /// A conceded own goal is excluded from the inference until then.
    exclude_until: f64,
    disagreement: f64,
    effort_timer: f64,
    in_conflict: bool,
    /// The partner takes the dyad to agree on the way (delayed percepts: the
    /// tray moves within `AGREE_COSINE` of where it walks, no push-pull, a
    /// calm disagreement integral): yaw and length keeping act.
    agreeing: bool,
    calm_timer: f64,
    pulse_start: Option<f64>,
    next_pulse: f64,
    perceived: Vector2<f64>,
    inferred: Option<usize>,
    confident_timer: f64,
    agree_timer: f64,
    phase: Phase,
}

/// Time constant of the smoothing of the felt force used by the body's
/// compliance (follow and yield), s.
const COMPLIANCE_SMOOTHING: f64 = 0.05;

/// Speed toward the own goal (m/s) above which the partner perceives the
/// dyad as making progress toward it.
const PROGRESS_SPEED: f64 = 0.2;

/// Speed (m/s) and cosine to the own goal above which a partner feels the
/// tray come along toward its goal (the other is yielding).
const COMING_SPEED: f64 = 0.15;
const COMING_COSINE: f64 = 0.9;

/// Cosine between the tray's motion and the way to the partner's goal above
/// which the partner takes the dyad to agree on the way (about 14 degrees):
/// stricter than `COMING_COSINE`, so that a dyad between two adjacent goals
/// (20 degrees off each) still negotiates rather than keeps formation.
const AGREE_COSINE: f64 = 0.97;

/// Time constant with which the arm relaxes onto the handle once the
/// partner sets the tray down, s.
const RELEASE_RELAX: f64 = 0.3;

/// Time constant with which both partners' walk dies out at the goal, s.
const STOP_TOGETHER: f64 = 0.3;

/// Largest sidestep along the tray axis that length keeping takes after the
/// release began, m.
const RELEASE_STEP_MAX: f64 = 0.04;

/// Onset time constant of a voluntary correction of the stance (formation
/// keeping, setting the tray down, relaxing the arm after a concession), s:
/// a motor command builds up over 0.1-0.2 s, it does not switch (est;
/// voluntary force onsets: rate of force development, Aagaard 2002).
const CORRECTION_ONSET: f64 = 0.15;

/// Fastest correcting side-step, m/s (est: a side-step while carrying).
const CORRECTION_SPEED_MAX: f64 = 0.3;

/// Time constant with which the orientation the partner keeps the tray at
/// follows the tray outside an agreement, s (est).
const YAW_MEMORY: f64 = 10.0;

/// Time constant with which the body steps after a handle pulled beyond
/// the stance reach, s (est: a step takes 0.2-0.3 s).
const STANCE_STEP_TIME: f64 = 0.2;

/// Range of walking speed relative to `gait_reference_speed` over which
/// the cadence follows sqrt(v) (outside it the cadence stays at the bound:
/// at a near stand-still the gait amplitude vanishes anyway).
const CADENCE_SPEED_MIN: f64 = 0.4;
const CADENCE_SPEED_MAX: f64 = 1.6;

/// Harmonics of the vertical gait motion `(n, relative amplitude, phase)`:
/// the ground-reaction-force harmonics' dynamic load factors relative to the
/// first (0.1 / 0.4 for the 2nd and 3rd; Bachmann & Ammann 1987), over n^2
/// for displacement; phases as in Bachmann & Ammann (pi/2 for the higher
/// harmonics).
const GAIT_HARMONICS: [(f64, f64, f64); 3] = [
    (1.0, 1.0, 0.0),
    (2.0, 0.25 / 4.0, std::f64::consts::FRAC_PI_2),
    (3.0, 0.25 / 9.0, std::f64::consts::FRAC_PI_2),
];

/// How far past the handle toward the adopted goal a conceding partner's
/// arm equilibrium moves, m (est: with K of 200-300 N/m a push of a few
/// newtons, the size of a follower's assisting force).
const CONCEDE_LEAD: f64 = 0.015;

/// Fraction of the arrival radius within which a partner sets the tray down
/// while still moving (est).
const RELEASE_AIM: f64 = 0.5;

/// Time over which the urgency to resolve a stalemate doubles, s (est).
const URGENCY_TIME: f64 = 3.0;

/// Time constant of muscle activation and deactivation for a voluntary
/// push, s (lit: activation 10-20 ms, deactivation 30-60 ms, Zajac 1989).
const MUSCLE_ACTIVATION: f64 = 0.04;

/// Tray speed below which the dyad stands still, m/s.
const STALL_SPEED: f64 = 0.05;

/// Time for which a conceded own goal is excluded from the inference, s.
const EXCLUDE_TIME: f64 = 2.0;

/// Largest vertical load the partner will learn to hold, N.
const MAX_LOAD: f64 = 100.0;

fn minjerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

fn minjerk_rate(s: f64) -> f64 {
    if !(0.0..=1.0).contains(&s) {
        return 0.0;
    }
    30.0 * s * s * (1.0 - s) * (1.0 - s)
}

fn horizontal(v: Vector3<f64>) -> Vector2<f64> {
    Vector2::new(v.x, v.y)
}

impl Partner {
    /// A partner with `traits` and goal configuration `config` in the trial
    /// described by `ctx`. Every random draw of the partner comes from `rng`
    /// (seed it per partner and trial).
    pub fn new(
        traits: &PartnerTraits,
        config: GoalConfig,
        ctx: TrialContext,
        mut rng: ChaCha8Rng,
    ) -> Result<Partner, Error> {
        traits.validate()?;
        if !(ctx.dt.is_finite() && ctx.dt > 0.0) {
            return Err(Error::InvalidConfig(format!(
                "dt = {}: expected > 0",
                ctx.dt
            )));
        }
        if ctx.goals.is_empty() {
            return Err(Error::InvalidConfig("no goals".into()));
        }
        let own_goal = match (config.importance, config.goal) {
            (Importance::Follower, None) => None,
            (Importance::Follower, Some(g)) => {
                return Err(Error::InvalidConfig(format!(
                    "a follower has no goal, found goal {g}"
                )))
            }
            (_, Some(g)) if g >= 1 && g <= ctx.goals.len() => Some(g - 1),
            (_, g) => {
                return Err(Error::InvalidConfig(format!(
                    "{:?} partner needs a goal in 1..={}, found {g:?}",
                    config.importance,
                    ctx.goals.len()
                )))
            }
        };
        let t = traits.clone();
        let onset_delay =
            reaction_time(t.reaction_time, t.reaction_time_log_sigma, &mut rng).clamp(0.08, 0.8);
        let haptic_delay =
            reaction_time(t.reaction_time, t.reaction_time_log_sigma, &mut rng).clamp(0.08, 0.8);
        let delay_steps = (haptic_delay / ctx.dt).round() as usize;
        let n: f64 = StandardNormal.sample(&mut rng);
        let grasp_offset = t.grasp_offset + ctx.grasp_drift_scale * t.grasp_offset_sigma * n;
        let grasp_drift = OrnsteinUhlenbeck::new(
            t.grasp_drift_sigma * ctx.grasp_drift_scale,
            t.grasp_drift_tau,
            ctx.dt,
            &mut rng,
        );
        let gait_phase = rng.random::<f64>() * std::f64::consts::TAU * 2.0;
        let follower = config.importance == Importance::Follower;
        let onset = ctx.beep_time + onset_delay;
        let (lift_onset, move_onset) = match ctx.lift_cue {
            // The paper's protocol: lift on a cue (own reaction to it), hold
            // still, and start moving on the reaction to the beep.
            Some(cue) => {
                let lift_delay =
                    reaction_time(t.reaction_time, t.reaction_time_log_sigma, &mut rng)
                        .clamp(0.08, 0.8);
                (cue + lift_delay, onset)
            }
            // Lift on the reaction to the beep, push part-way through it.
            None => (onset, onset + t.push_onset_fraction * t.lift_duration),
        };
        // Tolerance of a stall before taking the lead (est: a second or two,
        // a lognormal spread like reaction times'); see `STALL_SPEED`.
        let patience = reaction_time(t.stall_patience, 0.3, &mut rng).clamp(0.3, 4.0);
        Ok(Partner {
            step_frequency: t.step_frequency,
            onset,
            lift_onset,
            move_onset,
            reacted: false,
            agree_w: 0.0,
            release_w: 0.0,
            concessions: 0,
            stall_timer: 0.0,
            stuck_timer: 0.0,
            pulse_force: Vector2::zeros(),
            patience,
            perception: DelayLine::new(delay_steps),
            started: false,
            body: Vector2::zeros(),
            body_vel: Vector2::zeros(),
            walk_vel: Vector2::zeros(),
            heading: Vector2::new(1.0, 0.0),
            axis0: Vector2::new(0.0, 1.0),
            felt_now: Vector2::zeros(),
            release_step: 0.0,
            axial_ref: None,
            rest_target: Vector3::zeros(),
            z_base: 0.0,
            load_ff: 0.0,
            last_force: Vector3::zeros(),
            last_interaction: Vector2::zeros(),
            stiffness_scale: 1.0,
            gait_phase,
            grasp_offset,
            grasp_drift,
            a_own: if follower { 0.0 } else { 1.0 },
            a_inf: 0.0,
            conceded_at: None,
            first_concession: None,
            exclude_until: 0.0,
            disagreement: 0.0,
            effort_timer: 0.0,
            in_conflict: false,
            agreeing: false,
            calm_timer: 0.0,
            pulse_start: None,
            next_pulse: 0.0,
            perceived: Vector2::zeros(),
            inferred: None,
            confident_timer: 0.0,
            agree_timer: 0.0,
            phase: Phase::Rest,
            own_goal,
            config,
            ctx,
            rng,
            t,
        })
    }

    /// Locks this partner's gait to another's: same step frequency, the
    /// given phase (radians of the step cycle, 0..4π covers one stride).
    pub fn lock_gait(&mut self, step_frequency: f64, phase: f64) {
        self.step_frequency = step_frequency;
        self.gait_phase = phase;
    }

    /// Step frequency (Hz) used in this trial.
    #[must_use]
    pub fn step_frequency(&self) -> f64 {
        self.step_frequency
    }

    /// Gait phase (radians of the step cycle).
    #[must_use]
    pub fn gait_phase(&self) -> f64 {
        self.gait_phase
    }

    /// The time (s) at which the partner reacts to the beep.
    #[must_use]
    pub fn onset_time(&self) -> f64 {
        self.onset
    }

    /// The goal configuration.
    #[must_use]
    pub fn config(&self) -> GoalConfig {
        self.config
    }

    /// The current intent: idle before acting (and for a follower that has
    /// not yet inferred a direction), else the goal it is trying to reach or
    /// believes the dyad is heading to.
    #[must_use]
    pub fn intent(&self) -> Label {
        if !self.reacted {
            return Label::IDLE;
        }
        match self.current_goal() {
            Some(g) => Label::goal(g + 1),
            None => Label::IDLE,
        }
    }

    /// The current protocol phase.
    #[must_use]
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The force applied on the tray at the last step, world frame, N.
    #[must_use]
    pub fn last_force(&self) -> Vector3<f64> {
        self.last_force
    }

    /// When the partner first conceded its own goal in this trial, if it did.
    #[must_use]
    pub fn first_concession(&self) -> Option<f64> {
        self.first_concession
    }

    /// 0-based goal the partner currently works toward or believes in.
    fn current_goal(&self) -> Option<usize> {
        if self.conceded_at.is_none() && self.own_goal.is_some() {
            self.own_goal
        } else {
            self.inferred
        }
    }

    /// The goal the partner walks toward: its own while it drives toward
    /// it, else the one it has inferred and assists.
    fn walking_goal(&self) -> Option<usize> {
        if self.a_own > 0.0 {
            self.own_goal
        } else {
            self.inferred.filter(|_| self.a_inf > 0.0)
        }
    }

    fn goal_pos(&self, g: usize) -> Vector2<f64> {
        let p = self.ctx.goals[g];
        Vector2::new(p[0], p[1])
    }

    /// Best-matching goal for a direction at `time`, excluding an own goal
    /// conceded less than `EXCLUDE_TIME` ago.
    fn infer(&self, dir: Vector2<f64>, centre: Vector2<f64>, time: f64) -> Option<usize> {
        let n = dir.norm();
        if n < 1e-9 {
            return None;
        }
        let excluded = if self.conceded_at.is_some() && time < self.exclude_until {
            self.own_goal
        } else {
            None
        };
        let mut best: Option<(usize, f64)> = None;
        for g in 0..self.ctx.goals.len() {
            if Some(g) == excluded {
                continue;
            }
            let to = self.goal_pos(g) - centre;
            let d = to.norm();
            if d < 1e-9 {
                continue;
            }
            let c = dir.dot(&to) / (n * d);
            if best.is_none_or(|(_, bc)| c > bc) {
                best = Some((g, c));
            }
        }
        best.map(|(g, _)| g)
    }

    fn cosine_to(&self, g: usize, dir: Vector2<f64>, centre: Vector2<f64>) -> f64 {
        let to = self.goal_pos(g) - centre;
        let (n, d) = (dir.norm(), to.norm());
        if n < 1e-9 || d < 1e-9 {
            return -1.0;
        }
        dir.dot(&to) / (n * d)
    }

    /// Goal-directed velocity toward goal `g` from the centre estimate.
    fn goal_velocity(&self, g: usize, centre: Vector2<f64>, time: f64) -> Vector2<f64> {
        let to = self.goal_pos(g) - centre;
        let d = to.norm();
        if d < 1e-6 {
            return Vector2::zeros();
        }
        let ramp = minjerk((time - self.move_onset) / self.t.acceleration_time);
        let slow = (d / self.t.slowdown_distance).min(1.0);
        to / d * (self.t.peak_speed * ramp * slow)
    }

    /// One control step: senses, decides, returns the action on the tray.
    pub fn step(&mut self, s: &Sensation) -> HandAction {
        let t = &self.t;
        let dt = self.ctx.dt;
        let time = s.time;
        let h = s.handle_position;
        let dh = s.handle_velocity;
        let axis3 = s.tray_axis;
        let mut u = horizontal(axis3);
        if u.norm() < 1e-6 {
            u = Vector2::new(0.0, 1.0);
        }
        u = u.normalize();
        let w = Vector2::new(-u.y, u.x); // horizontal, across the tray
        let centre = horizontal(h) + u * self.ctx.handle_to_centre;

        if !self.started {
            self.started = true;
            self.rest_target = h;
            self.body = horizontal(h);
            // Facing: horizontal across the tray, toward the +x side (the
            // carrying configuration: both partners face the goals).
            self.heading = if w.x >= 0.0 { w } else { -w };
            self.axis0 = u;
            self.z_base = h.z;
            self.perception.fill(Percept {
                applied: Vector2::zeros(),
                velocity: Vector2::zeros(),
                centre,
            });
        }
        let seen = self.perception.push(Percept {
            applied: self.last_interaction,
            velocity: horizontal(dh),
            centre,
        });

        // `acting`: hands engaged (from the lift on); `since`: time since the
        // lift began; `moving`: own walking and body compliance are on.
        let acting = time >= self.lift_onset;
        let since = time - self.lift_onset;
        let moving = time >= self.move_onset;
        self.reacted = time >= self.onset;
        // ---------------- decision layer (delayed percepts) ----------------
        let felt = -seen.applied;
        let walking_to = self.walking_goal();
        // Agreement on the way: the tray goes where the partner walks, no
        // push-pull is on, and no disagreement is still on its mind (after a
        // struggle the winner takes a while to trust the agreement).
        let calm = self.disagreement < 0.2 * t.concession_threshold;
        self.agreeing = !self.in_conflict
            && calm
            && walking_to.is_some_and(|g| {
                seen.velocity.norm() > COMING_SPEED
                    && self.cosine_to(g, seen.velocity, seen.centre) > AGREE_COSINE
            });
        // Disagreement effort. While the tray makes progress toward the own
        // goal, only the part of the interaction force across the goal
        // direction counts: a difference in preferred speed (force along the
        // shared direction) is low-level coordination, not a conflict about
        // the goal. When the tray is stuck or goes elsewhere, all of the
        // effort counts (pushing toward the goal and getting nowhere).
        let effort = match self.own_goal {
            Some(g) if self.conceded_at.is_none() => {
                let to = self.goal_pos(g) - seen.centre;
                if to.norm() > 1e-6 {
                    let d = to.normalize();
                    if seen.velocity.dot(&d) > PROGRESS_SPEED
                        && self.cosine_to(g, seen.velocity, seen.centre) > COMING_COSINE
                    {
                        (seen.applied - d * seen.applied.dot(&d)).norm()
                    } else {
                        seen.applied.norm()
                    }
                } else {
                    0.0
                }
            }
            _ => seen.applied.norm(),
        };
        if moving && self.phase != Phase::Release {
            // Disagreement: leaky integral of the effort above the deadband.
            if let (None, Some(g)) = (self.conceded_at, self.own_goal) {
                // A partner who feels the tray come along toward its own goal
                // does not count the remaining force as disagreement: the
                // other is already yielding.
                let coming = seen.velocity.norm() > COMING_SPEED
                    && self.cosine_to(g, seen.velocity, seen.centre) > COMING_COSINE;
                // Urgency: the longer the tray does not come toward the own
                // goal, the less opposition it takes to give in (an urgency
                // signal growing with elapsed time, Cisek et al. 2009): a
                // weak but endless opposition ends a stalemate too.
                if coming {
                    self.stuck_timer = 0.0;
                } else {
                    self.stuck_timer += dt;
                }
                // A hard partner must reach its goal: its urgency grows
                // `hard_concession_factor` times more slowly (a hard-hard
                // stalemate still ends; a soft partner gives in long before).
                let urgency_time = match self.config.importance {
                    Importance::Hard => URGENCY_TIME * t.hard_concession_factor,
                    _ => URGENCY_TIME,
                };
                let urgency = 1.0 + self.stuck_timer / urgency_time;
                let drive = if coming {
                    0.0
                } else {
                    urgency * (effort - t.opposition_deadband / urgency).max(0.0)
                };
                // A hard partner holds out longer: it forgets more slowly and
                // needs more before it gives up (a long struggle).
                let (threshold, memory) = match self.config.importance {
                    Importance::Hard => (
                        t.concession_threshold * t.hard_concession_factor,
                        t.disagreement_time * t.hard_concession_factor,
                    ),
                    _ => (t.concession_threshold, t.disagreement_time),
                };
                // Each earlier change of mind makes the next one harder.
                let threshold = threshold * f64::from(1 + self.concessions);
                self.disagreement += dt * (drive - self.disagreement / memory);
                if self.disagreement > threshold {
                    self.conceded_at = Some(time);
                    self.first_concession.get_or_insert(time);
                    self.concessions += 1;
                    self.exclude_until = time + EXCLUDE_TIME;
                    self.in_conflict = false;
                    self.pulse_start = None;
                    // Adopt the goal the other wants. A dyad in a conflict
                    // moves between the two goals, so the other's lies on
                    // the far side of the motion from the own: toward the
                    // own goal's direction mirrored about the direction of
                    // travel. Standing still, the felt force is all there
                    // is to go by.
                    let to_own = self.goal_pos(g) - seen.centre;
                    let speed = seen.velocity.norm();
                    let dir = if speed > COMING_SPEED && to_own.norm() > 1e-6 {
                        let m = seen.velocity / speed;
                        let o = to_own.normalize();
                        // Halfway between the travel and the mirror image:
                        // a dyad already heading for the other's goal has
                        // its own goal far off, and the mirror alone would
                        // overshoot to a goal beyond.
                        m + (m * (2.0 * m.dot(&o)) - o)
                    } else {
                        seen.velocity + felt / 3.0
                    };
                    self.inferred = self.infer(dir, seen.centre, time);
                    self.perceived = dir;
                    self.agree_timer = 0.0;
                    if self.phase == Phase::Navigate {
                        self.phase = Phase::Negotiate;
                    }
                }
            }
            // Hard partner: stiffen and pulse when its effort stays high.
            if self.config.importance == Importance::Hard && self.conceded_at.is_none() {
                if effort > t.pulse_trigger_force {
                    self.effort_timer += dt;
                    self.calm_timer = 0.0;
                } else {
                    self.effort_timer = 0.0;
                    self.calm_timer += dt;
                    if self.calm_timer > 1.0 {
                        self.in_conflict = false;
                    }
                }
                if self.effort_timer >= t.pulse_trigger_time {
                    self.in_conflict = true;
                    if self.pulse_start.is_none()
                        && time >= self.next_pulse
                        && t.pulse_amplitude > 0.0
                    {
                        self.pulse_start = Some(time);
                    }
                }
            }
            // A stall: the dyad stands still although the partner holds a
            // goal, and nobody pushes; or it follows and the dyad does not
            // head where it believes. Past its patience a partner that
            // follows (a follower, or one that conceded) takes the lead
            // toward the goal it believes in: a second round, not a frozen
            // tray (ties between two who both gave in break this way too:
            // the less patient one leads).
            // A following partner whose dyad does not head where it believes
            // (two who both gave in follow each other round in circles) is
            // in a stall as much as one whose dyad stands still.
            let following = self.own_goal.is_none() || self.conceded_at.is_some();
            let heading_there = self.current_goal().is_some_and(|g| {
                seen.velocity.norm() > COMING_SPEED
                    && self.cosine_to(g, seen.velocity, seen.centre) > COMING_COSINE
            });
            let still = seen.velocity.norm() < STALL_SPEED
                && !self.in_conflict
                && effort < t.opposition_deadband;
            if (still || (following && !heading_there)) && self.current_goal().is_some() {
                self.stall_timer += dt;
            } else {
                self.stall_timer = 0.0;
            }
            if self.stall_timer > self.patience
                && (self.own_goal.is_none() || self.conceded_at.is_some())
            {
                if let Some(g) = self.inferred {
                    self.own_goal = Some(g);
                    self.conceded_at = None;
                    self.a_own = (self.a_own + self.a_inf).min(1.0);
                    self.a_inf = 0.0;
                    self.disagreement = 0.0;
                    self.stuck_timer = 0.0;
                    self.stall_timer = 0.0;
                }
            }
            // Direction perception (followers and conceded partners).
            if self.own_goal.is_none() || self.conceded_at.is_some() {
                let signal = seen.velocity / 0.5 + felt / 5.0;
                self.perceived += (signal - self.perceived) * (dt / t.perception_time);
                if self.perceived.norm() > 0.4 {
                    let cand = self.infer(self.perceived, seen.centre, time);
                    match (self.inferred, cand) {
                        (None, c) => self.inferred = c,
                        (Some(cur), Some(c)) if c != cur => {
                            let margin = self.cosine_to(c, self.perceived, seen.centre)
                                - self.cosine_to(cur, self.perceived, seen.centre);
                            if margin > 0.05 {
                                self.inferred = Some(c);
                                self.confident_timer = 0.0;
                            }
                        }
                        _ => {}
                    }
                    self.confident_timer += dt;
                } else {
                    self.confident_timer = 0.0;
                }
            }
        }
        // Own-goal and assist weights.
        if let Some(tc) = self.conceded_at {
            self.a_own = (1.0 - (time - tc) / t.concession_ramp).max(0.0);
        }
        if self.conceded_at.is_none() && self.own_goal.is_some() && self.a_own < 1.0 {
            // Resuming a lead after a stall: the own drive builds up again.
            self.a_own = (self.a_own + dt / t.concession_ramp).min(1.0);
        }
        if self.own_goal.is_none() || self.conceded_at.is_some() {
            // A conceding partner has chosen the goal it adopts and assists
            // toward it at once; a follower assists once confident of where
            // the dyad is heading.
            let target = match (self.inferred, self.conceded_at) {
                (Some(_), Some(_)) => t.follower_assist * (1.0 - self.a_own),
                (Some(_), None) if self.confident_timer > 0.3 => {
                    t.follower_assist * (1.0 - self.a_own)
                }
                _ => 0.0,
            };
            self.a_inf += (target - self.a_inf) * (dt / 0.3);
        }

        // ---------------- phase bookkeeping ----------------
        let goal_now = self.current_goal();
        if !acting {
            self.phase = Phase::Rest;
        } else if since < t.lift_duration {
            self.phase = Phase::Lift;
        } else if matches!(self.phase, Phase::Rest | Phase::Lift | Phase::Hold) {
            self.phase = if self.reacted {
                Phase::Negotiate
            } else {
                Phase::Hold
            };
        }
        if moving && since >= t.lift_duration && self.phase != Phase::Release {
            if let Some(g) = goal_now {
                let speed = seen.velocity.norm();
                let aligned = speed > 0.15 && self.cosine_to(g, seen.velocity, seen.centre) > 0.94;
                let settled = self.a_own <= 0.0 || self.conceded_at.is_none();
                if self.phase == Phase::Negotiate {
                    if aligned && settled {
                        self.agree_timer += dt;
                    } else {
                        self.agree_timer = 0.0;
                    }
                    if self.agree_timer >= 0.3 {
                        self.phase = Phase::Navigate;
                    }
                }
                // People aim at the goal's mark, not at the edge of the
                // experimenter's tolerance: they set the tray down within
                // `RELEASE_AIM` of the radius, or anywhere inside it once
                // they have come to a stop there.
                let d = (self.goal_pos(g) - centre).norm();
                if d < RELEASE_AIM * self.ctx.arrival_radius
                    || (d < self.ctx.arrival_radius && speed < STALL_SPEED)
                {
                    self.phase = Phase::Release;
                }
            }
        }

        // ---------------- body ----------------
        // Felt interaction, lightly smoothed (intrinsic, not delayed: the
        // compliance of arm and stance acts at once; only decisions wait for
        // the reaction delay).
        self.felt_now += (-self.last_interaction - self.felt_now) * (dt / COMPLIANCE_SMOOTHING);
        let mut v_d = Vector2::zeros();
        // Voluntary corrections of the stance (formation keeping, setting
        // down): motor commands, activated with `CORRECTION_ONSET`.
        let mut v_corr = Vector2::zeros();
        // Compliance of the body to the felt force (follow, yield).
        let mut v_c = Vector2::zeros();
        // Share of the body that follows the felt force (the rest walks).
        let mut follow_w = 1.0_f64;
        let releasing = acting && self.phase == Phase::Release;
        let act = dt / CORRECTION_ONSET;
        self.release_w += (f64::from(u8::from(releasing)) - self.release_w) * act;
        self.agree_w += (f64::from(u8::from(self.agreeing && !releasing)) - self.agree_w) * act;
        if acting && self.release_w > 0.0 {
            // Setting the tray down: no more walking, and the arm relaxes
            // toward where the handle is, so the hands come to rest without a
            // tug of war (and without pushing the tray on). Only the part of
            // the felt force beyond the follow deadband is relaxed: what is
            // left holds the tray still against grasp imbalances instead of
            // letting it creep.
            let fm = self.felt_now.norm();
            if fm > t.follow_deadband {
                v_corr += self.release_w
                    * (horizontal(h) - self.body)
                    * ((1.0 - t.follow_deadband / fm) / RELEASE_RELAX);
            }
        }
        if let Some(tc) = self.conceded_at {
            // Giving in: the arm stops resisting and its equilibrium moves
            // onto the handle during the concession ramp (the equilibrium
            // point shifts to where the limb is, Feldman 1986), so the force
            // stops favouring the old goal within the ramp.
            let x = time - tc;
            let w = minjerk(x / CORRECTION_ONSET)
                * (1.0 - minjerk((x - t.concession_ramp) / CORRECTION_ONSET));
            if w > 0.0 {
                // ... and a little past it toward the adopted goal: the
                // partner goes with the other rather than only stops
                // resisting (`CONCEDE_LEAD`).
                let lead = self
                    .inferred
                    .map(|g| self.goal_pos(g) - centre)
                    .filter(|d| d.norm() > 1e-6)
                    .map_or(Vector2::zeros(), |d| d.normalize() * CONCEDE_LEAD);
                v_corr += w * (horizontal(h) + lead - self.body) / RELEASE_RELAX;
            }
        }
        if moving && !releasing {
            if let Some(g) = self.own_goal.filter(|_| self.a_own > 0.0) {
                v_d += self.a_own * self.goal_velocity(g, centre, time);
                follow_w -= self.a_own;
            }
            if let Some(g) = self.inferred.filter(|_| self.a_inf > 0.0) {
                v_d += self.a_inf * self.goal_velocity(g, centre, time);
                follow_w -= self.a_inf;
            }
            let felt_c = self.felt_now;
            let fm = felt_c.norm();
            let walk = 1.0 - self.release_w;
            if follow_w > 0.0 && fm > t.follow_deadband {
                v_c += walk * follow_w * t.follow_gain * (fm - t.follow_deadband) * felt_c / fm;
            }
            // Speed coordination: a walking partner also lets the felt force
            // along its own direction speed it up or slow it down (preferred
            // speeds differ; the dyad settles on one at low level).
            // Only while the dyad agrees on the way: in a conflict the felt
            // force along the own direction is the other's pull, and the
            // partner holds its ground.
            if let (Some(g), true) = (self.walking_goal(), self.a_own + self.a_inf > 0.0) {
                let to = self.goal_pos(g) - centre;
                if to.norm() > 1e-6 {
                    let d = to.normalize();
                    let along = felt_c.dot(&d);
                    if along.abs() > t.follow_deadband {
                        v_c += walk
                            * self.agree_w
                            * (self.a_own + self.a_inf).min(1.0)
                            * t.follow_gain
                            * (along - t.follow_deadband * along.signum())
                            * d;
                    }
                }
            }
            // The body gives way beyond the leading strength.
            if fm > t.leading_force {
                v_c += walk * t.yield_gain * (fm - t.leading_force) * felt_c / fm;
            }
        }
        if acting {
            // Keeping the tray square: step toward where the own handle
            // would be if the tray had kept its orientation (`-axis0 r` from
            // the centre instead of `-u r`). The partner ahead eases off, the
            // one behind catches up; the pace difference otherwise turns the
            // tray and the arms, fixed to walking bodies, stretch it.
            // Like length keeping below, only while the dyad agrees on the
            // way (a turn of the tray in a negotiation is not undone), and
            // from the orientation the tray had when the agreement began:
            // outside an agreement the reference follows the tray.
            // Outside an agreement the reference orientation follows the
            // tray slowly (`YAW_MEMORY`): a dyad may turn, but nobody lets
            // the tray spin out of its hands or walks round the partner.
            if !self.agreeing {
                self.axis0 += (u - self.axis0) * (dt / YAW_MEMORY);
                self.axis0 = self.axis0.normalize();
            }
            let v_yaw = t.yaw_keeping_gain * self.ctx.handle_to_centre * (u - self.axis0);
            let mut v_keep = Vector2::zeros();
            // Length keeping: while the dyad agrees on the way, and while
            // setting the tray down at the goal, a squeeze or stretch along
            // the tray axis beyond the deadband is a matter of where the
            // bodies are, not of the goal, and the walker steps in or out to
            // relieve it (with the part of the body not already following
            // the felt force). What is relieved is the change of the axial
            // load since the end of the lift: the balance of the two grips
            // found then is left alone (relieving all of it, one partner's
            // firmer grip would push the dyad sideways). In a conflict the
            // partner holds its ground. At the goal the step is bounded
            // (`RELEASE_STEP_MAX`): nobody walks sideways after the tray is
            // set down, whatever the imbalance of the two grips (while
            // walking, the goal direction corrects such drift).
            let walker = self.release_w + self.agree_w * (1.0 - follow_w).clamp(0.0, 1.0);
            let axial = self.felt_now.dot(&u);
            if self.axial_ref.is_none() && since >= t.lift_duration {
                self.axial_ref = Some(axial);
            }
            let along = self.axial_ref.map_or(0.0, |r| axial - r);
            if walker > 0.0 && along.abs() > t.follow_deadband {
                let mut step =
                    walker * t.length_keeping_gain * (along - t.follow_deadband * along.signum());
                if releasing {
                    // The side-step slows as it nears its bound (a step
                    // ends, it does not hit a wall).
                    if step * self.release_step > 0.0 {
                        step *= (1.0 - self.release_step.abs() / RELEASE_STEP_MAX).max(0.0);
                    }
                    let next =
                        (self.release_step + step * dt).clamp(-RELEASE_STEP_MAX, RELEASE_STEP_MAX);
                    step = (next - self.release_step) / dt;
                    self.release_step = next;
                }
                v_keep += step * u;
            }
            // A correcting step is a step: no faster than a person
            // side-steps (`CORRECTION_SPEED_MAX`).
            let n = v_keep.norm();
            if n > CORRECTION_SPEED_MAX {
                v_keep *= CORRECTION_SPEED_MAX / n;
            }
            v_corr += v_keep + v_yaw;
        }
        // Keeping one's own side: the tray lies between the partners, so a
        // walker cannot step past its own handle toward the other, nor walk
        // away from the tray beyond its reach: the part of the walking
        // command along the tray axis fades out as the hand target nears
        // either bound (the bounds act on the plan, before the body lag, so
        // the stance changes smoothly).
        let off = (self.body - horizontal(h)).dot(&u);
        let along_cmd = v_d.dot(&u);
        let room = if along_cmd > 0.0 {
            t.stance_reach - off
        } else {
            t.stance_reach + off
        };
        let keep = (room / t.stance_reach).clamp(0.0, 1.0);
        v_d -= u * (along_cmd * (1.0 - keep));
        // The same bound from the other side: a handle pulled or pushed
        // along the tray axis beyond the reach takes the body with it (the
        // person steps rather than let the arm be torn out or folded).
        if moving && off.abs() > t.stance_reach {
            v_c -= u * ((off - t.stance_reach * off.signum()) / STANCE_STEP_TIME);
        }
        // Goal-directed walking follows its command with the body lag; the
        // compliance adds directly.
        // The body walks along its heading, which turns toward the commanded
        // direction with `heading_lag`: a partner starts off the way it
        // faces and steers toward its goal (the paper's participants faced
        // goal 2 at the start).
        let v_cmd = v_d.norm();
        if v_cmd > 1e-9 {
            let want = v_d / v_cmd;
            let turn = self.heading.perp(&want).atan2(self.heading.dot(&want));
            let ang = turn * (dt / t.heading_lag).min(1.0);
            let (sn, cs) = ang.sin_cos();
            self.heading = Vector2::new(
                cs * self.heading.x - sn * self.heading.y,
                sn * self.heading.x + cs * self.heading.y,
            );
        }
        let v_d = self.heading * v_cmd;
        // Setting the tray down at the goal, both stop together: the walk
        // dies out with one shared time constant rather than each body's
        // own lag (which would have the one in front stop first and squeeze
        // the tray).
        let lag = if self.phase == Phase::Release {
            STOP_TOGETHER
        } else {
            t.body_lag
        };
        self.walk_vel += (v_d - self.walk_vel) * (dt / lag);
        self.body_vel = self.walk_vel + v_c + v_corr;
        self.body += self.body_vel * dt;

        // ---------------- hand target ----------------
        let mut target;
        let mut target_vel = Vector3::zeros();
        if !acting {
            // Hands resting on the handles: the target slowly tracks them.
            self.rest_target += (h - self.rest_target) * (dt / 0.2);
            target = self.rest_target;
            self.body = horizontal(self.rest_target);
            self.z_base = self.rest_target.z;
        } else {
            let lift = minjerk(since / t.lift_duration);
            let lift_rate = minjerk_rate(since / t.lift_duration) / t.lift_duration;
            target = Vector3::new(self.body.x, self.body.y, self.z_base + t.lift_height * lift);
            target_vel = Vector3::new(self.body_vel.x, self.body_vel.y, t.lift_height * lift_rate);
        }
        // Gait: amplitudes scale with walking speed.
        let speed = self.body_vel.norm();
        let amp = self.ctx.gait_scale * (speed / t.gait_reference_speed).min(1.5);
        // Cadence rises with walking speed: the walk ratio (step length over
        // cadence) stays about constant across speeds (Sekiya & Nagasaki
        // 1998), so with v = W f^2 the step frequency goes as sqrt(v).
        // `step_frequency` is the person's cadence at `gait_reference_speed`.
        let v_rel = (speed / t.gait_reference_speed).clamp(CADENCE_SPEED_MIN, CADENCE_SPEED_MAX);
        let omega = std::f64::consts::TAU * self.step_frequency * v_rel.sqrt();
        self.gait_phase = (self.gait_phase + omega * dt) % (2.0 * std::f64::consts::TAU);
        if amp > 0.0 {
            let ph = self.gait_phase;
            // Fore-aft: horizontal across the tray, pointing forward (+x side).
            let fwd = if w.x >= 0.0 {
                Vector3::new(w.x, w.y, 0.0)
            } else {
                Vector3::new(-w.x, -w.y, 0.0)
            };
            let lat = Vector3::new(u.x, u.y, 0.0);
            let z = Vector3::z();
            // The vertical motion is that of the trunk, which the vertical
            // ground reaction force accelerates: periodic but not a sine.
            // Its harmonics at 2 and 3 times the step frequency have about a
            // quarter of the fundamental's dynamic load factor (0.1 against
            // 0.4 of body weight; Bachmann & Ammann 1987, Rainer et al.
            // 1988), so in displacement a quarter over n^2.
            let (z_pos, z_rate) = GAIT_HARMONICS
                .iter()
                .fold((0.0, 0.0), |(p, r), &(n, a, th)| {
                    let x = n * ph + th;
                    (p + a * x.sin(), r + a * n * x.cos())
                });
            target += amp
                * (z * t.gait_vertical * z_pos
                    + fwd * t.gait_fore_aft * ph.cos()
                    + lat * t.gait_lateral * (0.5 * ph).sin());
            target_vel += amp
                * omega
                * (z * t.gait_vertical * z_rate - fwd * t.gait_fore_aft * ph.sin()
                    + lat * t.gait_lateral * 0.5 * (0.5 * ph).cos());
        }

        // ---------------- stiffness ----------------
        let uncertain = match self.config.importance {
            Importance::Follower => !(self.inferred.is_some() && self.confident_timer > 0.3),
            Importance::Soft => self.phase == Phase::Negotiate,
            Importance::Hard => false,
        };
        let scale_target = if !acting {
            1.0
        } else if self.in_conflict {
            t.conflict_stiffness_scale
        } else if uncertain {
            t.uncertainty_stiffness_scale
        } else {
            1.0
        };
        self.stiffness_scale += (scale_target - self.stiffness_scale) * (dt / 0.2);
        let s_k = self.stiffness_scale;
        let err = target - h;
        let derr = target_vel - dh;
        let u3 = Vector3::new(u.x, u.y, 0.0);
        let w3 = Vector3::new(w.x, w.y, 0.0);
        let z3 = Vector3::z();
        let k_along = s_k * t.stiffness_along;
        let k_lat = s_k * t.stiffness_lateral;
        let k_vert = s_k * t.stiffness_vertical;
        let c = t.damping_ratio_time;
        let spring = |e: Vector3<f64>, de: Vector3<f64>| -> Vector3<f64> {
            u3 * (k_along * (u3.dot(&e) + c * u3.dot(&de)))
                + w3 * (k_lat * (w3.dot(&e) + c * w3.dot(&de)))
                + z3 * (k_vert * (e.z + c * de.z))
        };
        let mut force = spring(err, derr);
        self.last_interaction = horizontal(force);

        // Load learning (vertical feed-forward), only once acting.
        if acting {
            self.load_ff =
                (self.load_ff + force.z * (dt / t.load_adaptation_time)).clamp(-MAX_LOAD, MAX_LOAD);
        }
        force.z += self.load_ff;

        // Grasp: builds up during the lift.
        let drift = self.grasp_drift.step(&mut self.rng);
        if acting {
            let grip = minjerk(since / t.lift_duration) * (self.grasp_offset + drift);
            force += u3 * grip + z3 * (t.grasp_crosstalk * grip);
        }

        // Push-pull pulse toward the own goal: the command, which a
        // concession cuts off at once ...
        let mut pulse_cmd = Vector2::zeros();
        if let (Some(t0), Some(g)) = (self.pulse_start, self.own_goal) {
            let x = (time - t0) / t.pulse_duration;
            if x >= 1.0 || self.conceded_at.is_some() {
                self.pulse_start = None;
                self.next_pulse = time + t.pulse_pause;
            } else {
                let to = self.goal_pos(g) - centre;
                if to.norm() > 1e-6 {
                    let d = to.normalize();
                    pulse_cmd = d * (t.pulse_amplitude * (std::f64::consts::PI * x).sin().powi(2));
                }
            }
        }
        // ... and the muscle force, which follows the command through its
        // activation dynamics (`MUSCLE_ACTIVATION`), so a cut-off push dies
        // out over tens of milliseconds instead of within one step.
        self.pulse_force += (pulse_cmd - self.pulse_force) * (dt / MUSCLE_ACTIVATION).min(1.0);
        force += Vector3::new(self.pulse_force.x, self.pulse_force.y, 0.0);

        // Wrist: keep the tray level about its long axis.
        let axis = axis3.normalize();
        let tilt = s.tray_up.cross(&Vector3::z());
        let tq = t.wrist_stiffness * tilt.dot(&axis)
            - t.wrist_damping * s.tray_angular_velocity.dot(&axis);
        let torque = if acting { axis * tq } else { Vector3::zeros() };

        self.last_force = force;
        HandAction { force, torque }
    }
}
