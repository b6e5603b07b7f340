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
//!   In a conflict neither acts: the partner holds its ground. Nor while
//!   the other pushes against its way beyond `opposition_deadband` (the felt
//!   force beyond the grip balance, less what of it pulls toward the goal:
//!   `DecisionState::push`): stepping aside for a sideways push is giving
//!   way, not keeping formation.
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
//!
//! # Code layout
//!
//! [`Partner::step`] runs the stages of one control step in order, each in
//! its own module, on state kept in component structs that `Partner` owns
//! (as rapier's physics pipeline does); each stage takes the components it
//! reads by reference and those it writes by `&mut`, so the data flow is
//! visible in the calls:
//!
//! 1. [`perception`]: the tray frame (`u`, `w`, centre) of the step
//!    ([`perception::Frame`]) and the reaction delay line of the percepts the
//!    decisions see ([`perception::DelayLine`]);
//! 2. [`decision`]: agreement, disagreement and urgency, concession, the hard
//!    partner's pulse trigger, stalls, direction inference, the own and
//!    assist weights ([`decision::DecisionState`]; it starts pulses in
//!    [`hand::PulseState`] and reports a concession to the phase);
//! 3. [`phase`]: the protocol phase ([`phase::PhaseState`]);
//! 4. [`body`]: the body's velocity and position ([`body::BodyState`]);
//! 5. [`target`]: the hand target, rest, lift and gait
//!    ([`target::TargetState`], [`target::GaitState`]);
//! 6. [`hand`]: stiffness scale, spring-damper, load learning, grasp, pulses
//!    and wrist torque: the action on the tray ([`hand::HandState`]).
//!
//! [`Partner::inspect`] ([`inspect`]) reads the stages' state after a step
//! without changing it: the disagreement against its threshold, the timers,
//! the weights, the pulse, the stiffness (`comanip trace`).
//!
//! Per-trial constants a stage reads are in [`Env`]; the step's time and
//! which stages are on, the sensation and the tray frame, in [`Now`]. The order of every floating-point
//! operation and of the random draws (in [`Partner::new`] and the grasp
//! drift of each step) is that of the single function this replaced: the
//! simulated output is byte-identical.

use nalgebra::{Vector2, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use recording::{GoalConfig, Importance, Label, Phase};

use crate::noise::{reaction_time, OrnsteinUhlenbeck};
use crate::{Error, PartnerTraits};

mod body;
mod decision;
mod hand;
mod inspect;
mod perception;
mod phase;
mod target;

use body::BodyState;
use decision::DecisionState;
use hand::{HandState, PulseState};
pub use inspect::PartnerState;
use perception::{DelayLine, Frame};
use phase::PhaseState;
use target::{GaitState, TargetState};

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

/// A virtual partner for one trial. Build with [`Partner::new`], call
/// [`Partner::step`] once per physics step.
#[derive(Debug, Clone)]
pub struct Partner {
    t: PartnerTraits,
    ctx: TrialContext,
    config: GoalConfig,
    rng: ChaCha8Rng,
    timing: Timing,
    /// The first step has set up the components from the first sensation.
    started: bool,
    perception: DelayLine,
    decision: DecisionState,
    pulse: PulseState,
    phase: PhaseState,
    body: BodyState,
    target: TargetState,
    gait: GaitState,
    hand: HandState,
}

/// Shortest reaction to the beep (and to the lift cue), s: a voluntary arm
/// response to an auditory cue needs a premotor time of about 0.1-0.15 s
/// plus an electromechanical delay of 30-50 ms (lit: Botwinick & Thompson
/// 1966), so a trial's draw is truncated there (it was 0.08 s, and 5 % of
/// the partners reacted in under 0.15 s). The haptic delay of decisions
/// keeps 0.08 s: responses to a felt perturbation come earlier.
const REACTION_FLOOR: f64 = 0.15;

/// When the partner's stages switch on: drawn per trial in [`Partner::new`].
#[derive(Debug, Clone)]
struct Timing {
    /// Reaction to the beep (the intent is idle before it).
    onset: f64,
    /// Start of the lift.
    lift_onset: f64,
    /// Start of the own walking and of the body's compliance.
    move_onset: f64,
    /// The partner has reacted to the beep (updated every step).
    reacted: bool,
}

impl Timing {
    /// What the stages know of the step that senses `s`, with the tray
    /// frame `frame` computed from it, `dt` long.
    fn now<'a>(&self, s: &'a Sensation, frame: Frame, dt: f64) -> Now<'a> {
        let time = s.time;
        Now {
            time,
            dt,
            acting: time >= self.lift_onset,
            since: time - self.lift_onset,
            moving: time >= self.move_onset,
            s,
            frame,
        }
    }
}

/// What every stage knows of the current step: its time, which stages are
/// on, the sensation and the tray frame.
#[derive(Debug, Clone, Copy)]
struct Now<'a> {
    /// Time, s.
    time: f64,
    /// Control time step, s.
    dt: f64,
    /// Hands engaged (from the lift on).
    acting: bool,
    /// Time since the lift began, s.
    since: f64,
    /// Own walking and body compliance are on.
    moving: bool,
    /// What the partner senses now (undelayed: the impedance, the body's
    /// compliance and the hand target act on it at once).
    s: &'a Sensation,
    /// The tray frame of this step.
    frame: Frame,
}

/// The per-trial constants the stages read.
#[derive(Debug, Clone, Copy)]
struct Env<'a> {
    t: &'a PartnerTraits,
    ctx: &'a TrialContext,
    importance: Importance,
    timing: &'a Timing,
    goals: Goals<'a>,
}

/// The trial's goals (tray centre, world frame, m; index i is goal i+1).
#[derive(Debug, Clone, Copy)]
struct Goals<'a>(&'a [[f64; 2]]);

impl Goals<'_> {
    fn len(self) -> usize {
        self.0.len()
    }

    fn pos(self, g: usize) -> Vector2<f64> {
        let p = self.0[g];
        Vector2::new(p[0], p[1])
    }

    /// Cosine between `dir` and the way from `centre` to goal `g` (-1 when
    /// either is degenerate).
    fn cosine_to(self, g: usize, dir: Vector2<f64>, centre: Vector2<f64>) -> f64 {
        let to = self.pos(g) - centre;
        let (n, d) = (dir.norm(), to.norm());
        if n < 1e-9 || d < 1e-9 {
            return -1.0;
        }
        dir.dot(&to) / (n * d)
    }
}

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
        // The random draws, in this order (the recorded seeds reproduce a
        // trial only as long as it stays).
        let onset_delay = reaction_time(t.reaction_time, t.reaction_time_log_sigma, &mut rng)
            .clamp(REACTION_FLOOR, 0.8);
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
                        .clamp(REACTION_FLOOR, 0.8);
                (cue + lift_delay, onset)
            }
            // Lift on the reaction to the beep, push part-way through it.
            None => (onset, onset + t.push_onset_fraction * t.lift_duration),
        };
        // Tolerance of a stall before taking the lead (est: a second or two,
        // a lognormal spread like reaction times'); see `STALL_SPEED`.
        let patience = reaction_time(t.stall_patience, 0.3, &mut rng).clamp(0.3, 4.0);
        Ok(Partner {
            timing: Timing {
                onset,
                lift_onset,
                move_onset,
                reacted: false,
            },
            started: false,
            perception: DelayLine::new(delay_steps),
            decision: DecisionState::new(own_goal, follower, patience),
            pulse: PulseState::new(),
            phase: PhaseState::new(),
            body: BodyState::new(),
            target: TargetState::new(),
            gait: GaitState {
                step_frequency: t.step_frequency,
                phase: gait_phase,
            },
            hand: HandState::new(grasp_offset, grasp_drift),
            config,
            ctx,
            rng,
            t,
        })
    }

    /// Locks this partner's gait to another's: same step frequency, the
    /// given phase (radians of the step cycle, 0..4π covers one stride).
    pub fn lock_gait(&mut self, step_frequency: f64, phase: f64) {
        self.gait.step_frequency = step_frequency;
        self.gait.phase = phase;
    }

    /// Step frequency (Hz) used in this trial.
    #[must_use]
    pub fn step_frequency(&self) -> f64 {
        self.gait.step_frequency
    }

    /// Gait phase (radians of the step cycle).
    #[must_use]
    pub fn gait_phase(&self) -> f64 {
        self.gait.phase
    }

    /// The time (s) at which the partner reacts to the beep.
    #[must_use]
    pub fn onset_time(&self) -> f64 {
        self.timing.onset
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
        if !self.timing.reacted {
            return Label::IDLE;
        }
        match self.decision.current_goal() {
            Some(g) => Label::goal(g + 1),
            None => Label::IDLE,
        }
    }

    /// The current protocol phase.
    #[must_use]
    pub fn phase(&self) -> Phase {
        self.phase.phase
    }

    /// The force applied on the tray at the last step, world frame, N.
    #[must_use]
    pub fn last_force(&self) -> Vector3<f64> {
        self.hand.last_force
    }

    /// When the partner first conceded its own goal in this trial, if it did.
    #[must_use]
    pub fn first_concession(&self) -> Option<f64> {
        self.decision.first_concession
    }

    /// One control step: senses, decides, returns the action on the tray.
    /// The stages run in this order; each reads what the earlier ones wrote
    /// in this step.
    pub fn step(&mut self, s: &Sensation) -> HandAction {
        let frame = Frame::new(s, self.ctx.handle_to_centre);
        if !self.started {
            self.started = true;
            self.target.start(s.handle_position);
            self.body.start(s.handle_position, &frame);
            self.perception.start(&frame);
        }
        let seen = self
            .perception
            .sense(self.hand.last_interaction, s.handle_velocity, &frame);
        self.timing.reacted = s.time >= self.timing.onset;
        let now = self.timing.now(s, frame, self.ctx.dt);
        let env = Env {
            t: &self.t,
            ctx: &self.ctx,
            importance: self.config.importance,
            timing: &self.timing,
            goals: Goals(&self.ctx.goals),
        };
        // Decisions see the delayed percepts.
        decision::decide(
            &mut self.decision,
            &mut self.pulse,
            &mut self.phase,
            &env,
            &now,
            &seen,
        );
        self.phase.update(&env, &now, &self.decision, &seen);
        body::update(
            &mut self.body,
            &env,
            &now,
            &self.decision,
            self.phase.phase,
            self.hand.last_interaction,
        );
        let target =
            target::hand_target(&mut self.target, &mut self.gait, &mut self.body, &env, &now);
        self.hand
            .update_stiffness(&env, &now, &self.decision, self.phase.phase);
        hand::act(
            &mut self.hand,
            &mut self.pulse,
            &mut self.rng,
            &env,
            &now,
            &self.decision,
            &target,
        )
    }
}

/// What the stages' unit tests build their inputs from: the default study's
/// goals at 1 kHz, a partner that lifts at 0.5 s and moves from 0.85 s.
#[cfg(test)]
mod testkit {
    use super::*;

    pub(super) fn ctx() -> TrialContext {
        TrialContext {
            goals: vec![[1.84, -1.54], [2.4, 0.0], [1.84, 1.54]],
            beep_time: 0.5,
            arrival_radius: 0.15,
            gait_scale: 1.0,
            grasp_drift_scale: 1.0,
            dt: 0.001,
            handle_to_centre: 0.33,
            lift_cue: None,
        }
    }

    pub(super) fn timing() -> Timing {
        Timing {
            onset: 0.5,
            lift_onset: 0.5,
            move_onset: 0.85,
            reacted: true,
        }
    }

    pub(super) fn env<'a>(
        t: &'a PartnerTraits,
        ctx: &'a TrialContext,
        importance: Importance,
        timing: &'a Timing,
    ) -> Env<'a> {
        Env {
            t,
            ctx,
            importance,
            timing,
            goals: Goals(&ctx.goals),
        }
    }

    /// The sensation at `time` of a handle at `h` moving with `dh`, the tray
    /// axis along +y (the partner on the right-hand side, facing +x).
    pub(super) fn sensation(time: f64, h: Vector3<f64>, dh: Vector3<f64>) -> Sensation {
        Sensation {
            time,
            handle_position: h,
            handle_velocity: dh,
            tray_axis: Vector3::y(),
            tray_up: Vector3::z(),
            tray_angular_velocity: Vector3::zeros(),
        }
    }

    pub(super) fn now<'a>(timing: &Timing, ctx: &TrialContext, s: &'a Sensation) -> Now<'a> {
        timing.now(s, Frame::new(s, ctx.handle_to_centre), ctx.dt)
    }
}
