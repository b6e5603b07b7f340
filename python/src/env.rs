//! The core of the Gymnasium environment `comanip/TrayCarry-v0`: one
//! simulated person (a `sim` virtual partner at handle 1) and the robot
//! (`robot::Robot`, the admittance arm at handle 2) whose lead velocity is
//! the agent's action. Stepped through `sim::TrialSim` one control period
//! at a time; `python/comanip/gym.py` wraps it into a `gymnasium.Env`.
//!
//! Also the Rust-only loop of the benchmark (`bench_rust_steps`): the very
//! same `step` without Python in the loop.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use nalgebra::Vector3;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use recording::{GoalConfig, Importance};
use robot::{Command, Controller, Observation, Robot, RobotParams};
use scenarios::Study;
use sim::{HandAction, HandDriver, Sensation, TrialSim};

use crate::data::load_study;
use crate::{err, guard, rust_err};

/// What the agent's controller shares with the environment: the lead it
/// commands and the robot's latest observation.
#[derive(Default)]
struct Shared {
    lead: [f64; 2],
    obs: Option<Observation>,
}

/// The robot controller whose lead velocity is the agent's action.
struct AgentController {
    shared: Arc<Mutex<Shared>>,
}

impl Controller for AgentController {
    fn name(&self) -> String {
        "gym".into()
    }
    fn step(&mut self, obs: &Observation) -> Command {
        let mut s = self.shared.lock().unwrap_or_else(|p| p.into_inner());
        s.obs = Some(*obs);
        Command { lead: s.lead }
    }
    fn target(&self) -> Option<usize> {
        None
    }
}

/// A driver that remembers the force it applied last (for the reward).
struct Recorded<D> {
    driver: D,
    force: Vector3<f64>,
}

impl<D: HandDriver> HandDriver for Recorded<D> {
    fn name(&self) -> String {
        self.driver.name()
    }
    fn act(&mut self, sense: &Sensation) -> Result<HandAction, String> {
        let a = self.driver.act(sense)?;
        self.force = a.force;
        Ok(a)
    }
    fn intent(&self) -> recording::Label {
        self.driver.intent()
    }
    fn phase(&self) -> recording::Phase {
        self.driver.phase()
    }
    fn first_concession(&self) -> Option<f64> {
        self.driver.first_concession()
    }
}

/// Reward weights (see `python/README.md`).
#[derive(Debug, Clone, Copy)]
struct Weights {
    progress: f64,
    stretch: f64,
    effort: f64,
    goal: f64,
    wrong_goal: f64,
}

/// One episode.
struct Episode {
    sim: TrialSim,
    person: Recorded<agents::Partner>,
    robot: Recorded<Robot<'static>>,
    shared: Arc<Mutex<Shared>>,
    index: usize,
    person_cfg: GoalConfig,
    target: usize,
    dist: f64,
    steps: usize,
    done: bool,
}

/// What one control step gives.
struct StepOut {
    reward: f64,
    terminated: bool,
    truncated: bool,
    progress: f64,
    stretch: f64,
    effort: f64,
    reached: Option<usize>,
}

/// Number of observation values before the goals.
const OBS_FIXED: usize = 15;

/// The environment core.
#[pyclass(module = "comanip._core")]
pub struct TrayCarryCore {
    study: Study,
    person: Option<Importance>,
    goal: Option<usize>,
    control_hz: f64,
    period: usize,
    max_duration: Option<f64>,
    params: RobotParams,
    weights: Weights,
    // A `Mutex` only to make the class `Sync` (a `Robot` boxes its
    // controller as `dyn Controller`, which is `Send` but not `Sync`); every
    // access goes through `&mut self` and `get_mut`, which takes no lock.
    ep: Mutex<Option<Episode>>,
}

fn parse_importance(s: &str) -> PyResult<Importance> {
    match s.trim() {
        "hard" => Ok(Importance::Hard),
        "soft" => Ok(Importance::Soft),
        "follower" => Ok(Importance::Follower),
        other => Err(err(format!(
            "partner=`{other}`: expected `hard`, `soft`, `follower` or None (as the study draws it)"
        ))),
    }
}

fn importance_name(i: Importance) -> &'static str {
    match i {
        Importance::Hard => "hard",
        Importance::Soft => "soft",
        Importance::Follower => "follower",
    }
}

fn finite_nonneg(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(err(format!("{name}={v}: expected a finite number >= 0")))
    }
}

impl TrayCarryCore {
    #[allow(clippy::too_many_arguments)]
    fn build(
        study: Option<&str>,
        partner: Option<&str>,
        goal: Option<usize>,
        control_hz: f64,
        max_duration: Option<f64>,
        robot_control_hz: f64,
        w: [f64; 5],
    ) -> PyResult<Self> {
        let study = load_study(study, None)?;
        let person = partner.map(parse_importance).transpose()?;
        let n = study.n_goals();
        if let Some(g) = goal {
            if g == 0 || g > n {
                return Err(err(format!(
                    "goal={g}: expected 1 ..= {n} (the study `{}` has {n} goals)",
                    study.name
                )));
            }
            if person == Some(Importance::Follower) {
                return Err(err(format!(
                    "goal={g} with partner=`follower`: a follower has no goal"
                )));
            }
        }
        let dt = study.rig.physics_dt;
        let per = 1.0 / (control_hz * dt);
        if !(control_hz.is_finite() && control_hz > 0.0)
            || per < 1.0
            || (per - per.round()).abs() > 1e-6
        {
            return Err(err(format!(
                "control_hz={control_hz}: expected a rate that divides the physics rate {} Hz (e.g. 50, 100, 200)",
                1.0 / dt
            )));
        }
        if let Some(m) = max_duration {
            if !(m.is_finite() && m > 0.0) {
                return Err(err(format!("max_duration={m}: expected seconds > 0")));
            }
        }
        let params = RobotParams {
            control_rate_hz: robot_control_hz,
            ..RobotParams::default()
        };
        params.validate(dt).map_err(|e| rust_err(&e))?;
        let weights = Weights {
            progress: finite_nonneg("w_progress", w[0])?,
            stretch: finite_nonneg("w_stretch", w[1])?,
            effort: finite_nonneg("w_effort", w[2])?,
            goal: finite_nonneg("w_goal", w[3])?,
            wrong_goal: finite_nonneg("w_wrong_goal", w[4])?,
        };
        Ok(TrayCarryCore {
            study,
            person,
            goal,
            control_hz,
            period: per.round() as usize,
            max_duration,
            params,
            weights,
            ep: Mutex::new(None),
        })
    }

    fn n_goals(&self) -> usize {
        self.study.n_goals()
    }

    fn episode(&mut self) -> &mut Option<Episode> {
        self.ep.get_mut().unwrap_or_else(|p| p.into_inner())
    }

    fn reset_inner(&mut self, seed: u64) -> PyResult<()> {
        *self.episode() = None;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let index = rng.random_range(0..self.study.interactions);
        let mut spec = self
            .study
            .trial_spec(index)
            .ok_or_else(|| err(format!("no trial {index} in the study")))?;
        spec.seed = rng.random::<u64>() >> 1;
        if let Some(m) = self.max_duration {
            spec.max_duration = m;
        }
        let n = spec.goals.len();
        let importance = self.person.unwrap_or(spec.partners[0].importance);
        let goal = match importance {
            Importance::Follower => None,
            _ => Some(
                self.goal
                    .or(spec.partners[0].goal)
                    .unwrap_or_else(|| rng.random_range(1..=n)),
            ),
        };
        spec.partners[0] = GoalConfig { importance, goal };
        let target = goal.unwrap_or_else(|| robot::closed_loop::robot_goal(&spec));
        let person = sim::build_partner(&spec, 0).map_err(|e| rust_err(&e))?;
        let shared = Arc::new(Mutex::new(Shared::default()));
        let robot = Robot::new(
            self.params.clone(),
            sim::trial_context(&spec),
            Box::new(AgentController {
                shared: Arc::clone(&shared),
            }),
            sim::derive_seed(spec.seed, "robot"),
        )
        .map_err(|e| rust_err(&e))?;
        let sim = TrialSim::new(&spec).map_err(|e| rust_err(&e))?;
        let mut ep = Episode {
            sim,
            person: Recorded {
                driver: person,
                force: Vector3::zeros(),
            },
            robot: Recorded {
                driver: robot,
                force: Vector3::zeros(),
            },
            shared,
            index,
            person_cfg: spec.partners[0],
            target,
            dist: 0.0,
            steps: 0,
            done: false,
        };
        // The pre-roll (lift and hold before the recording starts): the
        // robot lifts with the person, leading nowhere.
        while ep.sim.time() < 0.0 && !ep.sim.is_done() {
            let mut d: [&mut dyn HandDriver; 2] = [&mut ep.person, &mut ep.robot];
            ep.sim.step(&mut d).map_err(|e| rust_err(&e))?;
        }
        ep.dist = dist_to(&ep.sim, ep.target);
        *self.episode() = Some(ep);
        Ok(())
    }

    fn step_inner(&mut self, action: [f64; 2]) -> PyResult<StepOut> {
        let w = self.weights;
        let lead_speed = self.params.lead_speed;
        let period = self.period;
        let Some(ep) = self.episode().as_mut() else {
            return Err(err("step() before reset(): call reset() first"));
        };
        if ep.done {
            return Err(err(
                "step() after the episode ended (terminated or truncated): call reset() first",
            ));
        }
        if !action.iter().all(|a| a.is_finite()) {
            return Err(err(format!("action {action:?} is not finite")));
        }
        let a = action.map(|v| v.clamp(-1.0, 1.0) * lead_speed);
        ep.shared.lock().unwrap_or_else(|p| p.into_inner()).lead = a;
        let dt = ep.sim.spec().rig.physics_dt;
        let (mut stretch, mut effort) = (0.0, 0.0);
        for _ in 0..period {
            let mut d: [&mut dyn HandDriver; 2] = [&mut ep.person, &mut ep.robot];
            let done = ep.sim.step(&mut d).map_err(|e| rust_err(&e))?;
            let tray = ep.sim.tray();
            // Internal (stretch) force along the tray axis, person handle
            // from the robot's: > 0 pulls the tray apart.
            let axis = tray.orientation * Vector3::new(0.0, -1.0, 0.0);
            let s = 0.5 * (ep.person.force.dot(&axis) - ep.robot.force.dot(&axis));
            stretch += s.abs() * dt;
            effort += ep.robot.force.xy().norm() * dt;
            if done {
                break;
            }
        }
        ep.steps += 1;
        let d = dist_to(&ep.sim, ep.target);
        let progress = ep.dist - d;
        ep.dist = d;
        let spec = ep.sim.spec();
        let (mut terminated, mut truncated, mut reached) = (false, false, None);
        if ep.sim.is_done() {
            ep.done = true;
            if ep.sim.time() < spec.max_duration - 0.5 * dt {
                terminated = true;
                let p = ep.sim.tray().position;
                reached = spec
                    .goals
                    .iter()
                    .enumerate()
                    .map(|(i, g)| (i + 1, (g.position[0] - p.x).hypot(g.position[1] - p.y)))
                    .filter(|&(_, d)| d < spec.arrival_radius)
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .map(|(i, _)| i);
            } else {
                truncated = true;
            }
        }
        let mut reward = w.progress * progress - w.stretch * stretch - w.effort * effort;
        if terminated {
            reward += if reached == Some(ep.target) {
                w.goal
            } else {
                -w.wrong_goal
            };
        }
        Ok(StepOut {
            reward,
            terminated,
            truncated,
            progress,
            stretch,
            effort,
            reached,
        })
    }

    fn obs_vec(&mut self) -> Vec<f32> {
        let n = self.n_goals();
        let mut v = vec![0f32; OBS_FIXED + 2 * n];
        let Some(ep) = self.episode().as_ref() else {
            return v;
        };
        let spec = ep.sim.spec();
        let o = ep.shared.lock().unwrap_or_else(|p| p.into_inner()).obs;
        if let Some(o) = o {
            let put = |v: &mut Vec<f32>, at: usize, x: &[f64]| {
                for (i, &xi) in x.iter().enumerate() {
                    v[at + i] = xi as f32;
                }
            };
            put(&mut v, 0, &o.wrist_force);
            put(&mut v, 3, &o.handle_velocity);
            put(&mut v, 6, &o.tray_position);
            let dx = o.partner_position[0] - o.handle_position[0];
            let dy = o.partner_position[1] - o.handle_position[1];
            v[9] = dx.atan2(-dy) as f32;
            put(&mut v, 10, &o.tray_velocity);
            v[13] = (o.time - spec.beep_time) as f32;
            v[14] = if o.carrying { 1.0 } else { 0.0 };
        }
        for (i, g) in spec.goals.iter().enumerate() {
            v[OBS_FIXED + 2 * i] = g.position[0] as f32;
            v[OBS_FIXED + 2 * i + 1] = g.position[1] as f32;
        }
        v
    }

    fn info<'py>(
        &mut self,
        py: Python<'py>,
        out: Option<&StepOut>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let Some(ep) = self.episode().as_ref() else {
            return Ok(d);
        };
        let spec = ep.sim.spec();
        d.set_item("time", ep.sim.time())?;
        d.set_item("trial", &spec.id)?;
        d.set_item("trial_index", ep.index)?;
        d.set_item("person", importance_name(ep.person_cfg.importance))?;
        d.set_item("person_goal", ep.person_cfg.goal)?;
        d.set_item("target_goal", ep.target)?;
        d.set_item("distance", ep.dist)?;
        let p = ep.sim.tray().position;
        d.set_item("tray_position", (p.x, p.y, p.z))?;
        d.set_item("beep_time", spec.beep_time)?;
        if let Some(o) = out {
            d.set_item("progress", o.progress)?;
            d.set_item("stretch_impulse", o.stretch)?;
            d.set_item("effort_impulse", o.effort)?;
            d.set_item("reached_goal", o.reached)?;
        }
        Ok(d)
    }
}

fn dist_to(sim: &TrialSim, target: usize) -> f64 {
    let g = sim.spec().goals[target - 1].position;
    let p = sim.tray().position;
    (g[0] - p.x).hypot(g[1] - p.y)
}

#[pymethods]
impl TrayCarryCore {
    /// See `comanip.gym.TrayCarryEnv` for the arguments.
    #[new]
    #[pyo3(signature = (study=None, partner=None, goal=None, control_hz=50.0, max_duration=None, robot_control_hz=200.0, w_progress=10.0, w_stretch=0.02, w_effort=0.002, w_goal=10.0, w_wrong_goal=5.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        study: Option<&str>,
        partner: Option<&str>,
        goal: Option<usize>,
        control_hz: f64,
        max_duration: Option<f64>,
        robot_control_hz: f64,
        w_progress: f64,
        w_stretch: f64,
        w_effort: f64,
        w_goal: f64,
        w_wrong_goal: f64,
    ) -> PyResult<Self> {
        guard("TrayCarry", || {
            Self::build(
                study,
                partner,
                goal,
                control_hz,
                max_duration,
                robot_control_hz,
                [w_progress, w_stretch, w_effort, w_goal, w_wrong_goal],
            )
        })
    }

    /// Length of the observation vector.
    #[getter]
    fn obs_dim(&self) -> usize {
        OBS_FIXED + 2 * self.n_goals()
    }

    /// Number of goals.
    #[getter]
    fn n_goals_(&self) -> usize {
        self.n_goals()
    }

    /// The robot's largest lead speed (an action of norm 1), m/s.
    #[getter]
    fn lead_speed(&self) -> f64 {
        self.params.lead_speed
    }

    /// The agent's control rate, Hz.
    #[getter]
    fn control_hz(&self) -> f64 {
        self.control_hz
    }

    /// Physics steps per control step.
    #[getter]
    fn period(&self) -> usize {
        self.period
    }

    /// The study's time limit (or the override), s.
    #[getter]
    fn max_duration(&self) -> f64 {
        self.max_duration.unwrap_or(self.study.timing.max_duration)
    }

    /// The goals `(name, x, y)`.
    #[getter]
    fn goals(&self) -> Vec<(String, f64, f64)> {
        self.study
            .goal_list()
            .into_iter()
            .map(|g| (g.name, g.position[0], g.position[1]))
            .collect()
    }

    /// Starts an episode: trial drawn from the study by `seed`, which also
    /// seeds the simulation; returns `(obs, info)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: u64,
    ) -> PyResult<(Bound<'py, numpy::PyArray1<f32>>, Bound<'py, PyDict>)> {
        guard("reset", || self.reset_inner(seed))?;
        Ok((self.obs_vec().into_pyarray(py), self.info(py, None)?))
    }

    /// One control period with lead velocity `action * lead_speed` (each
    /// component clipped to [-1, 1]); returns `(obs, reward, terminated,
    /// truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        ax: f64,
        ay: f64,
    ) -> PyResult<(
        Bound<'py, numpy::PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let out = guard("step", || self.step_inner([ax, ay]))?;
        Ok((
            self.obs_vec().into_pyarray(py),
            out.reward,
            out.terminated,
            out.truncated,
            self.info(py, Some(&out))?,
        ))
    }
}

/// A batch of environments, stepped in parallel on the rayon pool with the
/// GIL released (`comanip.gym.TrayCarryVectorEnv` wraps it). The caller
/// resets each sub-environment (`reset(i, seed)`) and steps them all with
/// one `(n, 2)` action array; a sub-environment masked inactive keeps its
/// state (the vector env's next-step autoreset).
#[pyclass(module = "comanip._core")]
pub struct TrayCarryBatchCore {
    envs: Vec<TrayCarryCore>,
}

/// What one batch step returns: observations `(n, d)`, rewards,
/// terminated, truncated, reached goal (0 = none), distance to the target.
type BatchOut<'py> = (
    Bound<'py, numpy::PyArray2<f32>>,
    Bound<'py, numpy::PyArray1<f64>>,
    Bound<'py, numpy::PyArray1<bool>>,
    Bound<'py, numpy::PyArray1<bool>>,
    Bound<'py, numpy::PyArray1<i64>>,
    Bound<'py, numpy::PyArray1<f64>>,
);

#[pymethods]
impl TrayCarryBatchCore {
    /// `n` sub-environments, each as `TrayCarryCore(...)` with these
    /// arguments.
    #[new]
    #[pyo3(signature = (n, study=None, partner=None, goal=None, control_hz=50.0, max_duration=None, robot_control_hz=200.0, w_progress=10.0, w_stretch=0.02, w_effort=0.002, w_goal=10.0, w_wrong_goal=5.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        n: usize,
        study: Option<&str>,
        partner: Option<&str>,
        goal: Option<usize>,
        control_hz: f64,
        max_duration: Option<f64>,
        robot_control_hz: f64,
        w_progress: f64,
        w_stretch: f64,
        w_effort: f64,
        w_goal: f64,
        w_wrong_goal: f64,
    ) -> PyResult<Self> {
        if n == 0 {
            return Err(err("num_envs=0: expected at least 1 sub-environment"));
        }
        let envs = (0..n)
            .map(|_| {
                guard("TrayCarryBatch", || {
                    TrayCarryCore::build(
                        study,
                        partner,
                        goal,
                        control_hz,
                        max_duration,
                        robot_control_hz,
                        [w_progress, w_stretch, w_effort, w_goal, w_wrong_goal],
                    )
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
        Ok(TrayCarryBatchCore { envs })
    }

    /// Number of sub-environments.
    #[getter]
    fn n(&self) -> usize {
        self.envs.len()
    }

    /// Length of one observation vector.
    #[getter]
    fn obs_dim(&self) -> usize {
        OBS_FIXED + 2 * self.envs[0].n_goals()
    }

    /// Resets sub-environments `indices` with `seeds` (in parallel, GIL
    /// released); returns their observations, shape `(len(indices), d)`,
    /// and their `(person_goal or 0, target_goal)`.
    #[allow(clippy::type_complexity)]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        indices: Vec<usize>,
        seeds: Vec<u64>,
    ) -> PyResult<(Bound<'py, numpy::PyArray2<f32>>, Vec<(usize, usize)>)> {
        let n = self.envs.len();
        if indices.len() != seeds.len() {
            return Err(err(format!(
                "reset: {} indices and {} seeds",
                indices.len(),
                seeds.len()
            )));
        }
        let mut want: Vec<Option<u64>> = vec![None; n];
        for (&i, &s) in indices.iter().zip(&seeds) {
            if i >= n {
                return Err(err(format!("reset: index {i}, expected 0 ..= {}", n - 1)));
            }
            want[i] = Some(s);
        }
        let d = self.obs_dim();
        let envs = &mut self.envs;
        let rows = py.detach(|| {
            guard("TrayCarryBatch.reset", || {
                use rayon::prelude::*;
                envs.par_iter_mut()
                    .zip(want.par_iter())
                    .map(|(e, s)| match s {
                        Some(s) => {
                            e.reset_inner(*s)?;
                            let goals = e
                                .episode()
                                .as_ref()
                                .map_or((0, 0), |ep| (ep.person_cfg.goal.unwrap_or(0), ep.target));
                            Ok(Some((e.obs_vec(), goals)))
                        }
                        None => Ok(None),
                    })
                    .collect::<PyResult<Vec<_>>>()
            })
        })?;
        let mut obs = numpy::ndarray::Array2::<f32>::zeros((indices.len(), d));
        let mut goals = Vec::with_capacity(indices.len());
        for (r, &i) in indices.iter().enumerate() {
            if let Some((v, g)) = &rows[i] {
                obs.row_mut(r)
                    .assign(&numpy::ndarray::ArrayView1::from(&v[..]));
                goals.push(*g);
            }
        }
        Ok((obs.into_pyarray(py), goals))
    }

    /// One control step of every sub-environment whose `active` entry is
    /// true (all when `None`) with its row of `actions` (shape `(n, 2)`), in
    /// parallel with the GIL released. An inactive one returns its current
    /// observation, reward 0 and no termination.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: numpy::PyReadonlyArray2<'py, f64>,
        active: Option<Vec<bool>>,
    ) -> PyResult<BatchOut<'py>> {
        let n = self.envs.len();
        let a = actions.as_array();
        if a.nrows() != n || a.ncols() != 2 {
            return Err(err(format!(
                "actions: shape ({}, {}), expected ({n}, 2)",
                a.nrows(),
                a.ncols()
            )));
        }
        let acts: Vec<[f64; 2]> = a.rows().into_iter().map(|r| [r[0], r[1]]).collect();
        let active = active.unwrap_or_else(|| vec![true; n]);
        if active.len() != n {
            return Err(err(format!(
                "active: {} entries, expected {n}",
                active.len()
            )));
        }
        let d = self.obs_dim();
        let envs = &mut self.envs;
        let outs = py.detach(|| {
            guard("TrayCarryBatch.step", || {
                use rayon::prelude::*;
                envs.par_iter_mut()
                    .zip(acts.par_iter())
                    .zip(active.par_iter())
                    .map(|((e, act), &on)| {
                        let out = if on { Some(e.step_inner(*act)?) } else { None };
                        let dist = e.episode().as_ref().map_or(f64::NAN, |ep| ep.dist);
                        Ok((e.obs_vec(), out, dist))
                    })
                    .collect::<PyResult<Vec<_>>>()
            })
        })?;
        let mut obs = numpy::ndarray::Array2::<f32>::zeros((n, d));
        let (mut rew, mut term, mut trunc, mut reached, mut dist) = (
            vec![0.0; n],
            vec![false; n],
            vec![false; n],
            vec![0i64; n],
            vec![0.0; n],
        );
        for (i, (v, out, di)) in outs.into_iter().enumerate() {
            obs.row_mut(i)
                .assign(&numpy::ndarray::ArrayView1::from(&v[..]));
            dist[i] = di;
            if let Some(o) = out {
                rew[i] = o.reward;
                term[i] = o.terminated;
                trunc[i] = o.truncated;
                reached[i] = o.reached.map_or(0, |g| g as i64);
            }
        }
        Ok((
            obs.into_pyarray(py),
            rew.into_pyarray(py),
            term.into_pyarray(py),
            trunc.into_pyarray(py),
            reached.into_pyarray(py),
            dist.into_pyarray(py),
        ))
    }
}

/// The Rust-only benchmark loop: an environment built with the same
/// arguments as `TrayCarryCore(study, partner, control_hz=...)`, reset with
/// `seeds[0]` (then `seeds[1]`, ... cycling, whenever an episode ends; the
/// core seeds the Python loop used, so both loops simulate the same
/// episodes), stepped `n` times with action `(ax, ay)`; returns the wall
/// time of each step (`step` and the observation vector), s; resets are
/// excluded, as in the Python loop it is compared with.
#[pyfunction]
#[pyo3(signature = (n, seeds, study=None, partner=None, ax=0.0, ay=0.0, control_hz=50.0))]
#[allow(clippy::too_many_arguments)]
fn bench_rust_steps(
    py: Python<'_>,
    n: usize,
    seeds: Vec<u64>,
    study: Option<&str>,
    partner: Option<&str>,
    ax: f64,
    ay: f64,
    control_hz: f64,
) -> PyResult<Vec<f64>> {
    if seeds.is_empty() {
        return Err(err("seeds: expected at least one episode seed"));
    }
    let mut core = TrayCarryCore::build(
        study,
        partner,
        None,
        control_hz,
        None,
        200.0,
        [10.0, 0.02, 0.002, 10.0, 5.0],
    )?;
    py.detach(|| {
        guard("bench_rust_steps", || {
            let mut times = Vec::with_capacity(n);
            let mut e = 0;
            core.reset_inner(seeds[0])?;
            for _ in 0..n {
                let t0 = Instant::now();
                let out = core.step_inner([ax, ay])?;
                let obs = core.obs_vec();
                times.push(t0.elapsed().as_secs_f64());
                std::hint::black_box(obs);
                if out.terminated || out.truncated {
                    e += 1;
                    core.reset_inner(seeds[e % seeds.len()])?;
                }
            }
            Ok(times)
        })
    })
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<TrayCarryCore>()?;
    m.add_class::<TrayCarryBatchCore>()?;
    m.add_function(wrap_pyfunction!(bench_rust_steps, m)?)?;
    Ok(())
}
