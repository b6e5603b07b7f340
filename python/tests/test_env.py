import functools

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

import comanip
import comanip.gym  # registers comanip/TrayCarry-v0
from comanip.gym import ENV_ID, TrayCarryEnv, leader_action
from gymnasium.utils.env_checker import check_env

QUICK = "builtin:quick"


def test_check_env():
    env = TrayCarryEnv(study=QUICK, partner="hard")
    check_env(env, skip_render_check=True)


def test_make_and_spaces():
    env = gymnasium.make(ENV_ID, study=QUICK, partner="soft")
    n = len(env.unwrapped.goals)
    assert env.observation_space.shape == (15 + 2 * n,)
    assert env.action_space.shape == (2,)
    obs, info = env.reset(seed=3)
    assert obs.dtype == np.float32 and env.observation_space.contains(obs)
    assert info["person"] == "soft" and 1 <= info["person_goal"] <= n
    # Goals are observed where the study puts them.
    g = np.array([(x, y) for _, x, y in env.unwrapped.goals], dtype=np.float32).ravel()
    np.testing.assert_array_equal(obs[15:], g)
    env.close()
    # The module:id form imports comanip.gym itself.
    env2 = gymnasium.make("comanip.gym:" + ENV_ID, study=QUICK, partner="soft")
    obs2, _ = env2.reset(seed=3)
    np.testing.assert_array_equal(obs, obs2)


def rollout(env, seed, steps=150):
    obs, info = env.reset(seed=seed)
    trace = [obs]
    rewards = []
    for k in range(steps):
        a = np.array([np.sin(0.05 * k), 0.3], dtype=np.float32)
        obs, r, term, trunc, info = env.step(a)
        trace.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    return np.array(trace), np.array(rewards), info


def test_same_seed_same_episode():
    a = rollout(TrayCarryEnv(study=QUICK, partner=None), 11)
    b = rollout(TrayCarryEnv(study=QUICK, partner=None), 11)
    np.testing.assert_array_equal(a[0], b[0])
    np.testing.assert_array_equal(a[1], b[1])
    assert a[2] == b[2]
    c = rollout(TrayCarryEnv(study=QUICK, partner=None), 12)
    assert not (a[0].shape == c[0].shape and np.array_equal(a[0], c[0]))


@pytest.mark.parametrize("partner", ["hard", "soft"])
def test_scripted_leader_reaches_the_persons_goal(partner):
    env = TrayCarryEnv(study=QUICK, partner=partner)
    reached = []
    for seed in (1, 2):
        obs, info = env.reset(seed=seed)
        goal = info["person_goal"]
        total = 0.0
        for _ in range(int(env.max_duration * env.control_hz) + 1):
            obs, r, term, trunc, info = env.step(leader_action(obs, goal))
            total += r
            if term or trunc:
                break
        assert term and not trunc, (seed, info)
        assert info["reached_goal"] == goal, (seed, info)
        assert info["distance"] < 0.15
        assert total > 10.0, total  # the goal bonus and the progress
        reached.append(goal)
    assert len(reached) == 2


def test_leading_to_a_wrong_goal_is_penalised():
    env = TrayCarryEnv(study=QUICK, partner="follower")
    obs, info = env.reset(seed=5)
    assert info["person_goal"] is None
    target = info["target_goal"]
    wrong = target % len(env.goals) + 1
    for _ in range(int(env.max_duration * env.control_hz) + 1):
        obs, r, term, trunc, info = env.step(leader_action(obs, wrong))
        if term or trunc:
            break
    assert term, info
    assert info["reached_goal"] == wrong
    assert r < 0, r


def test_time_limit_truncates():
    env = TrayCarryEnv(study=QUICK, partner="hard", max_duration=3.0)
    obs, info = env.reset(seed=0)
    steps = 0
    while True:
        obs, r, term, trunc, info = env.step(np.zeros(2, dtype=np.float32))
        steps += 1
        if term or trunc:
            break
    assert trunc and not term
    assert steps == 150  # 3 s at 50 Hz
    assert info["time"] >= 3.0
    with pytest.raises(comanip.ComanipError, match="reset"):
        env.step(np.zeros(2))


def test_bad_arguments_raise():
    with pytest.raises(comanip.ComanipError, match="partner"):
        TrayCarryEnv(study=QUICK, partner="bossy")
    with pytest.raises(comanip.ComanipError, match="control_hz"):
        TrayCarryEnv(study=QUICK, control_hz=33.0)
    with pytest.raises(comanip.ComanipError, match="goal=9"):
        TrayCarryEnv(study=QUICK, goal=9)
    with pytest.raises(comanip.ComanipError, match="missing.toml"):
        TrayCarryEnv(study="missing.toml")
    env = TrayCarryEnv(study=QUICK)
    with pytest.raises(comanip.ComanipError, match="reset"):
        env.step(np.zeros(2))
    env.reset(seed=0)
    with pytest.raises(comanip.ComanipError, match="not finite"):
        env.step(np.array([np.nan, 0.0]))
    with pytest.raises(comanip.ComanipError, match="shape"):
        env.step(np.zeros(3))


@pytest.mark.parametrize("context", ["fork", "spawn"])
def test_async_vector_env_matches_single_envs(context):
    # spawn pickles the constructors (no state shared with this process).
    make = functools.partial(TrayCarryEnv, study=QUICK, partner="hard")
    venv = gymnasium.vector.AsyncVectorEnv([make, make], context=context)
    try:
        obs, infos = venv.reset(seed=[21, 22])
        actions = np.array([[0.5, 0.0], [0.0, 0.5]], dtype=np.float32)
        for _ in range(10):
            obs, rew, term, trunc, infos = venv.step(actions)
    finally:
        venv.close()
    for i, seed in enumerate((21, 22)):
        env = TrayCarryEnv(study=QUICK, partner="hard")
        o, _ = env.reset(seed=seed)
        for _ in range(10):
            o, r, *_ = env.step(actions[i])
        np.testing.assert_array_equal(obs[i], o)
        assert rew[i] == r


def test_rust_vector_env_matches_single_envs_across_autoreset():
    from comanip.gym import TrayCarryVectorEnv

    kw = dict(study=QUICK, partner=None, max_duration=3.0)
    venv = TrayCarryVectorEnv(3, **kw)
    assert venv.observation_space.shape == (3, 15 + 2 * len(venv.goals))
    actions = np.array([[0.5, 0.0], [0.0, 0.5], [-0.3, 0.2]], dtype=np.float32)
    steps = 160  # the 3 s episodes end after 150 steps: one autoreset each
    obs, info = venv.reset(seed=40)
    vtrace = [obs]
    vrew = []
    ended = 0
    for _ in range(steps):
        obs, rew, term, trunc, info = venv.step(actions)
        assert venv.observation_space.contains(obs)
        ended += int((term | trunc).sum())
        vtrace.append(obs)
        vrew.append(rew)
    assert ended == 3
    vtrace = np.array(vtrace)
    vrew = np.array(vrew)
    for i in range(3):
        env = TrayCarryEnv(**kw)
        o, _ = env.reset(seed=40 + i)
        trace = [o]
        rews = []
        done = False
        for _ in range(steps):
            if done:  # next-step autoreset, as the vector env does it
                o, _ = env.reset()
                r, done = 0.0, False
            else:
                o, r, te, tr, _ = env.step(actions[i])
                done = te or tr
            trace.append(o)
            rews.append(r)
        np.testing.assert_array_equal(vtrace[:, i], np.array(trace), err_msg=f"env {i}")
        np.testing.assert_array_equal(vrew[:, i], np.array(rews), err_msg=f"env {i}")
    with pytest.raises(comanip.ComanipError, match="shape"):
        venv.step(np.zeros((2, 2)))
    with pytest.raises(comanip.ComanipError, match="num_envs"):
        TrayCarryVectorEnv(0, **kw)
