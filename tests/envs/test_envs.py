"""The worlds as Gymnasium environments (repro.envs): API conformance, and the adapter is the
world itself (same physics, same goal flags, bit for bit)."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import InvalidAction, ResetNeeded
from gymnasium.utils.env_checker import check_env

import repro.envs
from repro.learning import BehaviorModule, Quantizer
from repro.pipeline.trial import hold as trial_hold
from repro.worlds import Placement, make_world, render

gym.register_envs(repro.envs)
IDS = ("repro/Soccer-v0", "repro/Tabletop-v0")


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id, render_mode="rgb_array")
        check_env(env.unwrapped)
        env.close()


@pytest.mark.parametrize("observation", ["state", "behavior", "positions"])
def test_check_env_passes_for_every_observation_and_hold(observation):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make("repro/Tabletop-v0", observation=observation, hold="until_change")
        check_env(env.unwrapped, skip_render_check=True)


def _world_rollout(world, placement, col, actions):
    """The world's own rollout: (frames, latched flags) after each action, stopping at the
    goal as the env does."""
    ep = world.new_episode(placement, "learner")
    frames, flags = [ep.frame()], []
    for a in actions:
        f = ep.step(a, stop_on=col)
        frames.append(ep.frame())
        flags.append(f)
        if f[col]:
            break
    return frames, flags


@pytest.mark.parametrize("world_name,behavior,index", [
    ("soccer", "approach_ball", 7), ("soccer", "shoot", 100), ("tabletop", "blue_to_cyan", 40),
])
def test_transitions_and_goal_flags_equal_the_worlds_rollout(world_name, behavior, index):
    world = make_world(world_name)
    col = [b.name for b in world.behaviors].index(behavior)
    placement = world.evaluation_placements("learner")[index]
    rng = np.random.default_rng(11)
    actions = [int(a) for a in rng.integers(len(world.actions), size=world.episode_steps)]
    if behavior == "approach_ball":  # pushing the ball reaches it: a run that ends at a goal
        actions = [2] * world.episode_steps
    frames, flags = _world_rollout(world, placement, col, actions)

    env = gym.make(f"repro/{world_name.capitalize()}-v0", behavior=behavior)
    obs, info = env.reset(options={"placement": index})
    assert info["placement"] == placement
    assert np.array_equal(obs, world.state_vars(frames[0]))
    assert np.array_equal(info["goal_flags"], world.goals(frames[0]))
    for t, a in enumerate(actions):
        obs, reward, terminated, truncated, info = env.step(a)
        frame = frames[t + 1]
        for k in world.frame_keys:
            assert np.array_equal(info["frame"][k], frame[k]), (t, k)
        assert np.array_equal(obs, world.state_vars(frame))
        assert np.array_equal(info["goal_flags"], flags[t])
        assert terminated == bool(flags[t][col])
        assert reward == (1.0 if flags[t][col] else 0.0)
        assert info["periods"] == 1 and info["elapsed"] == t + 1
        if terminated or truncated:
            break
    assert t + 1 == len(flags)
    if behavior == "approach_ball":
        assert terminated  # pushing the ball means touching it
    else:
        assert terminated or (truncated and t + 1 == world.episode_steps)


def test_hold_until_change_is_the_learners_hold():
    """Each step with ``hold="until_change"`` equals ``repro.pipeline.trial.hold`` with a
    ``BehaviorModule`` over the same variables and bins (an independent binning and loop)."""
    world = make_world("soccer")
    col = 3  # shoot
    idx = (0, 1, 3)
    var = [world.variables[i] for i in idx]
    module = BehaviorModule("shoot", idx, Quantizer([v.low for v in var],
                                                    [v.high for v in var],
                                                    [v.bins for v in var]), 4)
    placement = world.evaluation_placements("learner")[33]
    ep = world.new_episode(placement, "learner")
    x = world.state_vars(ep.frame())

    env = gym.make("repro/Soccer-v0", hold="until_change", max_hold=4)
    env.reset(options={"placement": placement})
    rng = np.random.default_rng(5)
    done, multi = 0, 0
    while done < world.episode_steps:
        a = int(rng.integers(4))
        s = module.project(x, False)
        assert env.unwrapped.binned_state(x) == s
        x, _, latched, periods = trial_hold(world, module, col, ep, a, s,
                                            world.episode_steps - done, 4)
        done += periods
        multi += periods > 1
        obs, reward, terminated, truncated, info = env.step(a)
        assert np.array_equal(obs, x)
        assert info["periods"] == periods and info["elapsed"] == done
        assert np.array_equal(info["goal_flags"], latched)
        assert terminated == bool(latched[col])
        if terminated or truncated:
            break
    assert multi > 0  # some steps really held the action over several periods
    assert terminated or done == world.episode_steps


def test_seeded_reset_draws_the_worlds_learning_placement_and_repeats_bit_for_bit():
    world = make_world("tabletop")
    env = gym.make("repro/Tabletop-v0")
    _, info = env.reset(seed=5)
    # Gymnasium seeds np_random as numpy's default_rng does; the world draws the start
    assert info["placement"] == world.random_placement(np.random.default_rng(5), "learner")

    def episode(seed):
        e = gym.make("repro/Tabletop-v0", behavior="blue_to_magenta")
        obs, _ = e.reset(seed=seed)
        out = [obs]
        rng = np.random.default_rng(0)
        for _ in range(20):
            obs, r, term, trunc, info = e.step(int(rng.integers(4)))
            out += [obs, info["frame"]["blue_box"], np.array([r, term, trunc])]
            if term or trunc:
                break
        return out

    a, b, c = episode(3), episode(3), episode(4)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], c[0])
    # an unseeded reset continues the same stream: the second start differs from the first
    _, i1 = env.reset(seed=9)
    _, i2 = env.reset()
    assert i1["placement"] != i2["placement"]


def test_observation_options():
    world = make_world("soccer")
    placement = world.evaluation_placements("learner")[200]
    frame = world.new_episode(placement, "learner").frame()
    x = world.state_vars(frame)
    opts = {"placement": 200}

    full = gym.make("repro/Soccer-v0", behavior="pass")
    obs, _ = full.reset(options=opts)
    assert full.observation_space.shape == (5,) and np.array_equal(obs, x)
    assert np.array_equal(full.observation_space.high, [7.2, 7.2, 7.2, np.pi, np.pi])

    own = gym.make("repro/Soccer-v0", behavior="pass", observation="behavior")
    obs, _ = own.reset(options=opts)
    # pass sees (d_b, d_r, theta_br): positions 0, 2 and 4 of the world's vector
    assert own.observation_space.shape == (3,) and np.array_equal(obs, x[[0, 2, 4]])

    raw = gym.make("repro/Soccer-v0", observation="positions")
    obs, _ = raw.reset(options=opts)
    assert raw.observation_space.shape == (6,)
    assert np.array_equal(obs, np.concatenate([frame["demonstrator"], frame["ball"],
                                               frame["teammate"]]))
    # field 6 x 4 with a 0.4 m goal box, walls 0.5 m thick
    assert np.allclose(raw.observation_space.low, [-0.5, -0.5] * 3)
    assert np.allclose(raw.observation_space.high, [6.9, 4.5] * 3)
    obs, *_ = raw.step(0)
    assert obs in raw.observation_space


def test_truncated_at_the_worlds_episode_length_and_world_params():
    env = gym.make("repro/Soccer-v0", behavior="shoot", world_params={"episode_steps": 3})
    env.reset(options={"placement": 0})
    flags = [env.step(1)[2:4] for _ in range(3)]  # to_teammate never scores
    assert flags == [(False, False), (False, False), (False, True)]
    with pytest.raises(ResetNeeded):
        env.unwrapped.step(1)
    # the hold never runs past the episode's periods either
    env = gym.make("repro/Soccer-v0", hold="until_change", max_hold=10,
                   world_params={"episode_steps": 3})
    env.reset(options={"placement": 0})
    total, trunc = 0, False
    while not trunc:
        _, _, _, trunc, info = env.step(1)
        total += info["periods"]
    assert total == 3 and info["elapsed"] == 3


def test_calls_out_of_order_and_bad_arguments():
    env = repro.envs.WorldEnv("soccer", "approach_ball")
    with pytest.raises(ResetNeeded):
        env.step(0)
    with pytest.raises(ResetNeeded):
        gym.make("repro/Soccer-v0").step(0)  # the OrderEnforcing wrapper agrees
    env.reset(options={"placement": 7})
    with pytest.raises(InvalidAction):
        env.step(4)
    while not env.step(2)[2]:  # pushing the ball: reaches it
        pass
    with pytest.raises(ResetNeeded):
        env.step(2)
    env.reset(seed=0)
    env.step(2)  # a reset makes stepping legal again
    with pytest.raises(ValueError, match="behavior"):
        repro.envs.WorldEnv("soccer", "juggle")
    with pytest.raises(ValueError, match="observation"):
        repro.envs.WorldEnv("soccer", "shoot", observation="pixels")
    with pytest.raises(ValueError, match="placement"):
        env.reset(options={"placement": 504})


def test_render_is_the_worlds_drawing():
    env = gym.make("repro/Tabletop-v0", render_mode="rgb_array")
    env.reset(seed=2)
    env.step(0)
    img = env.render()
    assert img.shape == (336, 480, 3) and img.dtype == np.uint8
    world = env.unwrapped.world
    frame = env.unwrapped._frame
    ref = render.rgb_array(world, frame, actor="learner", title="red_to_magenta  t = 0.2 s")
    assert np.array_equal(img, ref)
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 5  # a picture, not a blank


def test_placement_object_accepted():
    env = gym.make("repro/Tabletop-v0")
    p = Placement(((0.6, 0.13), (0.9, 0.6), (0.3, 0.35)))
    obs, info = env.reset(options={"placement": p})
    assert info["placement"] == p
    assert np.array_equal(info["frame"]["palm"], [0.6, 0.13])
