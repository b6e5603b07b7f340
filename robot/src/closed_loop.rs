//! One closed-loop trial: the study's person at handle 1 (partner 1), the
//! robot at handle 2 (partner 2), and the measures the report aggregates.

use recognizer::classifiers::AnyModel;
use recognizer::Pipeline;
use recording::{GoalConfig, GroundTruth, Importance, Recording, TrialMeta};
use serde::{Deserialize, Serialize};
use sim::{TrialOutput, TrialSpec};

use crate::arm::{ControllerLog, Robot};
use crate::controller::{
    Controller, ControllerContext, Follower, Leader, LeaderGoal, RecognizerController,
    RecognizerTuning,
};
use crate::{Error, RobotParams};

/// A controller chosen by name: `follower`, `leader` (= `leader:person`),
/// `leader:wrong`, `leader:own`, `leader:N`, `recognizer`, `travel`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerSpec {
    /// [`Follower`].
    Follower,
    /// [`Leader`] to the given goal choice.
    Leader(LeaderGoal),
    /// [`RecognizerController`] (needs a model).
    Recognizer(RecognizerTuning),
    /// [`RecognizerController::travel`]: the recognizer's rules without a
    /// recognizer (the baseline that says what the recognizer adds).
    Travel(RecognizerTuning),
}

impl ControllerSpec {
    /// Parses a controller name; the error lists the valid ones.
    pub fn parse(name: &str) -> Result<ControllerSpec, Error> {
        let n = name.trim();
        Ok(match n {
            "follower" => ControllerSpec::Follower,
            "leader" | "leader:person" => ControllerSpec::Leader(LeaderGoal::Person),
            "leader:wrong" => ControllerSpec::Leader(LeaderGoal::Wrong),
            "leader:own" => ControllerSpec::Leader(LeaderGoal::Own),
            "recognizer" => ControllerSpec::Recognizer(RecognizerTuning::default()),
            "travel" => ControllerSpec::Travel(RecognizerTuning::default()),
            _ => match n.strip_prefix("leader:").map(str::parse::<usize>) {
                Some(Ok(g)) if g >= 1 => ControllerSpec::Leader(LeaderGoal::Fixed(g)),
                _ => {
                    return Err(Error::Param {
                        field: "controller".into(),
                        message: format!(
                            "unknown controller `{n}`: expected follower, leader, leader:person, \
                             leader:wrong, leader:own, leader:N (a goal, 1-based), recognizer or travel"
                        ),
                    })
                }
            },
        })
    }

    /// The canonical name.
    #[must_use]
    pub fn name(&self) -> String {
        match self {
            ControllerSpec::Follower => "follower".into(),
            ControllerSpec::Leader(LeaderGoal::Person) => "leader".into(),
            ControllerSpec::Leader(LeaderGoal::Wrong) => "leader:wrong".into(),
            ControllerSpec::Leader(LeaderGoal::Own) => "leader:own".into(),
            ControllerSpec::Leader(LeaderGoal::Fixed(g)) => format!("leader:{g}"),
            ControllerSpec::Recognizer(_) => "recognizer".into(),
            ControllerSpec::Travel(_) => "travel".into(),
        }
    }

    /// `true` when the controller needs a model file.
    #[must_use]
    pub fn needs_model(&self) -> bool {
        matches!(self, ControllerSpec::Recognizer(_))
    }
}

/// The robot's own task goal in trial `spec` (1-based): the goal the study
/// gave partner 2, or, when partner 2 was a follower, a goal drawn from the
/// trial's seed (purpose `robot_goal`).
#[must_use]
pub fn robot_goal(spec: &TrialSpec) -> usize {
    spec.partners[1].goal.unwrap_or_else(|| {
        (sim::derive_seed(spec.seed, "robot_goal") % spec.goals.len() as u64) as usize + 1
    })
}

/// The controller of `cs` for trial `spec`.
pub fn build_controller<'a>(
    cs: &ControllerSpec,
    spec: &TrialSpec,
    params: &RobotParams,
    pipe: Option<&'a Pipeline<AnyModel>>,
) -> Result<Box<dyn Controller + 'a>, Error> {
    let own = robot_goal(spec);
    let ctx = ControllerContext {
        goals: spec.goals.clone(),
        beep_time: spec.beep_time,
        arrival_radius: spec.arrival_radius,
        control_dt: 1.0 / params.control_rate_hz,
        robot_goal: own,
        lead_speed: params.lead_speed,
        lead_accel: params.lead_accel,
        lead_slowdown: params.lead_slowdown,
    };
    let n = spec.goals.len();
    Ok(match cs {
        ControllerSpec::Follower => Box::new(Follower),
        ControllerSpec::Leader(choice) => {
            let person = spec.partners[0].goal;
            let goal = match choice {
                LeaderGoal::Person => person.unwrap_or(own),
                LeaderGoal::Wrong => person.map_or(own % n + 1, |g| g % n + 1),
                LeaderGoal::Own => own,
                LeaderGoal::Fixed(g) => *g,
            };
            Box::new(Leader::new(ctx, goal, cs.name())?)
        }
        ControllerSpec::Recognizer(tuning) => {
            let pipe = pipe.ok_or_else(|| Error::Param {
                field: "model".into(),
                message: "the recognizer controller needs a model file (--model)".into(),
            })?;
            Box::new(RecognizerController::new(pipe, ctx, *tuning)?)
        }
        ControllerSpec::Travel(tuning) => Box::new(RecognizerController::travel(ctx, *tuning)),
    })
}

/// What one closed-loop trial gives.
#[derive(Debug, Clone)]
pub struct RobotTrial {
    /// Recording, truth and outcome (partner 2 is the robot).
    pub output: TrialOutput,
    /// The dataset metadata (partner 2's configuration is the robot's, see
    /// [`robot_config`]).
    pub meta: TrialMeta,
    /// The controller's state per control step.
    pub log: ControllerLog,
    /// Largest wrist force the robot applied, N.
    pub max_force: f64,
    /// Largest reference speed it commanded, m/s.
    pub max_reference_speed: f64,
}

/// The robot's goal configuration as the dataset records it: a follower for
/// `follower`; hard toward its goal for a leader; soft toward its own task
/// goal for `recognizer` and `travel` (they yield to the person).
#[must_use]
pub fn robot_config(cs: &ControllerSpec, spec: &TrialSpec, target: Option<usize>) -> GoalConfig {
    match cs {
        ControllerSpec::Follower => GoalConfig {
            importance: Importance::Follower,
            goal: None,
        },
        ControllerSpec::Leader(_) => GoalConfig {
            importance: Importance::Hard,
            goal: target.or(Some(robot_goal(spec))),
        },
        ControllerSpec::Recognizer(_) | ControllerSpec::Travel(_) => GoalConfig {
            importance: Importance::Soft,
            goal: Some(robot_goal(spec)),
        },
    }
}

/// Simulates trial `spec` with its person 1 at handle 1 and the robot
/// (controller `cs`) at handle 2. A controller that panics or returns a
/// non-finite command ends the trial with [`sim::Error::Driver`] naming the
/// controller and the time.
pub fn run_robot_trial(
    spec: &TrialSpec,
    params: &RobotParams,
    cs: &ControllerSpec,
    pipe: Option<&Pipeline<AnyModel>>,
) -> Result<RobotTrial, Error> {
    let controller = build_controller(cs, spec, params, pipe)?;
    run_with_controller(spec, params, controller, cs)
}

/// [`run_robot_trial`] with a controller built by the caller (your own).
pub fn run_with_controller(
    spec: &TrialSpec,
    params: &RobotParams,
    controller: Box<dyn Controller + '_>,
    cs: &ControllerSpec,
) -> Result<RobotTrial, Error> {
    spec.validate()?;
    let mut person = sim::build_partner(spec, 0)?;
    let mut robot = Robot::new(
        params.clone(),
        sim::trial_context(spec),
        controller,
        sim::derive_seed(spec.seed, "robot"),
    )?;
    let output = sim::run_with(spec, [&mut person, &mut robot])?;
    let mut s = spec.clone();
    s.partners[1] = robot_config(cs, spec, robot.target());
    let meta = output.meta(&s);
    Ok(RobotTrial {
        meta,
        max_force: robot.max_force_applied(),
        max_reference_speed: robot.max_reference_speed(),
        log: robot.take_log(),
        output,
    })
}

/// How partner 2's goal relates to the person's (partner 1's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Relation {
    /// Both have the same goal.
    SameGoal,
    /// Different goals.
    DifferentGoals,
    /// One of them is a follower.
    WithFollower,
}

impl Relation {
    /// Of two goal configurations.
    #[must_use]
    pub fn of(p: &[GoalConfig; 2]) -> Relation {
        match (p[0].goal, p[1].goal) {
            (Some(a), Some(b)) if a == b => Relation::SameGoal,
            (Some(_), Some(_)) => Relation::DifferentGoals,
            _ => Relation::WithFollower,
        }
    }

    /// A short name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Relation::SameGoal => "same goal",
            Relation::DifferentGoals => "different goals",
            Relation::WithFollower => "with follower",
        }
    }
}

/// The measures of one trial (closed loop or human-human), partner 1 being
/// "the person".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialMeasures {
    /// Trial id.
    pub id: String,
    /// The person's class.
    pub person: Importance,
    /// How partner 2's goal relates to the person's in the study's
    /// human-human configuration.
    pub relation: Relation,
    /// The person's goal (1-based), if any.
    pub person_goal: Option<usize>,
    /// The goal the tray was released at.
    pub reached: Option<usize>,
    /// Reached the person's goal (a follower person: any goal).
    pub success: bool,
    /// Hit the time limit.
    pub timed_out: bool,
    /// Beep to arrival at the goal (the start of the hold), s.
    pub time_to_goal: Option<f64>,
    /// Largest excursion of the stretch from its median while carried, N
    /// (the fidelity report's definition).
    pub peak_stretch: Option<f64>,
    /// Mean absolute excursion of the stretch from its median while
    /// carried after the beep, N.
    pub mean_stretch: Option<f64>,
    /// Push-pull rounds: stretch pulses above 5 N (fidelity's pulses).
    pub rounds: usize,
    /// The person's positive horizontal work after the beep, J
    /// (`∫ max(0, F1·v1) dt`: the energy the person puts into the tray).
    pub person_work: f64,
    /// The person's negative horizontal work after the beep, J
    /// (`∫ max(0, -F1·v1) dt`: the person held back against the tray).
    pub person_negative_work: f64,
    /// Energy the tray puts into partner 2's side after the beep, J
    /// (`∫ max(0, -F2·v2) dt`: what moving the partner's side costs).
    pub energy_into_partner: f64,
}

/// Measures a trial from its recording (as logged, with sensor noise: the
/// same for closed-loop and human-human trials). `partners` is the study's
/// human-human configuration of the trial.
pub fn measure(
    meta: &TrialMeta,
    partners: &[GoalConfig; 2],
    rec: &Recording,
    truth: &GroundTruth,
    hold_after_arrival: f64,
) -> Result<TrialMeasures, Error> {
    let defs = fidelity::Definitions::default();
    let m = fidelity::measure::measure_trial(meta, rec, Some(truth), &defs).map_err(|e| {
        Error::Param {
            field: format!("trial {}", meta.id),
            message: e.to_string(),
        }
    })?;
    let kin = fidelity::kinematics::Kinematics::of(rec, &defs);
    let beep = rec.index_at(rec.beep_time);
    let dt = rec.dt();
    let mean_stretch = m.stretch.median.and_then(|base| {
        let ex: Vec<f64> = (beep..rec.len())
            .filter(|&i| kin.carried[i])
            .map(|i| (kin.stretch[i] - base).abs())
            .collect();
        (!ex.is_empty()).then(|| ex.iter().sum::<f64>() / ex.len() as f64)
    });
    let power = |k: usize, i: usize| {
        let f = rec.handles[k].force[i];
        let v = rec.handles[k].velocity[i];
        f[0] * v[0] + f[1] * v[1]
    };
    let (mut wp, mut wn, mut e2) = (0.0, 0.0, 0.0);
    for i in beep..rec.len() {
        let p1 = power(0, i);
        wp += p1.max(0.0) * dt;
        wn += (-p1).max(0.0) * dt;
        e2 += (-power(1, i)).max(0.0) * dt;
    }
    let person = partners[0];
    let reached = meta.outcome.reached_goal;
    let success = match person.goal {
        Some(g) => reached == Some(g),
        None => reached.is_some(),
    };
    let end = rec.time.last().copied().unwrap_or(0.0);
    let time_to_goal = (!meta.outcome.timed_out && reached.is_some())
        .then_some(end - hold_after_arrival - rec.beep_time);
    Ok(TrialMeasures {
        id: meta.id.clone(),
        person: person.importance,
        relation: Relation::of(partners),
        person_goal: person.goal,
        reached,
        success,
        timed_out: meta.outcome.timed_out,
        time_to_goal,
        peak_stretch: m.stretch.peak,
        mean_stretch,
        rounds: m.stretch.low.len(),
        person_work: wp,
        person_negative_work: wn,
        energy_into_partner: e2,
    })
}
