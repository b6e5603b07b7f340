//! Decision: what the partner makes of its delayed percepts.
//!
//! From the [`Percept`] a reaction delay old (own applied interaction force,
//! the handle's velocity, the tray centre) and the goals it computes, in this
//! order:
//!
//! 1. whether the dyad agrees on the way ([`DecisionState::agreement`]);
//! 2. the opposing effort ([`DecisionState::effort`]);
//! 3. from the lift's end (`moving`) until the release: the disagreement
//!    integral with its urgency and, past the threshold, the concession and
//!    the goal adopted ([`DecisionState::disagree`],
//!    [`DecisionState::concede`]); the hard partner's pulse trigger
//!    ([`DecisionState::pulse_trigger`]); stalls and taking the lead
//!    ([`DecisionState::stall`]); the direction a following partner infers
//!    ([`DecisionState::perceive_direction`]);
//! 4. the own-goal and assist weights `a_own`, `a_inf`
//!    ([`DecisionState::weights`]).
//!
//! It writes only [`DecisionState`], starts pulses in [`PulseState`] and
//! tells the phase of a concession ([`PhaseState::on_concession`]).

use nalgebra::Vector2;
use recording::{Importance, Phase};

use super::hand::PulseState;
use super::perception::Percept;
use super::phase::PhaseState;
use super::{Env, Goals, Now};
use crate::PartnerTraits;

/// Speed toward the own goal (m/s) above which the partner perceives the
/// dyad as making progress toward it.
const PROGRESS_SPEED: f64 = 0.2;

/// Speed (m/s) and cosine to a goal above which a partner feels the tray
/// head roughly there: the looser test of a following partner's belief (its
/// stall, and whether a conceder's adoption is borne out).
const COMING_SPEED: f64 = 0.15;
const COMING_COSINE: f64 = 0.9;

/// Cosine between the tray's motion and the way to the partner's goal above
/// which the partner takes the tray to go its way (about 14 degrees): it
/// agrees on the way, counts no disagreement (the other is yielding) and
/// counts only the force across the goal as effort. Stricter than
/// `COMING_COSINE`, so that a dyad between two adjacent goals (20 degrees
/// off each) still negotiates: with `COMING_COSINE` there (26 degrees) both
/// partners of such a conflict took the tray to come their way, no
/// disagreement built up until it left the compromise, and adjacent-goal
/// conflicts took a median 3.1 s from the beep to the first concession
/// against 1.6 s for goals 80 degrees apart (`docs/agent-model.md`).
/// People judge their direction of travel to 1-2 degrees (Warren & Hannon
/// 1988).
const AGREE_COSINE: f64 = 0.97;

/// Scales of the direction percept of a following partner (a follower, or
/// one that conceded): its two cues, the motion it sees and feels at the
/// handle (m/s) and the felt force (N), each divided by its scale, add into
/// one direction signal, low-passed over `perception_time`; the partner
/// infers a goal once the signal passes `DIRECTION_THRESHOLD`.
///
/// The force cue passes at 2 N: the direction of a felt force is judged
/// poorly (Bergmann Tiest & Kappers 2015), and in a conflict it is mostly
/// the stretch along the tray axis, which points at a side goal whatever
/// the other wants (`docs/agent-model.md`). The motion cue passes at
/// 0.06 m/s, about 1.8 cm of travel within the 0.3 s percept: an imposed
/// movement of the arm is felt, with its direction, after a few millimetres
/// of hand travel (0.2-0.8 degrees at the shoulder and elbow, Hall &
/// McCloskey 1983), and telling goals 40 degrees apart needs several times
/// that. It was 0.5 m/s (the cue passing at 0.2 m/s, 6 cm of travel), which
/// weighted the motion a third as much as this against the force and left
/// followers committing after a median 12.6 cm of travel and conceders
/// adopting from the stretch (session 14 in `docs/agent-model.md`).
const MOTION_SCALE: f64 = 0.15;
const FORCE_SCALE: f64 = 5.0;
const DIRECTION_THRESHOLD: f64 = 0.4;

/// Time over which the urgency to resolve a stalemate doubles, s (est).
const URGENCY_TIME: f64 = 3.0;

/// Tray speed below which the dyad stands still, m/s.
pub(super) const STALL_SPEED: f64 = 0.05;

/// Time for which a conceded own goal is excluded from the inference, s:
/// about a reaction time plus the arm's relaxing after the concession, while
/// the tray still carries the motion toward the goal just given up (the
/// partner's own doing, not a lead). Longer, it hid the one lead that
/// matters after two concessions at once: the other, having given in too,
/// walks toward the goal this partner gave up, and the partner inferred a
/// third goal instead for 2 s (`docs/agent-model.md`).
const EXCLUDE_TIME: f64 = 0.5;

/// The tray, as the partner perceives it, moves faster than `COMING_SPEED`
/// and within `cosine` of the way to goal `g`.
fn moves_toward(goals: Goals, g: usize, seen: &Percept, cosine: f64) -> bool {
    seen.velocity.norm() > COMING_SPEED && goals.cosine_to(g, seen.velocity, seen.centre) > cosine
}

/// Smallest share of the way to a goal along the tray axis (the sine of its
/// angle from straight across the tray, 20 degrees) for the goal to lie to
/// one side of the dyad.
const SIDE_SHARE: f64 = 0.34;

/// The tray, as the partner perceives it, gives way toward the side of
/// goal `g`: it moves along its own axis, faster than `COMING_SPEED`, the
/// way the goal lies. A conflict's stretch is along the tray axis, so this
/// is how the other's giving in is felt while the tray still heads between
/// the two goals: the other's end comes along.
fn gives_way_toward(goals: Goals, g: usize, seen: &Percept) -> bool {
    let to = goals.pos(g) - seen.centre;
    if to.norm() < 1e-6 {
        return false;
    }
    let side = to.normalize().dot(&seen.axis);
    side.abs() > SIDE_SHARE && seen.velocity.dot(&seen.axis) * side.signum() > COMING_SPEED
}

/// The way to goal `g` from the perceived tray centre: its direction, and
/// whether the tray makes progress along it (faster than
/// [`PROGRESS_SPEED`], within [`AGREE_COSINE`]). `None` at the goal.
fn way(goals: Goals, g: usize, seen: &Percept) -> Option<(Vector2<f64>, bool)> {
    let to = goals.pos(g) - seen.centre;
    if to.norm() < 1e-6 {
        return None;
    }
    let d = to.normalize();
    let progress = seen.velocity.dot(&d) > PROGRESS_SPEED
        && goals.cosine_to(g, seen.velocity, seen.centre) > AGREE_COSINE;
    Some((d, progress))
}

/// How much of the force `f` works against a way of direction `d`: while
/// the tray makes progress along it only its part across `d`, else all of
/// it.
fn against(d: Vector2<f64>, progress: bool, f: Vector2<f64>) -> f64 {
    if progress {
        (f - d * f.dot(&d)).norm()
    } else {
        f.norm()
    }
}

/// What the partner has decided and the timers its decisions run on.
#[derive(Debug, Clone)]
pub(super) struct DecisionState {
    /// 0-based own goal.
    pub(super) own_goal: Option<usize>,
    /// How many times the partner gave up a goal it held (its own, or one
    /// it adopted): each time it commits harder to the next (a change of
    /// mind costs more the more often one has changed it).
    pub(super) concessions: u32,
    /// Time the tray has not come toward the own goal, s (urgency).
    pub(super) stuck_timer: f64,
    /// Time the partner has been in a stall (the dyad standing still, or, for
    /// a following partner, not heading where it believes), s.
    pub(super) stall_timer: f64,
    /// How long this person tolerates a stall before taking the lead, s.
    pub(super) patience: f64,
    /// Weight of walking toward the own goal (0..1).
    pub(super) a_own: f64,
    /// Weight of assisting toward the inferred goal (0..1).
    pub(super) a_inf: f64,
    /// When the partner conceded the goal it held, while it follows.
    pub(super) conceded_at: Option<f64>,
    /// The first concession of the trial (reported in the outcome).
    pub(super) first_concession: Option<f64>,
    /// A conceded own goal is excluded from the inference until then.
    pub(super) exclude_until: f64,
    /// Leaky integral of the opposing effort, N s.
    pub(super) disagreement: f64,
    /// Time the hard partner's effort has stayed above the pulse trigger, s.
    pub(super) effort_timer: f64,
    /// A hard partner feels opposition: it stiffens and pulses.
    pub(super) in_conflict: bool,
    /// The partner takes the dyad to agree on the way (delayed percepts: the
    /// tray moves within `AGREE_COSINE` of where it walks, no push-pull, a
    /// calm disagreement integral): yaw and length keeping act.
    pub(super) agreeing: bool,
    /// Time the hard partner's effort has stayed below the pulse trigger, s.
    pub(super) calm_timer: f64,
    /// Perceived direction of the dyad (followers and conceded partners).
    pub(super) perceived: Vector2<f64>,
    /// 0-based goal inferred from the perceived direction.
    pub(super) inferred: Option<usize>,
    /// Time the inferred goal has stood, s.
    pub(super) confident_timer: f64,
    /// The percept of the last step (for inspection).
    pub(super) seen: Option<Percept>,
    /// The felt load along the tray axis (toward the other) when the
    /// partner began to move: the balance of the two grips the dyad settled
    /// on, which [`DecisionState::push`] leaves out (as length keeping does
    /// with the body's `axial_ref`), N. `None` until then.
    pub(super) grip: Option<f64>,
}

impl DecisionState {
    /// At the start of a trial: a partner with `own_goal` (none for a
    /// `follower`) that tolerates a stall for `patience` seconds.
    pub(super) fn new(own_goal: Option<usize>, follower: bool, patience: f64) -> Self {
        DecisionState {
            own_goal,
            concessions: 0,
            stuck_timer: 0.0,
            stall_timer: 0.0,
            patience,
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
            perceived: Vector2::zeros(),
            inferred: None,
            confident_timer: 0.0,
            seen: None,
            grip: None,
        }
    }

    /// 0-based goal the partner currently works toward or believes in.
    pub(super) fn current_goal(&self) -> Option<usize> {
        if self.conceded_at.is_none() && self.own_goal.is_some() {
            self.own_goal
        } else {
            self.inferred
        }
    }

    /// The goal the partner walks toward: its own while it drives toward
    /// it, else the one it has inferred and assists.
    pub(super) fn walking_goal(&self) -> Option<usize> {
        if self.a_own > 0.0 {
            self.own_goal
        } else {
            self.inferred.filter(|_| self.a_inf > 0.0)
        }
    }

    /// The partner follows: a follower, or one that conceded.
    pub(super) fn following(&self) -> bool {
        self.own_goal.is_none() || self.conceded_at.is_some()
    }

    /// Best-matching goal for a direction at `time`, excluding an own goal
    /// conceded less than `EXCLUDE_TIME` ago.
    fn infer(
        &self,
        goals: Goals,
        dir: Vector2<f64>,
        centre: Vector2<f64>,
        time: f64,
    ) -> Option<usize> {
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
        for g in 0..goals.len() {
            if Some(g) == excluded {
                continue;
            }
            let to = goals.pos(g) - centre;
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

    /// Agreement on the way: the tray goes where the partner walks, no
    /// push-pull is on (a hard partner's conflict state, or the other's
    /// push against the own way beyond the deadband, [`DecisionState::push`]),
    /// and no disagreement is still on its mind (after a struggle the winner
    /// takes a while to trust the agreement).
    ///
    /// Until session 22 only the hard partner's conflict state (0.3 s of
    /// effort above the pulse trigger) stood for the push-pull, and a
    /// partner whose goal lay ahead, which its urgency never charges while
    /// the tray comes its way, agreed while the other pushed the tray
    /// sideways: its length keeping stepped aside to relieve the push, the
    /// tray veered past the 14 degrees of [`AGREE_COSINE`], the agreement
    /// ended, the push built up again, and so on: three exchanges of 11-16
    /// N before the soft partner gave in (t0077); of the 55 hard-soft
    /// conflicts with the hard goal ahead, 27 had a single exchange.
    pub(super) fn agreement(&mut self, t: &PartnerTraits, goals: Goals, seen: &Percept) {
        let walking_to = self.walking_goal();
        let calm = self.disagreement < 0.2 * t.concession_threshold;
        let pushed = self.push(goals, seen) > t.opposition_deadband;
        self.agreeing = !self.in_conflict
            && !pushed
            && calm
            && walking_to.is_some_and(|g| moves_toward(goals, g, seen, AGREE_COSINE));
    }

    /// The other's push against the own way, N: for a partner that holds
    /// its own goal, the felt force beyond the grip balance it began to
    /// move with ([`DecisionState::grip`]), measured like the effort (only
    /// its part across the goal direction while the tray makes progress
    /// there), less what of it pulls toward the goal: a partner ahead on
    /// the way (a same-goal dyad walking diagonally, one of them off a
    /// reaction time later) pulls the one behind along, and that one keeps
    /// its formation and catches up. Taken off rather than judged by the
    /// sign of the pull, so the push does not jump to zero when a sideways
    /// push turns a little forward (it did, by 6 N in t0077). Counted from
    /// the settled grip, not from zero, because a firm grip (`grasp_offset`
    /// 1 N, spread 2 N) is felt as a steady squeeze along the tray that
    /// nobody takes for a push: counted from zero, a hard leader stopped
    /// agreeing with its follower before it took a step (t0085). Zero for
    /// everyone else.
    pub(super) fn push(&self, goals: Goals, seen: &Percept) -> f64 {
        let (Some(g), None, Some(grip)) = (self.own_goal, self.conceded_at, self.grip) else {
            return 0.0;
        };
        let Some((d, progress)) = way(goals, g, seen) else {
            return 0.0;
        };
        let felt = -seen.applied - seen.axis * grip;
        (against(d, progress, felt) - felt.dot(&d).max(0.0)).max(0.0)
    }

    /// Disagreement effort. While the tray makes progress toward the own
    /// goal, only the part of the interaction force across the goal
    /// direction counts: a difference in preferred speed (force along the
    /// shared direction) is low-level coordination, not a conflict about
    /// the goal. When the tray is stuck or goes elsewhere, all of the
    /// effort counts (pushing toward the goal and getting nowhere).
    pub(super) fn effort(&self, goals: Goals, seen: &Percept) -> f64 {
        match self.own_goal {
            Some(g) if self.conceded_at.is_none() => {
                way(goals, g, seen).map_or(0.0, |(d, progress)| against(d, progress, seen.applied))
            }
            _ => seen.applied.norm(),
        }
    }

    /// Disagreement: leaky integral of the effort above the deadband, with
    /// the urgency; past the threshold the partner concedes.
    pub(super) fn disagree(
        &mut self,
        env: &Env,
        now: &Now,
        seen: &Percept,
        effort: f64,
        pulse: &mut PulseState,
        phase: &mut PhaseState,
    ) {
        let t = env.t;
        let dt = now.dt;
        if let (None, Some(g)) = (self.conceded_at, self.own_goal) {
            // A partner who feels the tray come along toward its own goal
            // does not count the remaining force as disagreement: the
            // other is already yielding.
            let coming = moves_toward(env.goals, g, seen, AGREE_COSINE);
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
            let urgency_time = match env.importance {
                Importance::Hard => URGENCY_TIME * t.hard_concession_factor,
                _ => URGENCY_TIME,
            };
            let urgency = 1.0 + self.stuck_timer / urgency_time;
            let drive = if coming {
                0.0
            } else {
                urgency * (effort - t.opposition_deadband / urgency).max(0.0)
            };
            let (threshold, memory) = self.bound(t, env.importance);
            self.disagreement += dt * (drive - self.disagreement / memory);
            if self.disagreement > threshold {
                self.concede(env.goals, now.time, g, seen, pulse, phase);
            }
        }
    }

    /// The concession threshold (N s) and the memory (s) of the
    /// disagreement integral. A hard partner holds out longer: it forgets
    /// more slowly and needs more before it gives up (a long struggle).
    /// Each earlier change of mind makes the next one harder.
    pub(super) fn bound(&self, t: &PartnerTraits, importance: Importance) -> (f64, f64) {
        let (threshold, memory) = match importance {
            Importance::Hard => (
                t.concession_threshold * t.hard_concession_factor,
                t.disagreement_time * t.hard_concession_factor,
            ),
            _ => (t.concession_threshold, t.disagreement_time),
        };
        (threshold * f64::from(1 + self.concessions), memory)
    }

    /// Gives up the own goal `g` at `time` and adopts the goal the other
    /// wants.
    pub(super) fn concede(
        &mut self,
        goals: Goals,
        time: f64,
        g: usize,
        seen: &Percept,
        pulse: &mut PulseState,
        phase: &mut PhaseState,
    ) {
        let felt = -seen.applied;
        self.conceded_at = Some(time);
        self.first_concession.get_or_insert(time);
        self.concessions += 1;
        self.exclude_until = time + EXCLUDE_TIME;
        self.in_conflict = false;
        // The evidence that made the decision is spent on it: an
        // accumulator starts again from zero once it has crossed its bound
        // (sequential-sampling models of choice, Ratcliff & McKoon 2008).
        // Left at the threshold it froze (the integral is updated only
        // while the partner holds its own goal), and the conceding partner
        // never counted as calm: it never agreed on the way, so yaw and
        // length keeping stayed off for the rest of the trial.
        self.disagreement = 0.0;
        pulse.start = None;
        // A concession is a fresh decision: the patience with a stall starts
        // anew (the stall timer also ran while the partner led against a
        // still tray, and a partner conceding past its patience took the
        // lead back toward the adopted goal in the same step).
        self.stall_timer = 0.0;
        // Adopt the goal the other wants. A dyad in a conflict
        // moves between the two goals, so the other's lies on
        // the far side of the motion from the own: toward the
        // own goal's direction mirrored about the direction of
        // travel. Standing still, the felt force is all there
        // is to go by.
        let to_own = goals.pos(g) - seen.centre;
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
        self.inferred = self.infer(goals, dir, seen.centre, time);
        self.perceived = dir;
        phase.on_concession();
    }

    /// Hard partner: stiffen and pulse when its effort stays high, but
    /// start no new pulse while the tray gives way toward the own goal's
    /// side ([`gives_way_toward`]): pulses break a standoff, and a winner
    /// that counted a turning tray as stuck pulsed into a partner who had
    /// already given in (`docs/agent-model.md`, session 13). For the same
    /// reason a pulse under way stops once the opposition gives way.
    pub(super) fn pulse_trigger(
        &mut self,
        env: &Env,
        now: &Now,
        seen: &Percept,
        effort: f64,
        pulse: &mut PulseState,
    ) {
        let t = env.t;
        let dt = now.dt;
        let time = now.time;
        if env.importance == Importance::Hard && self.conceded_at.is_none() {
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
            let yielding = || {
                self.own_goal
                    .is_some_and(|g| gives_way_toward(env.goals, g, seen))
            };
            // A push under way ends when what it pushes against gives way:
            // the effort falls below the trigger or the tray gives way
            // toward the own side (a push against a load that is suddenly
            // withdrawn stops, the unloading reaction: Angel et al. 1965;
            // here on the percept, a reaction delay late). Until session 22
            // a pulse ran its full `pulse_duration` whatever happened: in
            // t0012 the winner's pulse began 0.15 s after the other had
            // given in (before it could feel it) and pushed on for 0.5 s
            // into a partner already going along.
            if pulse.start.is_some() && (effort < t.pulse_trigger_force || yielding()) {
                pulse.start = None;
                pulse.next = time + t.pulse_pause;
            }
            if self.effort_timer >= t.pulse_trigger_time {
                self.in_conflict = true;
                if pulse.start.is_none()
                    && time >= pulse.next
                    && t.pulse_amplitude > 0.0
                    && !yielding()
                {
                    pulse.start = Some(time);
                }
            }
        }
    }

    /// A stall: the dyad stands still although the partner holds a
    /// goal, and nobody pushes; or it follows, the dyad does not head
    /// where it believes, and nobody leads it. Past its patience a
    /// partner that follows (a follower, or one that conceded) takes the
    /// lead toward the goal it believes in: a second round, not a frozen
    /// tray (ties between two who both gave in break this way too: the
    /// less patient one leads).
    ///
    /// Being led is feeling a pull beyond the follow deadband the way the
    /// own handle moves (faster than [`STALL_SPEED`]), while the dyad heads
    /// for some goal: someone else has taken the lead, and the follower goes
    /// along while its percept of where to catches up, instead of taking
    /// the lead against it (the stall clock rests). Until session 19 the
    /// clock ran whenever the tray did not head where the follower
    /// believed, so of two who both gave in the second took the lead
    /// toward its own belief a reaction time after the first had started
    /// leading elsewhere (`docs/agent-model.md`, sessions 18 and 19).
    pub(super) fn stall(&mut self, env: &Env, now: &Now, seen: &Percept, effort: f64) {
        let t = env.t;
        let dt = now.dt;
        // A following partner whose dyad does not head where it believes
        // (two who both gave in follow each other round in circles) is
        // in a stall as much as one whose dyad stands still.
        let following = self.following();
        let heading_there = self
            .current_goal()
            .is_some_and(|g| moves_toward(env.goals, g, seen, COMING_COSINE));
        let still = seen.velocity.norm() < STALL_SPEED
            && !self.in_conflict
            && effort < t.opposition_deadband;
        let felt = -seen.applied;
        // Led: pulled beyond the deadband the way the handle moves, toward
        // some goal (a lead goes somewhere; a squeeze felt along a tray
        // that drifts past every goal is no lead).
        let led = following
            && felt.norm() > t.follow_deadband
            && seen.velocity.norm() > STALL_SPEED
            && felt.dot(&seen.velocity) > 0.0
            && (0..env.goals.len()).any(|g| moves_toward(env.goals, g, seen, COMING_COSINE));
        if (still || (following && !heading_there && !led)) && self.current_goal().is_some() {
            self.stall_timer += dt;
        } else {
            self.stall_timer = 0.0;
        }
        if self.stall_timer > self.patience && self.following() {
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
    }

    /// Direction perception (followers and conceded partners).
    pub(super) fn perceive_direction(&mut self, env: &Env, now: &Now, seen: &Percept) {
        let t = env.t;
        let dt = now.dt;
        let time = now.time;
        let felt = -seen.applied;
        if self.following() {
            let signal = seen.velocity / MOTION_SCALE + felt / FORCE_SCALE;
            self.perceived += (signal - self.perceived) * (dt / t.perception_time);
            // At the goal it believes in, a partner sees that it has
            // arrived: the small motions of stopping there (an overshoot, a
            // side-step) say nothing about another goal.
            let arrived = self
                .inferred
                .is_some_and(|g| (env.goals.pos(g) - seen.centre).norm() < env.ctx.arrival_radius);
            if arrived {
                // The belief and its confidence stay as they are.
            } else if self.perceived.norm() > DIRECTION_THRESHOLD {
                let cand = self.infer(env.goals, self.perceived, seen.centre, time);
                match (self.inferred, cand) {
                    (None, c) => self.inferred = c,
                    (Some(cur), Some(c)) if c != cur => {
                        let margin = env.goals.cosine_to(c, self.perceived, seen.centre)
                            - env.goals.cosine_to(cur, self.perceived, seen.centre);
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

    /// Own-goal and assist weights.
    pub(super) fn weights(&mut self, t: &PartnerTraits, goals: Goals, now: &Now, seen: &Percept) {
        let dt = now.dt;
        let time = now.time;
        if let Some(tc) = self.conceded_at {
            self.a_own = (1.0 - (time - tc) / t.concession_ramp).max(0.0);
        }
        if self.conceded_at.is_none() && self.own_goal.is_some() && self.a_own < 1.0 {
            // Resuming a lead after a stall: the own drive builds up again.
            self.a_own = (self.a_own + dt / t.concession_ramp).min(1.0);
        }
        if self.following() {
            // A conceding partner assists toward the goal it adopted with
            // `follower_assist` of its effort once something says the other
            // leads there: the tray comes that way, or the other's pull
            // points there (within `COMING_COSINE`). Until then it only gives
            // way. Two who give in at once (14 % of conflicts, mostly two
            // soft partners pulling apart with the same force) then stand
            // and wait, and the stall rule decides, instead of each walking
            // at once toward the other's goal and starting the exchange
            // again reversed (`docs/agent-model.md`). A follower assists
            // once confident of where the dyad is heading: with that share
            // while its belief is untested, with all of its effort once the
            // tray is seen to head there (the agreement on the way). It has
            // no goal of its own to hold back for, and a follower who only
            // half walks is dragged at its admittance's lag (2-3 N and -1 W
            // over the whole carry). A conceding partner keeps its share: it
            // has just lost a conflict about the way, and some adopted goals
            // are wrong (with the whole effort, conflicts resolved in the
            // first round fell from 47 to 43 %, `docs/agent-model.md`).
            let felt = -seen.applied;
            let confirmed = |g: usize| {
                moves_toward(goals, g, seen, COMING_COSINE)
                    || (felt.norm() > t.follow_deadband
                        && goals.cosine_to(g, felt, seen.centre) > COMING_COSINE)
            };
            let share = if self.agreeing {
                1.0
            } else {
                t.follower_assist
            };
            let target = match (self.inferred, self.conceded_at) {
                (Some(g), Some(_)) if confirmed(g) => t.follower_assist * (1.0 - self.a_own),
                (Some(_), None) if self.confident_timer > 0.3 => share * (1.0 - self.a_own),
                _ => 0.0,
            };
            self.a_inf += (target - self.a_inf) * (dt / 0.3);
        }
    }
}

/// The decision stage of one step, on the percept `seen` a reaction delay
/// old.
pub(super) fn decide(
    d: &mut DecisionState,
    pulse: &mut PulseState,
    phase: &mut PhaseState,
    env: &Env,
    now: &Now,
    seen: &Percept,
) {
    // The grip balance: read once the lift is over and the partner starts
    // to move (the beep in the paper's protocol; the end of the lift when
    // the dyad lifts on the beep and pushes part-way through).
    if now.moving && d.grip.is_none() && now.since >= env.t.lift_duration {
        d.grip = Some((-seen.applied).dot(&seen.axis));
    }
    d.agreement(env.t, env.goals, seen);
    let effort = d.effort(env.goals, seen);
    d.seen = Some(*seen);
    if now.moving && phase.phase != Phase::Release {
        d.disagree(env, now, seen, effort, pulse, phase);
        d.pulse_trigger(env, now, seen, effort, pulse);
        d.stall(env, now, seen, effort);
        d.perceive_direction(env, now, seen);
    }
    d.weights(env.t, env.goals, now, seen);
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::super::testkit;
    use super::*;

    /// Unit vector from the origin (the tray centre of these tests) toward
    /// goal `g` (0-based) of the test context.
    fn toward(g: usize) -> Vector2<f64> {
        let p = testkit::ctx().goals[g];
        Vector2::new(p[0], p[1]).normalize()
    }

    fn percept(applied: Vector2<f64>, velocity: Vector2<f64>) -> Percept {
        Percept {
            applied,
            velocity,
            centre: Vector2::zeros(),
            axis: Vector2::new(0.0, 1.0),
        }
    }

    /// What the decision stage reads and writes: the decision, the pulse and
    /// the phase of one partner.
    struct Stage {
        d: DecisionState,
        pulse: PulseState,
        phase: PhaseState,
    }

    impl Stage {
        /// A partner with `own_goal` (none for a `follower`) and `patience`,
        /// its pulse and phase as at the start of a trial.
        fn new(own_goal: Option<usize>, follower: bool, patience: f64) -> Self {
            Stage {
                d: DecisionState::new(own_goal, follower, patience),
                pulse: PulseState::new(),
                phase: PhaseState::new(),
            }
        }

        /// Runs the decision stage of a partner of `importance` from `t0`
        /// for `secs` on a constant percept; returns the time of the first
        /// step at which `stop` held, if any.
        fn run_until(
            &mut self,
            importance: Importance,
            seen: &Percept,
            t0: f64,
            secs: f64,
            stop: impl Fn(&DecisionState, &PulseState) -> bool,
        ) -> Option<f64> {
            let traits = PartnerTraits::default();
            let ctx = testkit::ctx();
            let timing = testkit::timing();
            let env = testkit::env(&traits, &ctx, importance, &timing);
            let steps = (secs / ctx.dt).round() as usize;
            for i in 0..steps {
                let time = t0 + i as f64 * ctx.dt;
                let s = testkit::sensation(time, Vector3::new(0.0, -0.33, 0.9), Vector3::zeros());
                let now = testkit::now(&timing, &ctx, &s);
                decide(
                    &mut self.d,
                    &mut self.pulse,
                    &mut self.phase,
                    &env,
                    &now,
                    seen,
                );
                if stop(&self.d, &self.pulse) {
                    return Some(time);
                }
            }
            None
        }

        /// Runs the decision stage for all of `secs`.
        fn run(&mut self, importance: Importance, seen: &Percept, t0: f64, secs: f64) {
            self.run_until(importance, seen, t0, secs, |_, _| false);
        }
    }

    /// A soft partner with own goal g1, navigating, standing still from
    /// 1 s while it pushes 8 N toward g1's side and the other pulls toward
    /// g3 (it feels 8 N toward g3), run until it concedes: its stage and
    /// the time of the concession.
    fn conceded_to_g3() -> (Stage, f64) {
        let mut s = Stage::new(Some(0), false, 1.0);
        s.phase.phase = Phase::Navigate;
        let seen = percept(-8.0 * toward(2), Vector2::zeros());
        let tc = s
            .run_until(Importance::Soft, &seen, 1.0, 5.0, |d, _| {
                d.conceded_at.is_some()
            })
            .expect("a soft partner opposed by 8 N concedes");
        (s, tc)
    }

    #[test]
    fn soft_partner_concedes_to_a_sustained_opposing_force_and_adopts_the_other_goal() {
        let (mut s, tc) = conceded_to_g3();
        // Drive 8 N - 2 N deadband (growing with the urgency) into a
        // 1.5 s leaky integral against a 4 N s threshold: 0.715 s.
        assert!(tc > 1.7 && tc < 1.73, "conceded at {tc}");
        assert_eq!(s.d.first_concession, Some(tc));
        assert_eq!(s.d.concessions, 1);
        // The accumulator that crossed the threshold starts again.
        assert_eq!(s.d.disagreement, 0.0);
        // It adopts the goal the felt force points to, not its own.
        assert_eq!(s.d.inferred, Some(2));
        assert_eq!(s.d.current_goal(), Some(2));
        // The concession sends a navigating partner back to negotiation.
        assert_eq!(s.phase.phase, Phase::Negotiate);
        // Over the concession ramp the own weight goes to 0 and the partner
        // assists toward the adopted goal, where the dyad now goes.
        let going = percept(-8.0 * toward(2), 0.3 * toward(2));
        s.run(Importance::Soft, &going, tc + 0.001, 2.0);
        assert_eq!(s.d.a_own, 0.0);
        let assist = PartnerTraits::default().follower_assist;
        assert!((s.d.a_inf - assist).abs() < 0.01, "a_inf {}", s.d.a_inf);
        assert_eq!(s.d.walking_goal(), Some(2));
    }

    #[test]
    fn a_conceder_walks_to_the_adopted_goal_only_once_the_tray_or_the_pull_shows_it() {
        // Two who gave in at once: nobody pulls and the tray stands. The
        // conceder gives way but does not walk toward the goal it adopted.
        let (mut s, tc) = conceded_to_g3();
        let nothing = percept(Vector2::zeros(), Vector2::zeros());
        s.run(Importance::Soft, &nothing, tc + 0.001, 0.5);
        assert_eq!(s.d.a_inf, 0.0);
        assert_eq!(s.d.walking_goal(), None);
        assert_eq!(s.d.current_goal(), Some(2));
        // The other's pull toward g3 bears the adoption out: it assists
        // (0.4 s of the 0.3 s onset, before its 1 s patience with a still
        // tray runs out).
        let pulled = percept(-5.0 * toward(2), Vector2::zeros());
        s.run(Importance::Soft, &pulled, tc + 0.501, 0.4);
        assert!(s.d.a_inf > 0.3, "a_inf {}", s.d.a_inf);
        assert_eq!(s.d.conceded_at, Some(tc));
        assert_eq!(s.d.walking_goal(), Some(2));
        let assist = PartnerTraits::default().follower_assist;
        // So does the tray heading there with no pull at all.
        let (mut s, tc) = conceded_to_g3();
        let going = percept(Vector2::zeros(), 0.3 * toward(2));
        s.run(Importance::Soft, &going, tc + 0.001, 1.5);
        assert!((s.d.a_inf - assist).abs() < 0.01, "a_inf {}", s.d.a_inf);
    }

    #[test]
    fn a_tray_between_two_adjacent_goals_does_not_come_toward_either() {
        // The compromise of a g1-g2 conflict: the tray moves 20 degrees
        // off the way to g1 (-40 degrees) while the partner feels 8 N of
        // opposition. It is not the other yielding: disagreement builds up
        // and the soft partner concedes.
        let (sn, cs) = (-20.0_f64).to_radians().sin_cos();
        let between = Vector2::new(cs, sn) * 0.4;
        let c1 = toward(0).dot(&between.normalize());
        assert!(c1 < AGREE_COSINE && c1 > COMING_COSINE, "cosine {c1}");
        let seen = percept(-8.0 * toward(1), between);
        let mut s = Stage::new(Some(0), false, 1.0);
        s.phase.phase = Phase::Navigate;
        s.run(Importance::Soft, &seen, 1.0, 0.3);
        assert!(s.d.disagreement > 0.5, "{}", s.d.disagreement);
        let tc = s.run_until(Importance::Soft, &seen, 1.3, 5.0, |d, _| {
            d.conceded_at.is_some()
        });
        assert!(tc.is_some(), "no concession on a compromise heading");
        // Heading straight for g1 it counts no disagreement.
        let mut s = Stage::new(Some(0), false, 1.0);
        let coming = percept(-8.0 * toward(1), 0.4 * toward(0));
        s.run(Importance::Soft, &coming, 1.0, 2.0);
        assert_eq!(s.d.disagreement, 0.0);
        assert_eq!(s.d.conceded_at, None);
    }

    #[test]
    fn a_hard_partner_concedes_later_than_a_soft_one() {
        let seen = percept(-8.0 * toward(2), Vector2::zeros());
        let concede = |importance| {
            Stage::new(Some(0), false, 1.0)
                .run_until(importance, &seen, 1.0, 30.0, |d, _| d.conceded_at.is_some())
        };
        let soft = concede(Importance::Soft).unwrap();
        let hard = concede(Importance::Hard).expect("urgency ends a hard stalemate too");
        assert!(hard > soft + 2.0, "hard {hard} soft {soft}");
    }

    #[test]
    fn urgency_grows_while_stuck_so_a_weak_opposition_ends_a_stalemate() {
        // 1.9 N of effort, below the 2 N deadband: it counts only once
        // the urgency has grown (after 3 s * (2/1.9 - 1) = 0.16 s stuck).
        let mut s = Stage::new(Some(0), false, 1.0);
        let seen = percept(-1.9 * toward(2), Vector2::zeros());
        s.run(Importance::Soft, &seen, 1.0, 0.15);
        assert_eq!(s.d.disagreement, 0.0);
        assert!((s.d.stuck_timer - 0.15).abs() < 1e-9, "{}", s.d.stuck_timer);
        let tc = s
            .run_until(
                Importance::Soft,
                &seen,
                1.15,
                20.0,
                // (standing still past its patience, it takes the lead toward
                // the adopted goal in the same step: `first_concession` stays)
                |d, _| d.first_concession.is_some(),
            )
            .expect("urgency makes a weak endless opposition end the stalemate");
        // 5.8 s after the opposition began (integrating the same model).
        assert!(tc > 6.7 && tc < 6.9, "conceded at {tc}");
        // The tray coming along toward the own goal resets the urgency and
        // nothing counts as disagreement (a fresh decision, the same pulse
        // and phase as before).
        s.d = DecisionState::new(Some(0), false, 1.0);
        s.run(Importance::Soft, &seen, 1.0, 1.0);
        let before = s.d.disagreement;
        assert!(before > 0.0 && s.d.stuck_timer > 0.99);
        let coming = percept(-1.9 * toward(2), 0.3 * toward(0));
        s.run(Importance::Soft, &coming, 2.0, 0.5);
        assert_eq!(s.d.stuck_timer, 0.0);
        assert!(
            s.d.disagreement < before * 0.8,
            "{} vs {before}",
            s.d.disagreement
        );
    }

    #[test]
    fn hard_partner_pulses_after_its_effort_stays_above_the_trigger() {
        let t = PartnerTraits::default();
        let mut s = Stage::new(Some(0), false, 1.0);
        // 6 N of effort against the 4 N trigger.
        let seen = percept(6.0 * toward(0), Vector2::zeros());
        let start = s
            .run_until(Importance::Hard, &seen, 1.0, 1.0, |_, p| p.start.is_some())
            .expect("a hard partner pulses");
        let held = start - 1.0 + 0.001;
        assert!(
            (held - t.pulse_trigger_time).abs() < 1.5e-3,
            "pulse after {held} s of effort"
        );
        assert!(s.d.in_conflict);
        assert_eq!(s.pulse.start, Some(start));
        // A soft partner with the same effort never pulses.
        let mut soft = Stage::new(Some(0), false, 1.0);
        soft.run(Importance::Soft, &seen, 1.0, 0.6);
        assert_eq!(soft.pulse.start, None);
        assert!(!soft.d.in_conflict);
        // Calm for a second ends the conflict.
        let calm = percept(Vector2::zeros(), Vector2::zeros());
        let end = s
            .run_until(Importance::Hard, &calm, 2.0, 2.0, |d, _| !d.in_conflict)
            .expect("calm ends the conflict");
        assert!(end > 2.99 && end < 3.01, "conflict ended at {end}");
    }

    #[test]
    fn a_pulse_under_way_stops_when_the_opposition_gives_way() {
        let t = PartnerTraits::default();
        let pushing = percept(6.0 * toward(0), Vector2::zeros());
        let started = |s: &mut Stage| {
            s.run_until(Importance::Hard, &pushing, 1.0, 1.0, |_, p| {
                p.start.is_some()
            })
            .expect("a hard partner pulses")
        };
        // Opposed on, the pulse runs its whole duration.
        let mut s = Stage::new(Some(0), false, 1.0);
        let t0 = started(&mut s);
        s.run(
            Importance::Hard,
            &pushing,
            t0 + 0.001,
            0.5 * t.pulse_duration,
        );
        assert_eq!(s.pulse.start, Some(t0));
        // The other gives way: the effort falls below the trigger, and the
        // pulse ends at once, the next one no sooner than a pause later.
        let mut s = Stage::new(Some(0), false, 1.0);
        let t0 = started(&mut s);
        let eased = percept(0.5 * t.pulse_trigger_force * toward(0), Vector2::zeros());
        let end = s
            .run_until(Importance::Hard, &eased, t0 + 0.1, 0.5, |_, p| {
                p.start.is_none()
            })
            .expect("the pulse ends");
        assert!((end - (t0 + 0.1)).abs() < 1e-9, "ended at {end}");
        assert!((s.pulse.next - (end + t.pulse_pause)).abs() < 1e-9);
        // The tray gives way toward the own side (0.3 m/s along its axis),
        // the effort still above the trigger: it ends too.
        let mut s = Stage::new(Some(0), false, 1.0);
        let t0 = started(&mut s);
        let axis = Vector2::new(0.0, 1.0);
        let side = toward(0).dot(&axis).signum();
        let giving = percept(6.0 * toward(0), axis * (0.3 * side));
        assert!(s
            .run_until(Importance::Hard, &giving, t0 + 0.1, 0.01, |_, p| p
                .start
                .is_none())
            .is_some());
    }

    #[test]
    fn hard_partner_starts_no_pulse_while_the_tray_gives_way_toward_its_side() {
        // Own goal g1, 6 N of effort (over the trigger); the tray axis is
        // +y, g1 lies to one side of it.
        let axis = Vector2::new(0.0, 1.0);
        let side = toward(0).dot(&axis);
        assert!(side.abs() > SIDE_SHARE, "g1 lies to a side: {side}");
        let effort = 6.0 * toward(0);
        let pulses = |velocity: Vector2<f64>| {
            let mut s = Stage::new(Some(0), false, 1.0);
            let seen = percept(effort, velocity);
            let start = s.run_until(Importance::Hard, &seen, 1.0, 1.0, |_, p| p.start.is_some());
            (start, s.d.in_conflict)
        };
        // The other's end comes along: the tray moves along its axis toward
        // g1's side at 0.3 m/s. The effort still counts (the tray heads 50
        // degrees off g1), but no pulse starts.
        let (start, conflict) = pulses(axis * (0.3 * side.signum()));
        assert_eq!(start, None);
        assert!(conflict, "the effort still makes it a conflict");
        // Moving along the axis the other way, or straight ahead between
        // the goals (a compromise heading, nothing given way along the
        // axis), it pulses.
        assert!(pulses(axis * (-0.3 * side.signum())).0.is_some());
        assert!(pulses(Vector2::new(0.3, 0.0)).0.is_some());
        // Slower than `COMING_SPEED` is no giving way either.
        assert!(pulses(axis * (0.1 * side.signum())).0.is_some());
    }

    #[test]
    fn follower_infers_the_goal_from_the_motion_and_assists() {
        let mut s = Stage::new(None, true, 1.0);
        assert_eq!(s.d.a_own, 0.0);
        // The tray starts to move, at 0.12 m/s toward g3, nothing felt: a
        // motion a person sees and feels at once, though slower than
        // walking.
        let starting = percept(Vector2::zeros(), 0.12 * toward(2));
        let found = s
            .run_until(Importance::Follower, &starting, 1.0, 2.0, |d, _| {
                d.inferred.is_some()
            })
            .expect("a follower infers a goal from a slow start");
        // The perceived direction (time constant 0.3 s toward 0.12 / 0.15
        // = 0.8) passes 0.4 after 0.3 ln 2 = 0.21 s.
        assert!(found > 1.18 && found < 1.23, "inferred at {found}");
        assert_eq!(s.d.inferred, Some(2));
        // Then it walks at 0.4 m/s.
        let seen = percept(Vector2::zeros(), 0.4 * toward(2));
        s.run(Importance::Follower, &seen, found, 3.0);
        // The tray heads where it believes (within 14 degrees): the
        // belief is confirmed and it walks there with all its effort.
        assert!(s.d.agreeing);
        assert!((s.d.a_inf - 1.0).abs() < 1e-3, "a_inf {}", s.d.a_inf);
        assert_eq!(s.d.walking_goal(), Some(2));
        // Heading where it believes: no stall, it keeps following.
        assert_eq!(s.d.own_goal, None);
        assert_eq!(s.d.stall_timer, 0.0);
        // The tray veers 20 degrees off the believed goal: the belief is
        // untested again and the follower assists with its share only.
        let r = nalgebra::Rotation2::new(20f64.to_radians());
        let veering = percept(Vector2::zeros(), 0.4 * (r * toward(2)));
        let t1 = found + 3.0;
        s.run(Importance::Follower, &veering, t1, 0.3);
        assert!(!s.d.agreeing);
        assert_eq!(s.d.inferred, Some(2));
        s.run(Importance::Follower, &veering, t1 + 0.3, 3.0);
        let assist = PartnerTraits::default().follower_assist;
        assert!((s.d.a_inf - assist).abs() < 1e-3, "a_inf {}", s.d.a_inf);
    }

    #[test]
    fn a_follower_in_a_stall_takes_the_lead_after_its_patience() {
        let mut s = Stage::new(None, true, 0.8);
        s.d.inferred = Some(1);
        let still = percept(Vector2::zeros(), Vector2::zeros());
        let led = s
            .run_until(Importance::Follower, &still, 1.0, 2.0, |d, _| {
                d.own_goal.is_some()
            })
            .expect("a follower in a stall takes the lead");
        assert!(led > 1.79 && led < 1.81, "took the lead at {led}");
        assert_eq!(s.d.own_goal, Some(1));
        assert_eq!(s.d.stall_timer, 0.0);
        // Its own drive then builds up over the concession ramp.
        s.run(Importance::Follower, &still, led, 0.2);
        assert!(s.d.a_own > 0.4 && s.d.a_own < 0.5, "a_own {}", s.d.a_own);
    }

    /// Runs only the stall rule of a follower believing in g1 for `secs`
    /// on a constant percept: whether it took the lead.
    fn follower_takes_the_lead(seen: &Percept, secs: f64) -> bool {
        let mut d = DecisionState::new(None, true, 0.8);
        d.inferred = Some(0);
        let traits = PartnerTraits::default();
        let ctx = testkit::ctx();
        let timing = testkit::timing();
        let env = testkit::env(&traits, &ctx, Importance::Follower, &timing);
        let steps = (secs / ctx.dt).round() as usize;
        for i in 0..steps {
            let time = 1.0 + i as f64 * ctx.dt;
            let s = testkit::sensation(time, Vector3::new(0.0, -0.33, 0.9), Vector3::zeros());
            let now = testkit::now(&timing, &ctx, &s);
            d.stall(&env, &now, seen, 0.0);
            if d.own_goal.is_some() {
                assert_eq!(d.own_goal, Some(0), "it leads toward its belief");
                return true;
            }
        }
        false
    }

    #[test]
    fn a_follower_led_elsewhere_goes_along_and_one_left_alone_takes_the_lead() {
        // The tray moves toward g3 at 0.3 m/s; the follower believes in g1.
        let moving = 0.3 * toward(2);
        // Pulled 4 N the way the tray moves (beyond the 1 N deadband):
        // someone leads, and it does not take the lead however long.
        assert!(!follower_takes_the_lead(
            &percept(-4.0 * toward(2), moving),
            3.0
        ));
        // Nothing felt: nobody leads it, and past its patience it leads.
        assert!(follower_takes_the_lead(
            &percept(Vector2::zeros(), moving),
            3.0
        ));
        // A pull along a motion that heads for no goal (backward, away
        // from all three) is no lead: a squeeze felt along a drifting tray
        // walked a same-goal dyad 9 m past its goals until the time-out.
        assert!(follower_takes_the_lead(
            &percept(4.0 * toward(1), -0.3 * toward(1)),
            3.0
        ));
        // Holding back against the motion is not being led.
        assert!(follower_takes_the_lead(
            &percept(4.0 * toward(2), moving),
            3.0
        ));
        // Nor is a steady push on a tray that stands still.
        assert!(follower_takes_the_lead(
            &percept(-4.0 * toward(2), Vector2::zeros()),
            3.0
        ));
    }

    #[test]
    fn agreement_needs_motion_toward_the_walking_goal_and_calm() {
        let t = PartnerTraits::default();
        let goals = Goals(&[[1.84, -1.54], [2.4, 0.0], [1.84, 1.54]]);
        let mut d = DecisionState::new(Some(1), false, 1.0);
        d.agreement(
            &t,
            goals,
            &percept(Vector2::zeros(), Vector2::new(0.5, 0.0)),
        );
        assert!(d.agreeing);
        // 20 degrees off: not an agreement (stricter than "coming").
        let off = Vector2::new(20f64.to_radians().cos(), 20f64.to_radians().sin()) * 0.5;
        d.agreement(&t, goals, &percept(Vector2::zeros(), off));
        assert!(!d.agreeing);
        // A disagreement still on its mind.
        d.disagreement = t.concession_threshold * 0.3;
        d.agreement(
            &t,
            goals,
            &percept(Vector2::zeros(), Vector2::new(0.5, 0.0)),
        );
        assert!(!d.agreeing);
    }

    #[test]
    fn a_push_across_the_way_beyond_the_grip_ends_the_agreement() {
        let t = PartnerTraits::default();
        let goals = Goals(&[[1.84, -1.54], [2.4, 0.0], [1.84, 1.54]]);
        // Own goal g2 straight ahead (+x), the tray coming that way; the
        // tray axis is +y (`percept`), the grip balance 3 N felt along it.
        let mut d = DecisionState::new(Some(1), false, 1.0);
        d.grip = Some(3.0);
        let going = Vector2::new(0.5, 0.0);
        let felt = |f: Vector2<f64>| percept(-f, going);
        // The settled grip alone is no push.
        let grip = felt(Vector2::new(0.0, 3.0));
        assert!(d.push(goals, &grip).abs() < 1e-12);
        d.agreement(&t, goals, &grip);
        assert!(d.agreeing);
        // The other pushes the tray sideways, 3 N beyond the grip (and a
        // little back): the push is the part across the way.
        let pushed = felt(Vector2::new(-0.5, 6.0));
        assert!((d.push(goals, &pushed) - 3.0).abs() < 1e-12);
        d.agreement(&t, goals, &pushed);
        assert!(!d.agreeing, "a push beyond the deadband is a push-pull");
        // Below the deadband it is not.
        let slight = felt(Vector2::new(-0.5, 3.0 + 0.8 * t.opposition_deadband));
        d.agreement(&t, goals, &slight);
        assert!(d.agreeing);
        // A pull toward the goal (the other ahead on the way) is no push:
        // what of it pulls along the way is taken off the part across.
        let led = felt(Vector2::new(5.0, 7.0));
        assert_eq!(d.push(goals, &led), 0.0);
        let half = felt(Vector2::new(2.0, 7.0));
        assert!((d.push(goals, &half) - 2.0).abs() < 1e-12);
        d.agreement(&t, goals, &led);
        assert!(d.agreeing);
        // The grip balance is the felt axial load read once, when the
        // partner first moves after the lift (test timing: lift from 0.5 s
        // for 0.7 s, moving from 0.85 s).
        let mut s = Stage::new(Some(1), false, 1.0);
        let holding = percept(Vector2::new(0.0, -2.5), Vector2::zeros());
        s.run(Importance::Soft, &holding, 0.9, 0.2);
        assert_eq!(s.d.grip, None, "still lifting");
        s.run(Importance::Soft, &holding, 1.2, 0.1);
        assert_eq!(s.d.grip, Some(2.5));
        s.run(Importance::Soft, &pushed, 1.3, 0.1);
        assert_eq!(s.d.grip, Some(2.5), "read once");
        // Nor before the grip balance is known, nor for one that gave in.
        let mut fresh = DecisionState::new(Some(1), false, 1.0);
        assert_eq!(fresh.push(goals, &pushed), 0.0);
        fresh.grip = Some(3.0);
        fresh.conceded_at = Some(1.0);
        assert_eq!(fresh.push(goals, &pushed), 0.0);
    }

    #[test]
    fn a_conceding_partner_agrees_once_the_dyad_heads_for_the_adopted_goal() {
        let (mut s, tc) = conceded_to_g3();
        assert_eq!(s.d.inferred, Some(2));
        // The dyad then heads straight for g3 with no force between the
        // two: past the concession ramp the partner walks toward g3 and
        // takes the dyad to agree on the way (its disagreement, frozen at
        // the threshold, used to keep it from ever agreeing).
        let going = percept(Vector2::zeros(), 0.4 * toward(2));
        let agreed = s.run_until(Importance::Soft, &going, tc + 0.001, 2.0, |d, _| d.agreeing);
        let at = agreed.expect("a partner that gave in agrees on the adopted way");
        assert!(at - tc < 1.0, "agreed {:.3} s after conceding", at - tc);
        assert_eq!(s.d.walking_goal(), Some(2));
    }

    #[test]
    fn effort_counts_only_the_cross_part_while_making_progress() {
        let goals = Goals(&[[1.84, -1.54], [2.4, 0.0], [1.84, 1.54]]);
        let d = DecisionState::new(Some(1), false, 1.0);
        let applied = Vector2::new(3.0, 4.0);
        // Progressing toward g2 (+x): only the 4 N across counts.
        let e = d.effort(goals, &percept(applied, Vector2::new(0.5, 0.0)));
        assert!((e - 4.0).abs() < 1e-12, "{e}");
        // Stuck: all of it.
        let e = d.effort(goals, &percept(applied, Vector2::zeros()));
        assert!((e - 5.0).abs() < 1e-12, "{e}");
    }
}
