"""soccer_v0 as a PettingZoo and torchrl citizen: conformance, determinism, bad input, events.

The PettingZoo conformance suite and torchrl's spec check are run as their authors ship them;
everything else states the documented behaviour with numbers.
"""

import inspect
import os
import pickle
import re
import subprocess
import sys

import numpy as np
import pettingzoo
import pytest
from pettingzoo.test import (
    api_test,
    max_cycles_test,
    parallel_api_test,
    parallel_seed_test,
    render_test,
    seed_test,
    state_test,
)

import msl_env
from demonstrators import make_policy
from msl_env import (
    AGENTS,
    RobotConfig,
    SensorConfig,
    SoccerConfig,
    observation_layout,
    soccer_v0,
    state_layout,
)
from msl_env.events import EVENT_NAMES
from msl_env.scenarios import SCENARIOS

# PettingZoo's suites pass reset options of their own ({"options": 1}), which the env warns
# about and ignores, and advise "<name>_<number>" agent names, which would hide the roles.
_UNKNOWN_OPTIONS = pytest.mark.filterwarnings("ignore:ignoring unknown reset options")
_AGENT_NAMES = pytest.mark.filterwarnings("ignore:We recommend agents to be named")
_FIELD = SoccerConfig().field
_WALL_X = _FIELD.half_length + _FIELD.margin  # 10 m
_WALL_Y = _FIELD.half_width + _FIELD.margin  # 7 m


# ------------------------------------------------------------------------- PettingZoo suites
@pytest.mark.parametrize("scenario", SCENARIOS)
@_UNKNOWN_OPTIONS
def test_parallel_api(scenario):
    parallel_api_test(soccer_v0.parallel_env(scenario=scenario), num_cycles=1000)


@pytest.mark.parametrize("scenario", ["pass", "free"])
@_UNKNOWN_OPTIONS
@_AGENT_NAMES
def test_aec_api(scenario):
    api_test(soccer_v0.env(scenario=scenario), num_cycles=1000)


def test_seeded_runs_repeat():
    parallel_seed_test(soccer_v0.parallel_env)
    seed_test(soccer_v0.env)


def test_max_cycles():
    max_cycles_test(soccer_v0)


def test_render_modes():
    render_test(soccer_v0.env)


def test_state():
    state_test(soccer_v0.env(), soccer_v0.parallel_env())


@pytest.mark.parametrize("kind", ["parallel", "aec"])
def test_registry_makes_the_env(kind):
    """`import msl_env` registers msl/Soccer-v0 for both APIs, keyword arguments pass through."""
    env = pettingzoo.make(kind, msl_env.ENV_ID, scenario="shoot", max_cycles=7)
    expected = pettingzoo.ParallelEnv if kind == "parallel" else pettingzoo.AECEnv
    assert isinstance(env, expected)
    assert env.unwrapped.scenario == "shoot"
    assert env.unwrapped.config.max_cycles == 7
    env.reset(seed=3)
    assert env.possible_agents == list(AGENTS)


# ------------------------------------------------------------------------------- determinism
def trajectory_digest(seed: int, steps: int) -> str:
    """SHA-256 of observations, rewards, flags, infos and states of `steps` steps of the pass
    scenario with noise on, from `seed` and a fixed action sequence (random, except that the
    passer chases and kicks the ball when it sees it, so that contacts and kicks happen).
    Ended episodes restart from the next seed.

    Run as source in a fresh interpreter too, so it imports only what it names here."""
    import hashlib

    import numpy as np

    from msl_env import soccer_v0

    env = soccer_v0.parallel_env(scenario="pass", max_cycles=150)
    actions = np.random.default_rng(seed).uniform(-1.0, 1.0, (steps, len(env.possible_agents), 4))
    digest = hashlib.sha256()
    observations, _ = env.reset(seed=seed)
    episodes = kicks = 0
    for t in range(steps):
        if not env.agents:
            episodes += 1
            observations, _ = env.reset(seed=seed + episodes)
        step = {}
        for i, agent in enumerate(env.agents):
            obs = observations[agent]
            if agent == "passer" and obs[2] > 0.5:  # ball.visible
                step[agent] = np.array([np.cos(obs[1]), np.sin(obs[1]), 2 * obs[1], 1.0])
            else:
                step[agent] = actions[t, i]
        observations, rewards, terminations, truncations, infos = env.step(step)
        for agent in sorted(observations):
            digest.update(observations[agent].tobytes())
            digest.update(np.float64(rewards[agent]).tobytes())
            digest.update(repr((terminations[agent], truncations[agent])).encode())
            digest.update(repr(sorted(infos[agent].items())).encode())
            kicks += infos[agent]["kicked"]
        digest.update(env.state().tobytes())
    return f"{digest.hexdigest()} episodes={episodes + 1} kicks={kicks}"


def test_trajectories_are_bit_identical_across_processes():
    """600 noisy steps (several episodes, with kicks) hash the same in this process and in a
    fresh interpreter with a different hash seed; another seed hashes differently."""
    here = trajectory_digest(11, 600)
    source = inspect.getsource(trajectory_digest)
    child = subprocess.run(
        [sys.executable, "-c", f"{source}\nprint(trajectory_digest(11, 600))"],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "PYTHONHASHSEED": "12345"},
    )
    assert child.stdout.strip() == here
    episodes, kicks = (int(part.split("=")[1]) for part in here.split()[1:])
    assert episodes >= 4 and kicks >= 10, here
    assert trajectory_digest(12, 600).split()[0] != here.split()[0]


def test_pickled_env_replays_identically():
    """EzPickle stores the constructor arguments: the copy is a fresh env with the same
    configuration, and from the same seed it gives the same observations and states."""
    config = SoccerConfig(robot=RobotConfig(max_speed=2.0), max_cycles=50)
    original = soccer_v0.parallel_env(scenario="shoot", config=config)
    copy = pickle.loads(pickle.dumps(original))
    assert copy.config == original.config and copy.scenario == "shoot"
    rng = np.random.default_rng(0)
    for env in (original, copy):
        env.reset(seed=5)
    for _ in range(40):
        actions = {a: rng.uniform(-1, 1, 4) for a in original.agents}
        obs_a, rew_a, *_ = original.step(actions)
        obs_b, rew_b, *_ = copy.step(actions)
        assert rew_a == rew_b
        for agent in obs_a:
            assert obs_a[agent].tobytes() == obs_b[agent].tobytes()
        assert original.state().tobytes() == copy.state().tobytes()


# ------------------------------------------------------------------------------------ torchrl
@pytest.mark.filterwarnings("ignore:PettingZoo in TorchRL is tested using version")
def test_torchrl_wrapper_specs_and_rollout_across_resets():
    """The three robots share every space, so they form one torchrl group ("agents", stacked
    tensors a shared policy can use). No mask is needed: the agents of an episode start and end
    together (team reward, shared termination), which torchrl's parallel reset-on-any-done
    expects. The global state comes along as "state"."""
    from torchrl.envs import PettingZooWrapper
    from torchrl.envs.utils import MarlGroupMapType, check_env_specs

    env = PettingZooWrapper(
        soccer_v0.parallel_env(scenario="pass", max_cycles=100),
        group_map=MarlGroupMapType.ALL_IN_ONE_GROUP,
        use_mask=False,
        return_state=True,
        seed=0,
    )
    assert env.group_map == {"agents": list(AGENTS)}
    check_env_specs(env, seed=0)
    rollout = env.rollout(500, break_when_any_done=False)
    assert rollout.batch_size == (500,)
    done = rollout["next", "done"].squeeze(-1)
    # max_cycles=100 caps every episode, so 500 steps hold at least 5 episode ends
    assert int(done.sum()) >= 5
    starts = np.flatnonzero(done.numpy()[:-1]) + 1
    # after every end the next step starts from a freshly sampled episode, not the old one
    for t in starts:
        assert not np.array_equal(rollout["state"][t].numpy(), rollout["next", "state"][t - 1])
        assert not bool(rollout["done"][t])
    observations = rollout["next", "agents", "observation"]
    assert observations.shape == (500, 3, observation_layout("passer").size)
    assert bool(observations.isfinite().all())


# --------------------------------------------------------------------------------------- fuzz
def test_random_fuzz_keeps_everything_finite_bounded_and_inside_the_walls():
    """20,000 steps over 200+ seeded episodes of all three scenarios, actions random in
    [-1.5, 1.5] (so clipping is exercised) or ball-chasing with random kicks (so kicks, full-
    speed contacts and pinned balls happen).

    Every observation is finite and in its space, the state is in the state space, and every
    body centre is inside the walls up to one sub-step of travel: a fast body overlaps what it
    hits by up to speed x 5 ms before the solver pushes it out (10.5 m/s ball: 5.25 cm; the
    worst measured was 3.2 cm). Speeds stay physical: ball <= 13 m/s (8 m/s kick plus twice the
    top robot speed), robots <= 5 m/s (a shove cannot exceed the closing speed)."""
    layout = state_layout()
    columns = {
        a: [layout.index(f"{a}.{k}") for k in ("x", "y", "vx", "vy", "present")] for a in AGENTS
    }
    ball = [layout.index(f"ball.{k}") for k in ("x", "y", "vx", "vy")]
    ball_r, robot_r = SoccerConfig().ball.radius, SoccerConfig().robot.radius
    slack = 10.5 * SoccerConfig().dt / SoccerConfig().substeps  # 5.25 cm
    steps = kicks = episodes = 0
    seed = 0
    while steps < 20_000:
        scenario = ("pass", "shoot", "free")[seed % 3]
        env = soccer_v0.parallel_env(scenario=scenario, max_cycles=100)
        observations, _ = env.reset(seed=seed)
        space = env.observation_space("passer")
        rng = np.random.default_rng(seed)
        chasing = rng.uniform(size=len(AGENTS)) < 0.5
        episodes += 1
        while env.agents:
            actions = {}
            for i, agent in enumerate(env.agents):
                obs = observations[agent]
                if chasing[i] and obs[2] > 0.5:
                    kick = rng.uniform(-1, 1)
                    actions[agent] = np.array([np.cos(obs[1]), np.sin(obs[1]), 3 * obs[1], kick])
                else:
                    actions[agent] = rng.uniform(-1.5, 1.5, 4)
            observations, _, _, _, infos = env.step(actions)
            steps += 1
            kicks += sum(info["kicked"] for info in infos.values())
            for agent, obs in observations.items():
                assert np.all(np.isfinite(obs)) and space.contains(obs), (seed, agent, obs)
            state = env.state()
            assert np.all(np.isfinite(state)) and env.state_space.contains(state), (seed, state)
            s = state.astype(float)
            for agent in AGENTS:
                x, y, vx, vy, present = s[columns[agent]]
                if present:
                    assert abs(x) <= _WALL_X - robot_r + slack, (seed, agent, x)
                    assert abs(y) <= _WALL_Y - robot_r + slack, (seed, agent, y)
                    assert np.hypot(vx, vy) <= 5.0, (seed, agent, vx, vy)
            bx, by, bvx, bvy = s[ball]
            assert abs(bx) <= _WALL_X - ball_r + slack and abs(by) <= _WALL_Y - ball_r + slack
            assert np.hypot(bvx, bvy) <= 13.0, (seed, bvx, bvy)
        seed += 1
    assert episodes >= 200
    assert kicks >= 100  # the fuzz did exercise the kicker (about 200 in this sequence)


# ---------------------------------------------------------------------------------- bad input
@pytest.fixture
def live_env(make_env):
    env = make_env(scenario="pass", noise=True)
    env.reset(seed=1)
    return env


@pytest.mark.parametrize(
    ("agent", "bad", "words"),
    [
        ("receiver", np.zeros(3), "shape (4,)"),
        ("receiver", np.zeros((1, 4)), "shape (4,)"),
        ("observer", [0.0, np.nan, 0.0, 0.0], "non-finite"),
        ("passer", [0.0, 0.0, np.inf, 0.0], "non-finite"),
        ("passer", ["fast", 0, 0, 0], "not numeric"),
    ],
)
def test_malformed_action_names_the_agent(live_env, still, agent, bad, words):
    actions = {**still(live_env), agent: bad}
    with pytest.raises(ValueError, match=f"'{agent}'.*{re.escape(words)}"):
        live_env.step(actions)


def test_missing_and_unknown_agents_are_named(live_env, still):
    missing = still(live_env)
    del missing["observer"]
    with pytest.raises(ValueError, match="missing action for agent 'observer'"):
        live_env.step(missing)
    with pytest.raises(ValueError, match="'goalkeeper', which is unknown"):
        live_env.step({**still(live_env), "goalkeeper": np.zeros(4)})
    with pytest.raises(ValueError, match="dict agent -> action"):
        live_env.step([np.zeros(4)] * 3)


def test_action_for_an_absent_agent_is_refused(make_env, still):
    env = make_env(scenario="pass")
    observations, infos = env.reset(seed=2, options={"absent": ["receiver"]})
    assert env.agents == ["passer", "observer"] and set(observations) == set(infos)
    with pytest.raises(ValueError, match="'receiver', which is not in this episode"):
        env.step({**still(env), "receiver": np.zeros(4)})
    observations, rewards, *_ = env.step(still(env))
    assert set(observations) == set(rewards) == {"passer", "observer"}


def test_out_of_range_actions_are_clipped(make_env):
    """[3, -2, 1.5, 7] acts exactly like [1, -1, 1, 1] (norm sqrt(2) then scales back to 1)."""
    wild = make_env(scenario="pass", noise=True)
    tame = make_env(scenario="pass", noise=True)
    wild.reset(seed=4)
    tame.reset(seed=4)
    rng = np.random.default_rng(4)
    for _ in range(30):
        actions = {a: rng.uniform(-3, 3, 4) for a in wild.agents}
        obs_w, rew_w, *_ = wild.step(actions)
        obs_t, rew_t, *_ = tame.step({a: np.clip(v, -1, 1) for a, v in actions.items()})
        assert rew_w == rew_t
        assert all(obs_w[a].tobytes() == obs_t[a].tobytes() for a in obs_w)
        assert wild.state().tobytes() == tame.state().tobytes()


def test_stepping_an_ended_episode_raises(make_env, still):
    env = make_env(max_cycles=3)
    with pytest.raises(RuntimeError, match="reset"):
        env.step({})
    env.reset(seed=0)
    for _ in range(3):
        _, _, terminations, truncations, _ = env.step(still(env))
    assert all(truncations.values()) and not any(terminations.values())
    assert env.agents == []
    with pytest.raises(RuntimeError, match="episode has ended"):
        env.step({a: np.zeros(4) for a in AGENTS})


@pytest.mark.parametrize(
    ("options", "words"),
    [
        ({"scenario": "penalty"}, "'penalty'"),
        ({"poses": {"passer": (12.0, 0.0, 0.0)}}, r"\(12.0, 0.0\) is outside the walls"),
        ({"poses": {"observer": (0.0, -6.9, 0.0)}}, r"\(0.0, -6.9\) is outside the walls"),
        ({"poses": {"receiver": (0.0, np.nan, 0.0)}}, "'receiver' must be 3 finite.*nan"),
        ({"poses": {"receiver": (1.0, 2.0)}}, r"'receiver' must be 3 finite.*\(1.0, 2.0\)"),
        ({"poses": {"goalie": (0.0, 0.0, 0.0)}}, "'goalie'"),
        ({"ball": (0.0, 0.0, np.inf, 0.0)}, "options\\['ball'\\].*inf"),
        ({"ball": (-9.95, 0.0)}, r"\(-9.95, 0.0\) is outside the walls"),
        ({"absent": ["coach"]}, "'coach'"),
    ],
)
def test_bad_reset_options_name_the_value(make_env, options, words):
    with pytest.raises(ValueError, match=words):
        make_env().reset(seed=0, options=options)


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda: RobotConfig(mass=-30.0), "RobotConfig.mass.*-30.0"),
        (lambda: RobotConfig(max_speed=float("nan")), "RobotConfig.max_speed.*nan"),
        (lambda: SensorConfig(distance_noise=-0.01), "SensorConfig.distance_noise.*-0.01"),
        (lambda: SoccerConfig(substeps=0), "substeps.*0"),
        (lambda: SoccerConfig(max_cycles=2.5), "max_cycles.*2.5"),
        (lambda: SoccerConfig.from_dict({"gravity": 9.81}), "gravity"),
        (lambda: soccer_v0.parallel_env(config={"control_hz": 0.0}), "control_hz.*0.0"),
        (lambda: soccer_v0.parallel_env(scenario="corner"), "'corner'"),
        (lambda: soccer_v0.parallel_env(render_mode="ascii"), "'ascii'"),
    ],
)
def test_bad_configuration_names_the_value(make, words):
    with pytest.raises(ValueError, match=words):
        make()


# ------------------------------------------------------------------------ events and rewards
def test_event_keys_are_the_same_at_reset_and_every_step(make_env):
    env = make_env(scenario="pass", noise=True, max_cycles=60)
    _, infos = env.reset(seed=8)
    assert all(set(info) == set(EVENT_NAMES) for info in infos.values())
    assert not any(v for info in infos.values() for v in info.values())
    assert env.events == dict.fromkeys(EVENT_NAMES, False)
    rng = np.random.default_rng(8)
    steps = 0
    while env.agents:
        _, _, _, _, infos = env.step({a: rng.uniform(-1, 1, 4) for a in env.agents})
        steps += 1
        assert all(set(info) == set(EVENT_NAMES) for info in infos.values())
        assert all(isinstance(v, bool) for info in infos.values() for v in info.values())
    assert steps >= 1


@pytest.mark.parametrize("seed", range(5))
def test_scripted_pass_succeeds_and_rewards_everyone(make_env, seed):
    """The scripted passer, receiver and watching observer of `demonstrators` complete the
    pass in each of 5 seeded episodes: the last step reports success and +1 for all three."""
    env = make_env(scenario="pass", noise=True, max_cycles=400)
    cast = {"passer": "pass", "receiver": "receive", "observer": "watch"}
    policies = {agent: make_policy(name, agent) for agent, name in cast.items()}
    observations, _ = env.reset(seed=seed)
    for policy in policies.values():
        policy.reset(seed)
    kicked = False
    while env.agents:
        actions = {a: policies[a].act(observations[a]) for a in env.agents}
        observations, rewards, terminations, truncations, infos = env.step(actions)
        kicked |= infos["passer"]["kicked"]
    assert kicked
    assert all(info["success"] and info["ball_received"] for info in infos.values())
    assert rewards == dict.fromkeys(AGENTS, 1.0)
    assert all(terminations.values()) and not any(truncations.values())


_CLEAR = {"passer": (4.0, 4.0, 0.0), "receiver": (4.0, -4.0, 0.0), "observer": (0.0, 0.0, 0.0)}


@pytest.mark.parametrize(
    ("scenario", "ball", "event", "reward", "ends"),
    [
        ("shoot", (7.5, 0.3, 6.0, 0.0), "goal", 1.0, True),  # the shoot result
        ("pass", (7.5, 0.3, 6.0, 0.0), "goal", 0.0, True),  # not the pass result: ends, no reward
        ("free", (7.5, 0.3, 6.0, 0.0), "goal", 0.0, False),  # free play never ends
        ("shoot", (-7.5, -0.3, -6.0, 0.0), "own_goal", 0.0, True),
        ("shoot", (3.0, 5.0, 0.0, 4.0), "ball_out", 0.0, True),
    ],
)
def test_ball_into_a_goal_or_out(make_env, still, scenario, ball, event, reward, ends):
    """A ball placed 1.5 m before a goal line at 6 m/s crosses it wholly (centre 0.11 m past)
    after 0.28 s, inside the 0.5 s allowed here; one rolling over the touch line likewise."""
    env = make_env(scenario=scenario)
    env.reset(seed=0, options={"poses": _CLEAR, "ball": ball})
    for _ in range(10):
        _, rewards, terminations, _, infos = env.step(still(env))
        if infos["observer"][event]:
            break
    assert infos["observer"][event]
    assert infos["observer"]["success"] == (reward == 1.0)
    assert rewards == dict.fromkeys(AGENTS, reward)
    assert all(terminations.values()) == ends and (env.agents == []) == ends
