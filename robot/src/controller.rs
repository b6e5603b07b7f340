//! The controllers behind one trait, and the built-in ones.
//!
//! A [`Controller`] runs in the robot's outer loop (200 Hz or 1 kHz). It
//! sees only what the robot senses ([`Observation`]: its own wrist
//! force, its own end-effector motion, the tray's motion as the arm's
//! kinematics give it, and the partner's force *estimated* from those, all
//! `sensing_delay` old) and returns a [`Command`]: a lead velocity that the
//! admittance tracks when nobody pushes. The admittance itself stays on
//! under every controller, so a person can always override the robot.
//!
//! * [`Follower`]: lead 0, pure admittance (the usual pHRI baseline).
//! * [`Leader`]: leads to a fixed goal from the beep on.
//! * `travel` ([`RecognizerController::travel`]): the same rules without a
//!   recognizer (no goal is ever recognized), the baseline that measures
//!   what the recognizer adds.
//! * [`RecognizerController`]: runs [`recognizer::OnlineRecognizer`] on the
//!   robot's own signals (the person's handle force estimated from the
//!   robot's F/T sensor and the tray's acceleration, the person's handle
//!   motion from the tray's rigid geometry) and leads toward the recognized
//!   goal of the person, checking the recognizer against the tray's motion
//!   (see [`RecognizerTuning`]):
//!   - until it commits, the robot follows (admittance); it commits to the
//!     first goal the recognizer names for `confirm_time` *and* the tray's
//!     travel since the beep points at (once it has travelled
//!     `heading_travel`, 2 cm);
//!   - if the tray travels `follow_travel` (5 cm) before that, or patience
//!     runs out after it travelled, it leads where the tray travels (the
//!     person has led while it followed); if the tray has not moved by
//!     `patience`, the person is undecided: it leads to its own task goal;
//!   - it switches to another recognized goal only once that label has
//!     stood `switch_time` *while it leads* and the person's mean force
//!     (over `push_tau`) points at that goal more than at its target, and
//!     never while the tray nears its target;
//!   - when the person insists (a force that does not help the lead,
//!     against it or across it, above `insist_force` for `insist_time`) it
//!     yields, follows for `listen_time`, and then leads toward the goal a
//!     recognized label names (other than the one it yielded) or the one
//!     the person's force then points at best;
//!   - **axial give**: the part of its lead along the tray that pulls the
//!     handles apart fades out as the stretch it feels nears
//!     `stretch_bound` (6 N).
//!
//! Why the give: leading a follower person (who must infer the goal) to a
//! side goal, the robot's base moved along the tray axis at the lead speed
//! while the person's stance lags behind its hand until a side-step
//! (`agents`' stance reach), and the stretch built to 10-15 N in mid-carry
//! before the step released it (default study, trial t0028: 15.6 N at 3.3 s
//! after the beep). A human leader cannot do that: its own walk along the
//! tray fades within its reach (a stretch of `K * stance_reach`, 6-9 N), so
//! 6 N is the low end of what a human leader's stance allows. Default study,
//! model `comanip train --data D --model adaboost --seed 2023`, 71 follower
//! people, median peak stretch without the give / with bounds 4, 5, 6, 8,
//! 10, 12 N: 6.81 / 5.2, 5.3, 5.36, 5.5, 5.6, 5.9 N (the same person with a
//! human leader: 6.59 N), reaching a goal 97.2 / 94.4, 94.4, 95.8, 95.8,
//! 95.8, 97.2 % (timeouts 2.8 % at 6 N as without, one trial more at 8 and
//! 10 N: they come and go with single trials); hard people reach their goal
//! in 99.2 / 98.8 % (6 N), time to goal 5.56 s either way. Giving way in
//! compression too (the lead toward the person fading as the tray is
//! pushed together) was tried and left out: at 8 N, 7 % timeouts (the tray
//! turned on the approach and the robot could no longer push it there).
//! Lowering the cruising speed while the person holds back along the lead
//! (pace matching, 1.5-2 N deadband) changed nothing (6.77-6.82 N): the
//! stretch is along the tray, not along the way.
//!
//! Why the checks: the recognizer is trained on human-human dyads, and with
//! the robot as partner its early labels depend on the model's seed. Default
//! study, 251 hard people, AdaBoost FS1 W60 LDA models trained with `comanip
//! train --seed S` on the default dataset: without the checks the person's
//! goal was reached in 96.0 / 75.7 / 86.9 % (seeds 2023 / 1 / 2; model 1
//! committed first to a wrong goal in 54 % of them, model 2023 in 16 %; model
//! 2 named g1 before the person moved at all; and a hard g2 person opposes a
//! lead toward the adjacent g1 with less than `insist_force`). The tray's
//! travel with the robot following pointed at the person's goal in 231 of 251
//! first commitments of model 1 and at another goal in 4. With the checks:
//! 99.2 / 98.0 / 96.8 % (time to goal 5.56 / 5.67 / 5.63 s), and on seeds not
//! used while designing them (5 / 11 / 42) 99.2 / 96.0 / 97.2 % (5.63 / 5.66
//! / 5.62 s; the bound, 1.2 x same-goal human dyads, 5.71 s). The recognizer
//! still makes most first commitments where it is good (182 of 251 hard
//! people with model 2023, 99 % of them right) and fewer where it is not (75
//! of 251 with model 1, the rest by travel). Tried: reading the person's
//! force only after following (`listen_time`) alone changed nothing (95.6 /
//! 73.7 / 86.9 %); models trained on closed-loop data of another seed's
//! people with a following or leading robot did not help (83.7-92.8 % and
//! 68.9-82.1 %).
//!
//! What the recognizer adds: the `travel` baseline (these rules, no
//! recognizer) reaches 99.2 % of hard people's goals too, in 5.64 s against
//! the recognizer's 5.56 s (model 2023), soft people's in 89.9 % against
//! 88.9 %. On this study a hard person who leads a following robot shows
//! the goal within 5 cm of travel; the recognizer, trained on human-human
//! dyads, names it 0.08 s earlier at the median and is checked, not
//! trusted.

use nalgebra::Vector2;
use recognizer::classifiers::AnyModel;
use recognizer::power::{DyadSample, HandleSample};
use recognizer::{OnlineRecognizer, Pipeline};
use recording::{Goal, Label};

use crate::Error;

/// What a controller knows of the trial besides the observations: the goal
/// layout and the protocol, nothing of the person.
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerContext {
    /// Goals (tray centre positions), world frame.
    pub goals: Vec<Goal>,
    /// Beep time, s.
    pub beep_time: f64,
    /// Arrival radius, m.
    pub arrival_radius: f64,
    /// Control period, s.
    pub control_dt: f64,
    /// The robot's own task goal (1-based), where it leads when nobody else
    /// decides.
    pub robot_goal: usize,
    /// Largest lead speed, m/s.
    pub lead_speed: f64,
    /// Largest lead acceleration, m/s².
    pub lead_accel: f64,
    /// Slow-down distance of the lead, m.
    pub lead_slowdown: f64,
}

/// What the robot senses at one control step (all `sensing_delay` old).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observation {
    /// Time of the readings, s.
    pub time: f64,
    /// Force the robot's wrist applies on the tray (F/T sensor), world, N.
    pub wrist_force: [f64; 3],
    /// The robot's handle (end-effector) position, world, m.
    pub handle_position: [f64; 3],
    /// The robot's handle velocity, world, m/s.
    pub handle_velocity: [f64; 3],
    /// Tray centre position (from the arm's kinematics and the tray's
    /// geometry), m.
    pub tray_position: [f64; 3],
    /// Tray centre velocity, m/s.
    pub tray_velocity: [f64; 3],
    /// Tray centre acceleration, low-passed, m/s².
    pub tray_acceleration: [f64; 3],
    /// The other handle's position, m.
    pub partner_position: [f64; 3],
    /// The other handle's velocity, m/s.
    pub partner_velocity: [f64; 3],
    /// The partner's force on the tray estimated from the wrist force and
    /// the tray's dynamics (`m a - F_robot - m g`, rotation neglected), N.
    pub partner_force: [f64; 3],
    /// `true` once the robot has lifted the tray (the admittance is on).
    pub carrying: bool,
}

/// A controller's output for one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Horizontal velocity the admittance tracks when no force is felt, m/s
    /// (its magnitude is capped at the robot's lead speed).
    pub lead: [f64; 2],
}

impl Command {
    /// Lead 0: pure admittance.
    pub const FOLLOW: Command = Command { lead: [0.0, 0.0] };
}

/// A robot controller. Implement it to try your own; the robot calls
/// [`Controller::step`] once per control period. A panic or a non-finite
/// command ends the trial with an error naming the controller and the time.
pub trait Controller: Send {
    /// The controller's name (as chosen on the command line).
    fn name(&self) -> String;
    /// The command for the next control period.
    fn step(&mut self, obs: &Observation) -> Command;
    /// The goal (1-based) the controller currently leads to, if any.
    fn target(&self) -> Option<usize>;
    /// Names of the controller's internal state columns, logged after
    /// [`crate::arm::LOG_COLUMNS`]; a name that repeats one of those or
    /// another of these is refused when the robot is built.
    fn state_names(&self) -> Vec<&'static str> {
        Vec::new()
    }
    /// The internal state, in [`Controller::state_names`] order.
    fn state(&self, _out: &mut Vec<f64>) {}
}

/// A rate- and speed-limited lead velocity toward a goal, slowing down
/// within `lead_slowdown` and zero within half the arrival radius.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LeadProfile {
    lead: Vector2<f64>,
}

impl LeadProfile {
    /// The lead velocity after one control step toward `goal` (or toward
    /// rest when `None`), from the tray centre `centre`.
    pub fn step(
        &mut self,
        ctx: &ControllerContext,
        centre: [f64; 3],
        goal: Option<usize>,
    ) -> [f64; 2] {
        let desired = match goal.and_then(|g| ctx.goals.get(g - 1)) {
            Some(g) => {
                let to = Vector2::new(g.position[0] - centre[0], g.position[1] - centre[1]);
                let d = to.norm();
                if d < 0.5 * ctx.arrival_radius {
                    Vector2::zeros()
                } else {
                    to / d * ctx.lead_speed * (d / ctx.lead_slowdown).min(1.0)
                }
            }
            None => Vector2::zeros(),
        };
        let dv = desired - self.lead;
        let max = ctx.lead_accel * ctx.control_dt;
        self.lead += if dv.norm() > max {
            dv * (max / dv.norm())
        } else {
            dv
        };
        [self.lead.x, self.lead.y]
    }

    /// The current lead velocity.
    #[must_use]
    pub fn current(&self) -> [f64; 2] {
        [self.lead.x, self.lead.y]
    }
}

/// Pure admittance: the robot never leads.
#[derive(Debug, Clone, Default)]
pub struct Follower;

impl Controller for Follower {
    fn name(&self) -> String {
        "follower".into()
    }
    fn step(&mut self, _obs: &Observation) -> Command {
        Command::FOLLOW
    }
    fn target(&self) -> Option<usize> {
        None
    }
}

/// Which goal a [`Leader`] walks to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LeaderGoal {
    /// The person's goal (an oracle: the robot is told it; the upper bound
    /// of what recognition could give). A follower person has none: the
    /// robot's own task goal.
    Person,
    /// A goal other than the person's (the next one): a conflict by design.
    Wrong,
    /// The robot's own task goal (the same as the person's or not).
    Own,
    /// A fixed goal, 1-based.
    Fixed(usize),
}

/// Leads to a fixed goal from a reaction time after the beep on.
#[derive(Debug, Clone)]
pub struct Leader {
    ctx: ControllerContext,
    goal: usize,
    label: String,
    lead: LeadProfile,
    /// Delay from the beep to the start of the lead, s.
    pub reaction: f64,
}

impl Leader {
    /// A leader to `goal` (1-based, checked against the layout).
    pub fn new(ctx: ControllerContext, goal: usize, label: String) -> Result<Leader, Error> {
        if goal == 0 || goal > ctx.goals.len() {
            return Err(Error::Param {
                field: "controller".into(),
                message: format!(
                    "leader goal {goal} does not exist: expected 1..={}",
                    ctx.goals.len()
                ),
            });
        }
        Ok(Leader {
            ctx,
            goal,
            label,
            lead: LeadProfile::default(),
            reaction: 0.25,
        })
    }
}

impl Controller for Leader {
    fn name(&self) -> String {
        self.label.clone()
    }
    fn step(&mut self, obs: &Observation) -> Command {
        let go = obs.carrying && obs.time >= self.ctx.beep_time + self.reaction;
        let lead = self
            .lead
            .step(&self.ctx, obs.tray_position, go.then_some(self.goal));
        Command { lead }
    }
    fn target(&self) -> Option<usize> {
        Some(self.goal)
    }
    // No state columns of its own: its lead is the log's `lead_x`,
    // `lead_y` (the command).
}

/// Tuning of the [`RecognizerController`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecognizerTuning {
    /// How long a recognized goal must persist before the robot commits to
    /// it (or switches to it), s.
    pub confirm_time: f64,
    /// How long another recognized goal must persist before the robot,
    /// already leading toward one, switches to it, s.
    pub switch_time: f64,
    /// How long after the beep the person may stay undecided (recognized
    /// idle) before the robot leads to its own goal, s.
    pub patience: f64,
    /// Estimated partner force against the lead direction above which the
    /// person counts as insisting, N.
    pub insist_force: f64,
    /// How long the person must insist before the robot yields (stops
    /// leading until the recognizer names another goal), s.
    pub insist_time: f64,
    /// After yielding, how long the robot follows (leads nowhere) and
    /// listens: a goal the recognizer names for `confirm_time` in that time
    /// (other than the one yielded) becomes the target; if none does, the
    /// goal the person's force then points at best, s.
    pub listen_time: f64,
    /// Once the tray has travelled this far from where it was at the beep
    /// (the robot following until it commits), the robot commits first
    /// only to a recognized goal that the travel points at best, m.
    pub heading_travel: f64,
    /// Once the tray has travelled this far (the person leading while the
    /// robot follows) with no goal committed, the robot leads where it
    /// travels, whatever the recognizer says, m.
    pub follow_travel: f64,
    /// Time constant of the person's mean force that a switch is checked
    /// against (longer than a gait cycle, about 0.55 s), s.
    pub push_tau: f64,
    /// Axial give: the stretch (internal force along the tray, estimated
    /// from the wrist force and the person's) at which the part of the lead
    /// along the tray that builds it has faded out, N. `f64::INFINITY`
    /// turns the give off.
    pub stretch_bound: f64,
    /// Time constant of the stretch estimate the give reads, s.
    pub stretch_tau: f64,
}

impl Default for RecognizerTuning {
    fn default() -> Self {
        RecognizerTuning {
            confirm_time: 0.1,
            switch_time: 2.0,
            patience: 1.5,
            insist_force: 8.0,
            insist_time: 0.3,
            listen_time: 0.3,
            heading_travel: 0.02,
            follow_travel: 0.05,
            push_tau: 1.0,
            stretch_bound: 6.0,
            stretch_tau: 0.1,
        }
    }
}

/// Leads toward the person's recognized goal; see the [module docs](self).
pub struct RecognizerController<'a> {
    ctx: ControllerContext,
    tuning: RecognizerTuning,
    /// `None`: the `travel` baseline, the same rules with a recognizer that
    /// never names a goal.
    online: Option<OnlineRecognizer<'a, AnyModel>>,
    /// Push the recognizer every `every` control steps (its sample rate).
    every: usize,
    n: usize,
    recognized: Label,
    commit: Commitment,
    insist: f64,
    /// When the robot last yielded (it listens until `listen_time` later).
    yielded_at: Option<f64>,
    /// The tray's position at the beep.
    start: Option<[f64; 3]>,
    /// The person's horizontal force, averaged over `push_tau`.
    push: Vector2<f64>,
    /// The stretch along the tray, averaged over `stretch_tau`, N.
    stretch: f64,
    lead: LeadProfile,
}

impl<'a> RecognizerController<'a> {
    /// A controller over a trained pipeline. The pipeline's goal count must
    /// match the layout, and its sample rate must divide the control rate.
    pub fn new(
        pipe: &'a Pipeline<AnyModel>,
        ctx: ControllerContext,
        tuning: RecognizerTuning,
    ) -> Result<RecognizerController<'a>, Error> {
        let control_rate = 1.0 / ctx.control_dt;
        let ratio = control_rate / pipe.sample_rate_hz;
        if (ratio - ratio.round()).abs() > 1e-6 || ratio.round() < 1.0 {
            return Err(Error::Param {
                field: "model".into(),
                message: format!(
                    "the model was trained at {} Hz, which does not divide the control rate {control_rate} Hz",
                    pipe.sample_rate_hz
                ),
            });
        }
        let online = OnlineRecognizer::new(pipe, &ctx.goals).map_err(|e| Error::Param {
            field: "model".into(),
            message: e.to_string(),
        })?;
        Ok(RecognizerController {
            online: Some(online),
            every: ratio.round() as usize,
            ..RecognizerController::travel(ctx, tuning)
        })
    }

    /// The recognizer-free baseline (`travel`): the same rules, with no
    /// recognized goal ever, so the robot follows until the tray has
    /// travelled `follow_travel` (or patience runs out) and then leads where
    /// the tray travelled, yields to insisting and leads where the person
    /// pushes. It measures what the recognizer adds to the rules.
    #[must_use]
    pub fn travel(ctx: ControllerContext, tuning: RecognizerTuning) -> Self {
        RecognizerController {
            ctx,
            tuning,
            online: None,
            every: 1,
            n: 0,
            recognized: Label::IDLE,
            commit: Commitment::default(),
            insist: 0.0,
            yielded_at: None,
            start: None,
            push: Vector2::zeros(),
            stretch: 0.0,
            lead: LeadProfile::default(),
        }
    }

    /// The person's intent as last recognized.
    #[must_use]
    pub fn recognized(&self) -> Label {
        self.recognized
    }

    /// The axial give: the part of `lead` along the tray that would build
    /// the stretch further fades out as the stretch nears `stretch_bound`
    /// (a person side-steps more slowly than a robot base moves; a human
    /// partner's walk along the tray is bounded by its reach in the same
    /// way). Updates the stretch estimate.
    fn axial_give(&mut self, obs: &Observation, lead: [f64; 2]) -> [f64; 2] {
        // Along the tray from the person's handle (1) to the robot's (2);
        // the stretch is positive when the handles are pulled apart.
        let axis = Vector2::new(
            obs.handle_position[0] - obs.partner_position[0],
            obs.handle_position[1] - obs.partner_position[1],
        );
        let len = axis.norm();
        if len < 1e-6 {
            return lead;
        }
        let u = axis / len;
        let f2 = Vector2::new(obs.wrist_force[0], obs.wrist_force[1]);
        let f1 = Vector2::new(obs.partner_force[0], obs.partner_force[1]);
        let s = (f2 - f1).dot(&u);
        let dt = self.ctx.control_dt;
        self.stretch += (s - self.stretch) * (dt / self.tuning.stretch_tau).min(1.0);
        let l = Vector2::from(lead);
        let along = l.dot(&u);
        // Moving away from the person stretches the tray.
        if along <= 0.0 || self.stretch <= 0.0 {
            return lead;
        }
        let keep = (1.0 - self.stretch / self.tuning.stretch_bound).clamp(0.0, 1.0);
        let l = l - u * (along * (1.0 - keep));
        [l.x, l.y]
    }
}

/// How much of the person's force `f` does not help the lead along the unit
/// vector `l`: the part against it and the part across it. A person who wants
/// a goal 40 degrees off the lead pulls mostly across the lead, not against
/// it: measured against the lead alone, a hard person was dragged for 3 s to
/// a wrong goal before the robot yielded (and, being hard, often gave in
/// first).
fn unhelpful_force(f: Vector2<f64>, l: Vector2<f64>) -> f64 {
    (f - l * f.dot(&l).max(0.0)).norm()
}

/// The goal (1-based) that the force `f` on the tray at `tray` points at
/// best, by its projection on the unit vector toward each goal (the paper's
/// projected force), leaving out `excluded`; `None` when no goal is left.
fn goal_pointed_at(
    goals: &[recording::Goal],
    tray: [f64; 3],
    f: Vector2<f64>,
    excluded: Option<usize>,
) -> Option<usize> {
    (1..=goals.len())
        .filter(|&i| Some(i) != excluded)
        .filter_map(|i| Some((i, projected_force(goals, tray, f, i)?)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(i, _)| i)
}

/// The force `f` on the tray at `tray` projected on the unit vector toward
/// goal `g` (1-based), N; `None` for no such goal or one under the tray.
fn projected_force(
    goals: &[recording::Goal],
    tray: [f64; 3],
    f: Vector2<f64>,
    g: usize,
) -> Option<f64> {
    let p = goals.get(g.checked_sub(1)?)?.position;
    let to = Vector2::new(p[0] - tray[0], p[1] - tray[1]);
    (to.norm() > 1e-6).then(|| f.dot(&to) / to.norm())
}

/// The goal the robot has committed to, and the recognized goal that may
/// replace it. [`Commitment::update`] commits to a recognized goal: the first one that persists for
/// `confirm_time` (the recognizer was trained on the first action phase, and
/// its first goal is its most reliable one: 86 % right for hard people on
/// the default study), another one only once it has persisted for
/// `switch_time` while the robot leads (a robot that switched after 0.1 s
/// followed every flip of the label and walked 75 % of hard people to
/// another goal), and never back to a goal it yielded from. Returns whether
/// the target changed.
#[derive(Debug, Clone, Copy)]
struct Commitment {
    /// The recognized label being timed, and since when it has stood.
    candidate: Label,
    since: f64,
    /// The goal (1-based) the robot leads toward.
    target: Option<usize>,
    /// The goal the robot last yielded from (the person insisted).
    yielded_from: Option<usize>,
    /// The target as last seen here, and since when it has been the target
    /// (it is also set outside [`Commitment::update`]).
    seen: Option<usize>,
    target_since: f64,
}

impl Default for Commitment {
    fn default() -> Self {
        Commitment {
            candidate: Label::IDLE,
            since: 0.0,
            target: None,
            yielded_from: None,
            seen: None,
            target_since: 0.0,
        }
    }
}

impl Commitment {
    /// Takes the label `recognized` at time `t`; returns whether the target
    /// changed. While `settling` (the tray is nearing the goal the robot
    /// leads to) the target is kept: the label then reads the dyad
    /// slowing down, which the recognizer never saw in training (it learns
    /// the first action phase), and on the default study 12 of the 18 hard
    /// people whose trial timed out had the robot switch away from their
    /// own, correctly recognized goal in its last metres.
    ///
    /// The first commitment (no target, nothing yielded) also needs the
    /// tray's travel since the beep to point at the goal (`heading`, `None`
    /// until it has travelled `heading_travel`); a switch from `c` to `g`
    /// needs `pushes_toward(g, c)`.
    fn update(
        &mut self,
        tuning: &RecognizerTuning,
        recognized: Label,
        t: f64,
        settling: bool,
        heading: Option<usize>,
        pushes_toward: &dyn Fn(usize, usize) -> bool,
    ) -> bool {
        if recognized != self.candidate {
            self.candidate = recognized;
            self.since = t;
        }
        if self.target != self.seen {
            self.seen = self.target;
            self.target_since = t;
        }
        let Some(g) = self.candidate.goal_index() else {
            return false;
        };
        // A switch needs the label to have stood `switch_time` while the
        // robot leads to its target, not since before: a label that had
        // stood from before the beep switched the robot away 0.5 s after it
        // had committed.
        let stood = if self.target.is_some() {
            t - self.since.max(self.target_since) >= tuning.switch_time
        } else {
            t - self.since >= tuning.confirm_time
        };
        if stood
            && self.target != Some(g)
            && self.yielded_from != Some(g)
            && !(settling && self.target.is_some())
            && !(self.target.is_none() && self.yielded_from.is_none() && heading != Some(g))
            && self.target.is_none_or(|c| pushes_toward(g, c))
        {
            self.target = Some(g);
            self.seen = self.target;
            self.target_since = t;
            self.yielded_from = None;
            true
        } else {
            false
        }
    }
}

impl Controller for RecognizerController<'_> {
    fn name(&self) -> String {
        if self.online.is_some() {
            "recognizer".into()
        } else {
            "travel".into()
        }
    }

    fn step(&mut self, obs: &Observation) -> Command {
        let dt = self.ctx.control_dt;
        if let Some(online) = self
            .online
            .as_mut()
            .filter(|_| self.n.is_multiple_of(self.every))
        {
            let person = HandleSample {
                force: obs.partner_force,
                position: obs.partner_position,
                velocity: obs.partner_velocity,
            };
            let me = HandleSample {
                force: obs.wrist_force,
                position: obs.handle_position,
                velocity: obs.handle_velocity,
            };
            // The person holds handle 1 (partner 1), the robot handle 2.
            let sample: DyadSample = [person, me];
            self.recognized = online.push(&sample)[0];
        }
        self.n += 1;
        let f_now = Vector2::new(obs.partner_force[0], obs.partner_force[1]);
        self.push += (f_now - self.push) * (dt / self.tuning.push_tau).min(1.0);
        let t = obs.time;
        let after_beep = obs.carrying && t >= self.ctx.beep_time;
        if !after_beep {
            return Command {
                lead: self.lead.step(&self.ctx, obs.tray_position, None),
            };
        }
        let settling = self
            .commit
            .target
            .and_then(|g| self.ctx.goals.get(g - 1))
            .is_some_and(|g| {
                let to = Vector2::new(
                    g.position[0] - obs.tray_position[0],
                    g.position[1] - obs.tray_position[1],
                );
                to.norm() < self.ctx.lead_slowdown
            });
        let start = *self.start.get_or_insert(obs.tray_position);
        let travel = Vector2::new(
            obs.tray_position[0] - start[0],
            obs.tray_position[1] - start[1],
        );
        let heading = (travel.norm() >= self.tuning.heading_travel)
            .then(|| goal_pointed_at(&self.ctx.goals, start, travel, None))
            .flatten();
        // Switching from goal `c` to `g`: only while the person pushes
        // toward `g` more than toward `c` (the projections of their force
        // averaged over `push_tau`: the instantaneous one sways with the
        // gait, and a centre-goal person's sway alone let a recognizer that
        // kept naming the adjacent goal switch away from it).
        let (goals, tray, f) = (&self.ctx.goals, obs.tray_position, self.push);
        let toward = |g| projected_force(goals, tray, f, g).unwrap_or(f64::NEG_INFINITY);
        let pushes_toward = |g: usize, c: usize| toward(g) > toward(c);
        if self.commit.update(
            &self.tuning,
            self.recognized,
            t,
            settling,
            heading,
            &pushes_toward,
        ) {
            self.insist = 0.0;
        }
        // Patience is over and the recognizer has named no goal the tray's
        // travel agrees with: lead where the person has moved the tray (the
        // robot followed until now), or, if it has not moved, the person is
        // undecided: lead to the robot's own goal.
        if self.commit.target.is_none()
            && self.commit.yielded_from.is_none()
            && (t - self.ctx.beep_time >= self.tuning.patience
                || travel.norm() >= self.tuning.follow_travel)
        {
            self.commit.target = Some(heading.unwrap_or(self.ctx.robot_goal));
        }
        // The person insists against the lead: yield (follow).
        let lead_now = Vector2::from(self.lead.current());
        if self.commit.target.is_some() && lead_now.norm() > 0.05 {
            let f = Vector2::new(obs.partner_force[0], obs.partner_force[1]);
            let against = unhelpful_force(f, lead_now / lead_now.norm());
            if against > self.tuning.insist_force {
                self.insist += dt;
            } else {
                self.insist = (self.insist - dt).max(0.0);
            }
            if self.insist >= self.tuning.insist_time {
                self.commit.yielded_from = self.commit.target.take();
                self.insist = 0.0;
                self.yielded_at = Some(t);
            }
        }
        // Yielded and listening: the recognizer may name the person's goal
        // (the commitment takes it); if it has not by `listen_time`, lead
        // toward the goal the person's force points at best (the paper's
        // projected force), other than the one yielded. The force is read
        // after following, not while fighting the lead: a person resisting a
        // lead toward the adjacent goal pushes past their own goal, and
        // read then, a centre-goal person was led to the far side.
        if let Some(at) = self.yielded_at {
            if self.commit.target.is_some() {
                self.yielded_at = None;
            } else if t - at >= self.tuning.listen_time {
                self.yielded_at = None;
                let f = Vector2::new(obs.partner_force[0], obs.partner_force[1]);
                self.commit.target = goal_pointed_at(
                    &self.ctx.goals,
                    obs.tray_position,
                    f,
                    self.commit.yielded_from,
                );
            }
        }
        let lead = self
            .lead
            .step(&self.ctx, obs.tray_position, self.commit.target);
        Command {
            lead: self.axial_give(obs, lead),
        }
    }

    fn target(&self) -> Option<usize> {
        self.commit.target
    }

    fn state_names(&self) -> Vec<&'static str> {
        // The lead is the log's `lead_x`, `lead_y` (the command).
        vec!["recognized", "yielded_from", "insist"]
    }

    fn state(&self, out: &mut Vec<f64>) {
        out.push(f64::from(self.recognized.0));
        out.push(self.commit.yielded_from.map_or(0.0, |g| g as f64));
        out.push(self.insist);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx() -> ControllerContext {
        ControllerContext {
            goals: sim::paper_goals(),
            beep_time: 1.0,
            arrival_radius: 0.15,
            control_dt: 0.005,
            robot_goal: 2,
            lead_speed: 0.8,
            lead_accel: 0.8,
            lead_slowdown: 0.6,
        }
    }

    /// `update` with the tray's travel agreeing with the label and the
    /// person pushing toward any goal it switches to.
    fn up(c: &mut Commitment, tuning: &RecognizerTuning, l: Label, t: f64, settling: bool) -> bool {
        c.update(tuning, l, t, settling, l.goal_index(), &|_, _| true)
    }

    #[test]
    fn the_first_goal_waits_for_the_trays_travel_to_agree() {
        let tuning = RecognizerTuning::default();
        let any = |_: usize, _: usize| true;
        let mut c = Commitment::default();
        // g1 recognized from before the beep, the tray not yet moved: no
        // commitment however long it stands ...
        for i in 0..100 {
            let t = 1.0 + f64::from(i) * 0.005;
            assert!(!c.update(&tuning, Label::goal(1), t, false, None, &any));
        }
        // ... nor once the tray travels toward g2 ...
        assert!(!c.update(&tuning, Label::goal(1), 1.6, false, Some(2), &any));
        // ... the label naming g2 with it is taken at the confirm time.
        assert!(!c.update(&tuning, Label::goal(2), 1.7, false, Some(2), &any));
        assert!(c.update(
            &tuning,
            Label::goal(2),
            1.7 + tuning.confirm_time + 1e-9,
            false,
            Some(2),
            &any
        ));
        assert_eq!(c.target, Some(2));
    }

    #[test]
    fn a_switch_needs_the_label_to_stand_while_leading_and_the_person_to_push_toward_it() {
        let tuning = RecognizerTuning::default();
        let mut c = Commitment::default();
        // g1 has stood since 0.5 s; the robot commits to g2 at 1.5 s (say,
        // by patience, outside `update`).
        assert!(!up(&mut c, &tuning, Label::goal(1), 0.5, false));
        c.target = Some(2);
        let toward_g1 = |g: usize, _: usize| g == 1;
        let toward_g2 = |g: usize, _: usize| g == 2;
        assert!(!c.update(&tuning, Label::goal(1), 1.5, false, Some(1), &toward_g1));
        // Switch time counted from the commitment, not from 0.5 s.
        let t = 1.5 + tuning.switch_time;
        assert!(!c.update(
            &tuning,
            Label::goal(1),
            t - 0.01,
            false,
            Some(1),
            &toward_g1
        ));
        // Stood long enough, but the person pushes toward g2: kept.
        assert!(!c.update(
            &tuning,
            Label::goal(1),
            t + 0.01,
            false,
            Some(1),
            &toward_g2
        ));
        assert_eq!(c.target, Some(2));
        // Pushing toward g1: switched.
        assert!(c.update(
            &tuning,
            Label::goal(1),
            t + 0.02,
            false,
            Some(1),
            &toward_g1
        ));
        assert_eq!(c.target, Some(1));
    }

    #[test]
    fn the_first_goal_is_taken_at_once_and_another_only_after_the_switch_time() {
        let tuning = RecognizerTuning::default();
        let mut c = Commitment::default();
        // Idle commits to nothing.
        assert!(!up(&mut c, &tuning, Label::IDLE, 1.0, false));
        // g2 held for the confirm time: taken (targets are 1-based).
        assert!(!up(&mut c, &tuning, Label::goal(2), 1.2, false));
        assert!(!up(
            &mut c,
            &tuning,
            Label::goal(2),
            1.2 + tuning.confirm_time * 0.5,
            false
        ));
        assert!(up(
            &mut c,
            &tuning,
            Label::goal(2),
            1.2 + tuning.confirm_time + 1e-9,
            false
        ));
        assert_eq!(c.target, Some(2));
        // A flip to g1 shorter than the switch time changes nothing ...
        assert!(!up(&mut c, &tuning, Label::goal(1), 2.0, false));
        assert!(!up(
            &mut c,
            &tuning,
            Label::goal(1),
            2.0 + 0.9 * tuning.switch_time,
            false
        ));
        assert!(!up(
            &mut c,
            &tuning,
            Label::goal(2),
            2.0 + 0.95 * tuning.switch_time,
            false
        ));
        assert_eq!(c.target, Some(2));
        // ... one that persists does.
        assert!(!up(&mut c, &tuning, Label::goal(1), 5.0, false));
        assert!(up(
            &mut c,
            &tuning,
            Label::goal(1),
            5.0 + tuning.switch_time + 1e-9,
            false
        ));
        assert_eq!(c.target, Some(1));
    }

    #[test]
    fn a_goal_the_tray_is_nearing_is_kept_whatever_the_label_says() {
        let tuning = RecognizerTuning::default();
        let mut c = Commitment::default();
        assert!(!up(&mut c, &tuning, Label::goal(2), 1.0, false));
        assert!(up(
            &mut c,
            &tuning,
            Label::goal(2),
            1.0 + tuning.confirm_time + 1e-9,
            false
        ));
        // Near the goal another label persisting past the switch time does
        // not move the target ...
        assert!(!up(&mut c, &tuning, Label::goal(1), 3.0, true));
        assert!(!up(
            &mut c,
            &tuning,
            Label::goal(1),
            3.0 + 2.0 * tuning.switch_time,
            true
        ));
        assert_eq!(c.target, Some(2));
        // ... away from it, the same label does.
        assert!(up(
            &mut c,
            &tuning,
            Label::goal(1),
            3.0 + 2.0 * tuning.switch_time + 0.01,
            false
        ));
        assert_eq!(c.target, Some(1));
        // Settling keeps a target; it does not stop a first commitment.
        let mut c = Commitment::default();
        assert!(!up(&mut c, &tuning, Label::goal(3), 1.0, true));
        assert!(up(
            &mut c,
            &tuning,
            Label::goal(3),
            1.0 + tuning.confirm_time + 1e-9,
            true
        ));
    }

    #[test]
    fn a_pull_across_the_lead_counts_as_insisting_and_a_push_along_it_does_not() {
        let l = Vector2::new(1.0, 0.0);
        assert_eq!(unhelpful_force(Vector2::new(10.0, 0.0), l), 0.0);
        assert!((unhelpful_force(Vector2::new(-10.0, 0.0), l) - 10.0).abs() < 1e-12);
        // 10 N toward a goal 40 degrees off the lead: 6.4 N across it.
        let r = nalgebra::Rotation2::new(40f64.to_radians());
        let f = r * Vector2::new(10.0, 0.0);
        assert!((unhelpful_force(f, l) - 10.0 * 40f64.to_radians().sin()).abs() < 1e-12);
        // 10 N toward a goal 120 degrees off: all of it.
        let f = nalgebra::Rotation2::new(120f64.to_radians()) * Vector2::new(10.0, 0.0);
        assert!((unhelpful_force(f, l) - 10.0).abs() < 1e-12);
    }

    #[test]
    fn after_yielding_the_robot_leads_where_the_person_pushes() {
        let c = ctx();
        let tray = [0.5, 0.0, 0.9];
        // The goals of the test context lie ahead, to the right and the left.
        let toward = |g: usize| {
            let p = c.goals[g - 1].position;
            Vector2::new(p[0] - tray[0], p[1] - tray[1]).normalize()
        };
        for g in 1..=3 {
            assert_eq!(
                goal_pointed_at(&c.goals, tray, 6.0 * toward(g), None),
                Some(g)
            );
        }
        // The goal yielded from is never chosen, even if pushed toward.
        let other = goal_pointed_at(&c.goals, tray, 6.0 * toward(1), Some(1));
        assert!(other.is_some() && other != Some(1));
        let only: Vec<recording::Goal> = c.goals[..1].to_vec();
        assert_eq!(goal_pointed_at(&only, tray, toward(1), Some(1)), None);
    }

    #[test]
    fn a_yielded_goal_is_not_taken_back() {
        let tuning = RecognizerTuning::default();
        let mut c = Commitment {
            yielded_from: Some(2),
            ..Commitment::default()
        };
        for i in 0..1000 {
            assert!(!up(
                &mut c,
                &tuning,
                Label::goal(2),
                1.0 + f64::from(i) * 0.005,
                false
            ));
        }
        assert_eq!(c.target, None);
        // Another goal is taken at the confirm time (no target: not a switch).
        assert!(!up(&mut c, &tuning, Label::goal(1), 7.0, false));
        assert!(up(
            &mut c,
            &tuning,
            Label::goal(1),
            7.0 + tuning.confirm_time + 1e-9,
            false
        ));
        assert_eq!((c.target, c.yielded_from), (Some(1), None));
    }

    #[test]
    fn lead_profile_is_rate_and_speed_limited_and_stops_at_the_goal() {
        let c = ctx();
        let mut p = LeadProfile::default();
        let mut prev = [0.0, 0.0];
        let mut peak: f64 = 0.0;
        for _ in 0..2000 {
            let l = p.step(&c, [0.0, 0.0, 0.9], Some(2));
            let dv = (l[0] - prev[0]).hypot(l[1] - prev[1]);
            assert!(dv <= c.lead_accel * c.control_dt + 1e-12);
            peak = peak.max(l[0].hypot(l[1]));
            prev = l;
        }
        assert!((peak - 0.8).abs() < 1e-9, "{peak}");
        // Goal 2 is straight ahead (+x).
        assert!(prev[0] > 0.79 && prev[1].abs() < 1e-9);
        // At the goal the lead comes to rest.
        for _ in 0..400 {
            prev = p.step(&c, [2.4, 0.0, 0.9], Some(2));
        }
        assert_eq!(prev, [0.0, 0.0]);
    }

    #[test]
    fn the_axial_give_fades_a_lead_that_stretches_the_tray_and_nothing_else() {
        let mut r = RecognizerController::travel(ctx(), RecognizerTuning::default());
        let bound = r.tuning.stretch_bound;
        // The person at y = -0.33, the robot at +0.33: the tray axis is +y.
        // Both pull the handles apart with `s / 2` each: a stretch of `s`.
        let obs = |s: f64| Observation {
            time: 2.0,
            wrist_force: [0.0, 0.5 * s, 0.0],
            handle_position: [0.0, 0.33, 0.9],
            handle_velocity: [0.0; 3],
            tray_position: [0.0, 0.0, 0.9],
            tray_velocity: [0.0; 3],
            tray_acceleration: [0.0; 3],
            partner_position: [0.0, -0.33, 0.9],
            partner_velocity: [0.0; 3],
            partner_force: [0.0, -0.5 * s, 0.0],
            carrying: true,
        };
        let settle = |r: &mut RecognizerController, s: f64, lead: [f64; 2]| {
            let mut out = lead;
            for _ in 0..400 {
                out = r.axial_give(&obs(s), lead);
            }
            out
        };
        // No stretch: the lead is left alone.
        assert_eq!(settle(&mut r, 0.0, [0.6, 0.5]), [0.6, 0.5]);
        // Half the bound: half of the part away from the person is kept,
        // all of the part across the tray.
        let l = settle(&mut r, 0.5 * bound, [0.6, 0.5]);
        assert!(
            (l[0] - 0.6).abs() < 1e-9 && (l[1] - 0.25).abs() < 1e-6,
            "{l:?}"
        );
        // At the bound the part away from the person is gone ...
        let l = settle(&mut r, bound, [0.6, 0.5]);
        assert!((l[0] - 0.6).abs() < 1e-9 && l[1].abs() < 1e-6, "{l:?}");
        // ... but a lead toward the person (easing the stretch) is kept,
        assert_eq!(settle(&mut r, bound, [0.6, -0.5]), [0.6, -0.5]);
        // and a compressed tray does not hold back a lead away from it.
        assert_eq!(settle(&mut r, -bound, [0.6, 0.5]), [0.6, 0.5]);
    }

    #[test]
    fn leader_waits_for_the_beep_and_rejects_a_missing_goal() {
        assert!(Leader::new(ctx(), 4, "leader".into()).is_err());
        let mut l = Leader::new(ctx(), 3, "leader".into()).unwrap();
        let mut obs = Observation {
            time: 0.5,
            wrist_force: [0.0; 3],
            handle_position: [0.0; 3],
            handle_velocity: [0.0; 3],
            tray_position: [0.0, 0.0, 0.9],
            tray_velocity: [0.0; 3],
            tray_acceleration: [0.0; 3],
            partner_position: [0.0; 3],
            partner_velocity: [0.0; 3],
            partner_force: [0.0; 3],
            carrying: true,
        };
        assert_eq!(l.step(&obs).lead, [0.0, 0.0]);
        obs.time = 1.5;
        let c = l.step(&obs);
        // Goal 3 lies at +40 degrees: the lead points there.
        assert!(c.lead[0] > 0.0 && c.lead[1] > 0.0, "{:?}", c.lead);
        assert_eq!(l.target(), Some(3));
    }
}
