"""The Gymnasium environment ``comanip/TrayCarry-v0``: be the robot partner.

One simulated person (a virtual partner of the study, at handle 1) carries
the tray with the robot (the ``robot`` crate's admittance-controlled arm on
a mobile base, at handle 2). The agent sets the robot's **lead velocity**
each control step; the arm's admittance still yields to the force it feels,
exactly as the robot's built-in controllers (follower, leader, recognizer)
drive it. Importing this module registers the environment::

    import gymnasium, comanip.gym
    env = gymnasium.make("comanip/TrayCarry-v0", study="builtin:quick", partner="hard")

Spaces (``n`` = the study's goals; world frame, SI units):

* action ``Box(-1, 1, (2,), float32)``: the lead velocity ``(vx, vy)`` in
  units of the robot's lead speed (0.8 m/s); components outside are
  clipped; ``(0, 0)`` is a pure admittance follower.
* observation ``Box(-inf, inf, (15 + 2 n,), float32)``, what the robot
  senses (at its 200 Hz outer loop, 5 ms sensing delay): ``[0:3]`` its own
  wrist force (N, on the tray, with sensor noise), ``[3:6]`` its handle
  velocity, ``[6:9]`` tray-centre position, ``[9]`` tray yaw (rad, 0 = the
  dyad faces +x), ``[10:13]`` tray-centre velocity, ``[13]`` time since the
  start beep (s), ``[14]`` 1 once the tray is carried, ``[15:]`` the goal
  positions ``x1 y1 x2 y2 ...``.

Reward per control step (weights are constructor arguments)::

    w_progress * (d_before - d_after)        # metres toward the target goal
  - w_stretch  * integral |stretch| dt       # internal force along the tray, N s
  - w_effort   * integral |F_robot,xy| dt    # the robot's horizontal force, N s
  + w_goal       at termination at the target goal
  - w_wrong_goal at termination at another goal

The target goal is the person's goal (``info["person_goal"]``; for a
follower person the robot's own task goal). ``terminated`` when the trial
ends at a goal (the tray rests within the arrival radius, a partner
releases, after the rig's hold time), ``truncated`` at the time limit
(the study's ``max_duration``, or ``max_duration=``). ``reset(seed=...)``
draws the trial from the study and seeds the simulation: the same seed
gives the same episode, bit for bit.
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - depends on the install
    raise ImportError("comanip.gym needs gymnasium: pip install 'comanip[gym]'") from e

from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core
from ._core import ComanipError

ENV_ID = "comanip/TrayCarry-v0"


def observation_space(n: int) -> spaces.Box:
    """The observation space of ``n`` values (15 + 2 per goal), bounds by channel."""
    high = np.empty(n, dtype=np.float32)
    high[0:3] = 1e3  # wrist force, N (the arm's limit is 60 N)
    high[3:6] = 10.0  # handle velocity, m/s
    high[6:9] = 1e4  # tray position, m
    high[9] = np.pi  # yaw, rad
    high[10:13] = 10.0  # tray velocity, m/s (the rig's bound is lower)
    high[13] = 1e4  # time since the beep, s
    high[14] = 1.0  # carried
    high[15:] = 1e4  # goal positions, m
    low = -high
    low[14] = 0.0
    return spaces.Box(low, high, dtype=np.float32)


class TrayCarryEnv(gymnasium.Env):
    """The robot partner of a tray-carrying dyad (see the module docstring).

    Arguments: ``study`` (a TOML file or ``builtin:NAME``, default
    ``builtin:icmi23``), ``partner`` (the person: ``hard`` (default),
    ``soft``, ``follower`` or ``None`` as the study draws it per trial), ``goal`` (the
    person's goal, 1-based; ``None``: the trial's or a random one),
    ``control_hz`` (the agent's rate, a divisor of the 1 kHz physics rate;
    default 50), ``max_duration`` (time limit, s), ``robot_control_hz``
    (the arm's outer loop, 200 or 1000) and the reward weights.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        study: Optional[str] = None,
        partner: Optional[str] = "hard",
        goal: Optional[int] = None,
        control_hz: float = 50.0,
        max_duration: Optional[float] = None,
        robot_control_hz: float = 200.0,
        w_progress: float = 10.0,
        w_stretch: float = 0.02,
        w_effort: float = 0.002,
        w_goal: float = 10.0,
        w_wrong_goal: float = 5.0,
        render_mode: Optional[str] = None,
    ):
        if render_mode is not None:
            raise ComanipError(f"render_mode={render_mode!r}: the environment does not render")
        if goal is not None and goal < 1:
            raise ComanipError(f"goal={goal}: expected a goal number >= 1")
        self._core = _core.TrayCarryCore(
            study=None if study is None else str(study),
            partner=partner,
            goal=goal,
            control_hz=float(control_hz),
            max_duration=max_duration,
            robot_control_hz=float(robot_control_hz),
            w_progress=w_progress,
            w_stretch=w_stretch,
            w_effort=w_effort,
            w_goal=w_goal,
            w_wrong_goal=w_wrong_goal,
        )
        self.render_mode = None
        self.action_space = spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)
        self.observation_space = observation_space(self._core.obs_dim)
        self.goals = self._core.goals
        self.control_hz = self._core.control_hz
        self.lead_speed = self._core.lead_speed
        self.max_duration = self._core.max_duration
        self.core_seed: Optional[int] = None

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        # One draw of the env's seeded generator seeds the Rust episode.
        self.core_seed = int(self.np_random.integers(0, 2**63 - 1))
        obs, info = self._core.reset(self.core_seed)
        return obs, dict(info)

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,):
            raise ComanipError(f"action of shape {np.shape(action)}: expected (2,) (vx, vy)")
        obs, reward, terminated, truncated, info = self._core.step(float(a[0]), float(a[1]))
        return obs, float(reward), bool(terminated), bool(truncated), dict(info)


class TrayCarryVectorEnv(VectorEnv):
    """``num_envs`` TrayCarry environments stepped in parallel in Rust.

    One ``step`` steps every sub-environment on the rayon thread pool with
    the GIL released (no processes, no pipes), so it scales to the cores.
    Same arguments as :class:`TrayCarryEnv`. Sub-environment ``i`` is
    :class:`TrayCarryEnv` reset with seed ``seed + i`` (or ``seed[i]``):
    the same episodes, bit for bit, including the later ones (each
    sub-environment draws its next episode's seed from its own generator as
    the single env does). Autoreset: next step (the step after an episode
    ended resets that sub-environment and returns its first observation,
    reward 0). ``infos`` holds ``reached_goal`` (0 = none), ``distance``
    (to the target goal) and, after a reset, ``person_goal`` (0 for a
    follower) and ``target_goal``.
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 2, **kwargs: Any):
        if num_envs < 1:
            raise ComanipError(f"num_envs={num_envs}: expected at least 1")
        probe = TrayCarryEnv(**kwargs)  # validates the arguments, gives the spaces
        args = dict(
            study=None if kwargs.get("study") is None else str(kwargs["study"]),
            partner=kwargs.get("partner", "hard"),
            goal=kwargs.get("goal"),
            control_hz=float(kwargs.get("control_hz", 50.0)),
            max_duration=kwargs.get("max_duration"),
            robot_control_hz=float(kwargs.get("robot_control_hz", 200.0)),
        )
        for w in ("w_progress", "w_stretch", "w_effort", "w_goal", "w_wrong_goal"):
            if w in kwargs:
                args[w] = float(kwargs[w])
        self._core = _core.TrayCarryBatchCore(num_envs, **args)
        self.num_envs = num_envs
        self.single_observation_space = probe.observation_space
        self.single_action_space = probe.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.render_mode = None
        self.goals = probe.goals
        self._rngs: list = [None] * num_envs
        self._autoreset = np.zeros(num_envs, dtype=bool)
        self._obs = np.zeros((num_envs, self.single_observation_space.shape[0]), np.float32)

    def _reset_some(self, idx: list, seeds: list) -> Dict[str, Any]:
        core_seeds = []
        for i, s in zip(idx, seeds):
            if s is not None or self._rngs[i] is None:
                self._rngs[i], _ = seeding.np_random(s)
            core_seeds.append(int(self._rngs[i].integers(0, 2**63 - 1)))
        obs, goals = self._core.reset(idx, core_seeds)
        self._obs[idx] = obs
        person = np.zeros(self.num_envs, dtype=np.int64)
        target = np.zeros(self.num_envs, dtype=np.int64)
        mask = np.zeros(self.num_envs, dtype=bool)
        for r, i in enumerate(idx):
            person[i], target[i] = goals[r]
            mask[i] = True
        return {"person_goal": person, "_person_goal": mask, "target_goal": target, "_target_goal": mask}

    def reset(
        self, *, seed: Any = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        if seed is None:
            seeds = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ComanipError(f"seed: {len(seeds)} seeds for {self.num_envs} sub-environments")
        info = self._reset_some(list(range(self.num_envs)), seeds)
        self._autoreset[:] = False
        return self._obs.copy(), info

    def step(self, actions: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        a = np.ascontiguousarray(np.asarray(actions, dtype=np.float64))
        if a.shape != (self.num_envs, 2):
            raise ComanipError(f"actions of shape {a.shape}: expected ({self.num_envs}, 2)")
        info: Dict[str, Any] = {}
        again = np.flatnonzero(self._autoreset).tolist()
        if again:
            info.update(self._reset_some(again, [None] * len(again)))
        active = (~self._autoreset).tolist()
        obs, rew, term, trunc, reached, dist = self._core.step(a, active)
        self._obs[:] = obs
        self._autoreset = term | trunc
        stepped = np.asarray(active, dtype=bool)
        info["reached_goal"] = reached
        info["_reached_goal"] = stepped
        info["distance"] = dist
        info["_distance"] = np.ones(self.num_envs, dtype=bool)
        return self._obs.copy(), rew, term, trunc, info


def register_envs() -> None:
    """Registers ``comanip/TrayCarry-v0`` (idempotent)."""
    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point="comanip.gym:TrayCarryEnv")


def leader_action(obs: np.ndarray, goal: int) -> np.ndarray:
    """A scripted policy: lead straight to goal ``goal`` (1-based) from the observed tray position.

    Full lead speed far from the goal, slowing within 0.5 m so that the tray
    comes to rest inside the arrival radius.
    """
    g = obs[15 + 2 * (goal - 1) : 17 + 2 * (goal - 1)].astype(np.float64)
    d = g - obs[6:8].astype(np.float64)
    dist = float(np.hypot(d[0], d[1]))
    if dist < 1e-9:
        return np.zeros(2, dtype=np.float32)
    speed = min(1.0, dist / 0.5)
    return (d / dist * speed).astype(np.float32)


register_envs()
