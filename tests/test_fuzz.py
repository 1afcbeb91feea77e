"""Fuzzing the public constructors and the loaders (hypothesis): whatever value a user
passes, the answer is the documented one (a working object, a result, or a ``ValueError``
naming the value), never a traceback from inside numpy, numba, Pinocchio or torch, a silent
NaN, or a hang.  In the slow tier (``pytest -m slow``); ``make test`` runs it."""

import json
import math
import os
import re
import shutil

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

pytestmark = pytest.mark.slow
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                             HealthCheck.function_scoped_fixture])

# anything a user might pass where a number, a pair or a name is expected
scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**20, 10**20), st.integers(-5, 5),
    st.floats(allow_nan=True, allow_infinity=True), st.floats(-1e3, 1e3), st.sampled_from([1e-300, 1e300, -0.0]),
    st.sampled_from([10**400, -10**400, 2**63]),  # integers past float range, and past int64
    st.text(max_size=4), st.binary(max_size=3),
)
anything = st.one_of(scalars, st.lists(scalars, max_size=3), st.tuples(scalars, scalars),
                     st.tuples(st.tuples(scalars, scalars), st.tuples(scalars, scalars)),
                     st.dictionaries(st.text(max_size=3), scalars, max_size=2))


def settled(fn):
    """Run ``fn``: a ValueError is an answer, anything else but a value is a bug."""
    try:
        return fn()
    except ValueError as exc:
        assert str(exc), "a ValueError must say what is wrong"
        return None


# ------------------------------------------------------------------ the solver
@SETTINGS
@given(field=st.sampled_from(["mass", "force_limits", "distance", "mu", "damping", "stiffness", "g"]), value=anything)
def test_sliding_mass_takes_any_value(field, value):
    from ftsolver import SlidingMass, solve

    m = settled(lambda: SlidingMass(**{field: value}))
    if m is None:
        return
    res = settled(lambda: solve(m, segments=24))
    if res is not None and res.success:
        assert math.isfinite(res.t_f) and res.t_f > 0
        assert np.all(np.isfinite(res.forces))


@SETTINGS
@given(field=st.sampled_from(["m1", "m2", "l1", "l2", "torque_limits", "g"]), value=anything)
def test_two_link_arm_takes_any_value(field, value):
    from ftsolver import TwoLinkArm, solve

    arm = settled(lambda: TwoLinkArm(**{field: value}))
    if arm is None:
        return
    path = settled(lambda: arm.line((0.9 * (arm.l1 + arm.l2), 0.0), (0.3 * (arm.l1 + arm.l2), 0.0), segments=24))
    if path is not None:
        res = settled(lambda: solve(arm, path))  # e.g. a mass so small that M is singular: refused
        assert res is None or not res.success or (math.isfinite(res.t_f) and res.t_f > 0)


@SETTINGS
@given(start=anything, end=anything, elbow=anything, segments=anything)
def test_arm_lines_take_any_value(start, end, elbow, segments):
    from ftsolver import TwoLinkArm

    settled(lambda: TwoLinkArm().line(start, end, elbow, segments))


@SETTINGS
@given(key=st.sampled_from(["segments", "start_speed", "end_speed", "collocation", "stencil", "halve_bulges",
                            "velocity_limits", "acceleration_limits", "tool_speed"]),
       value=anything)
def test_solve_takes_any_argument(key, value):
    from ftsolver import SlidingMass, solve

    res = settled(lambda: solve(SlidingMass(), **{key: value}))
    if res is not None:
        assert isinstance(res.success, bool)
        assert not res.success or math.isfinite(res.t_f)


@SETTINGS
@given(points=anything, tol=anything)
def test_verify_takes_any_argument(points, tol):
    from ftsolver import SlidingMass, solve

    res = solve(SlidingMass(), segments=20)
    v = settled(lambda: res.verify(points, tol))
    if v is not None:
        assert isinstance(v.passed, bool) and math.isfinite(v.max_violation)


@SETTINGS
@given(nodes=st.lists(st.one_of(st.floats(-20, 20), st.floats(allow_nan=True, allow_infinity=True)),
                      min_size=0, max_size=12), rest=st.lists(st.integers(-3, 14), max_size=2))
def test_mass_paths_of_any_nodes(nodes, rest):
    from ftsolver import SlidingMass, solve
    from ftsolver.systems import Path

    path = settled(lambda: Path(np.array(nodes, float), rest=tuple(rest)))
    if path is not None:
        res = settled(lambda: solve(SlidingMass(), path))
        assert res is None or not res.success or math.isfinite(res.t_f)


# ------------------------------------------------------------------ the envs
ENV_KWARGS = {
    "ftgym/SlidingMass-v0": ["mass", "force_limits", "distance", "mu", "damping", "stiffness", "g", "dt", "randomize",
                             "task_distribution", "observe_params", "pos_tol", "vel_tol", "max_time", "physics",
                             "goal_scale", "render_mode"],
    "ftgym/TwoLinkLine-v0": ["start", "end", "elbow", "torque_limits", "m1", "m2", "l1", "l2", "g", "control", "dt",
                             "substeps", "line_tol", "pos_tol", "vel_tol", "randomize", "task_distribution",
                             "observe_params", "max_time", "physics", "goal_scale", "render_mode", "observe_line",
                             "observe_bounds", "exploring_starts"],
    "ftgym/Brachistochrone-v0": ["b", "g", "mu", "drag_linear", "drag_quadratic", "dt", "pos_tol", "randomize",
                                 "task_distribution", "observe_params", "max_time", "goal_scale", "render_mode"],
}


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_envs_take_any_constructor_argument(data):
    import gymnasium as gym

    import envs  # noqa: F401

    from gymnasium.envs.registration import load_env_creator

    env_id = data.draw(st.sampled_from(sorted(ENV_KWARGS)))
    key = data.draw(st.sampled_from(ENV_KWARGS[env_id]))
    value = data.draw(anything)
    if key == "render_mode" and value == "human":
        return  # opens a window
    # the env class itself: gym.make's own handling of render_mode is Gymnasium's, not ours
    env = settled(lambda: load_env_creator(gym.spec(env_id).entry_point)(**{key: value}))
    if env is None:
        return
    obs, _ = env.reset(seed=0)
    assert np.all(np.isfinite(obs))
    for _ in range(3):
        try:
            obs, r, term, trunc, info = env.step(env.action_space.sample())
        except ValueError as exc:  # dynamics no step of dt can integrate: said, never a NaN observation
            assert "became NaN or inf" in str(exc)
            break
        assert np.all(np.isfinite(obs)) and math.isfinite(r)
        if term or trunc:
            break
    env.close()


@SETTINGS
@given(action=anything)
def test_env_steps_take_any_action(action):
    import gymnasium as gym

    import envs  # noqa: F401

    env = gym.make("ftgym/TwoLinkLine-v0").unwrapped  # no wrappers: the env's own checks
    env.reset(seed=0)
    out = settled(lambda: env.step(action))
    if out is not None:
        assert np.all(np.isfinite(out[0]))


# ------------------------------------------------------------------ the loaders
SHIPPED = os.path.join(ROOT, "baselines", "trained", "ftgym__SlidingMass-v0")


def _paths(meta, prefix=()):
    """Every (path, value) in a JSON object, for mutation."""
    if isinstance(meta, dict):
        for k, v in meta.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(meta, list):
        for i, v in enumerate(meta):
            yield from _paths(v, prefix + (i,))
    yield prefix, meta


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                    HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_agent_json_with_any_field_changed_loads_or_is_refused(tmp_path_factory, data):
    pytest.importorskip("safetensors")
    from baselines.policies import TrainedPolicy

    folder = tmp_path_factory.mktemp("agent")
    shutil.copytree(SHIPPED, folder, dirs_exist_ok=True)
    meta = json.loads(open(os.path.join(SHIPPED, "agent.json")).read())
    paths = [p for p, _ in _paths(meta) if p]
    where = data.draw(st.sampled_from(paths))
    value = data.draw(st.one_of(anything, st.integers(-10**12, 10**12), st.just(10**9)))
    target = meta
    for k in where[:-1]:
        target = target[k]
    try:
        target[where[-1]] = json.loads(json.dumps(value))  # JSON's own values only
    except (TypeError, ValueError):
        return
    (folder / "agent.json").write_text(json.dumps(meta))
    pol = settled(lambda: TrainedPolicy.load(str(folder)))
    if pol is not None:
        import gymnasium as gym

        import envs  # noqa: F401

        env = gym.make("ftgym/SlidingMass-v0")
        obs, _ = env.reset(seed=0)
        a = settled(lambda: pol.predict(obs)[0])
        assert a is None or np.all(np.isfinite(a))


@SETTINGS
@given(blob=st.binary(max_size=300), which=st.sampled_from(["agent.json", "policy.safetensors", "env_kwargs.json"]))
def test_agent_files_of_random_bytes_are_refused(tmp_path_factory, blob, which):
    pytest.importorskip("safetensors")
    from baselines.policies import TrainedPolicy

    folder = tmp_path_factory.mktemp("agent")
    shutil.copytree(SHIPPED, folder, dirs_exist_ok=True)
    (folder / which).write_bytes(blob)
    settled(lambda: TrainedPolicy.load(str(folder)))


@SETTINGS
@given(key=st.sampled_from(["n_epochs", "n_steps", "batch_size", "buffer_size", "n_envs", "gamma", "learning_rate",
                            "action_levels", "action_repeat", "action_gain", "curriculum", "policy_kwargs",
                            "normalize", "shaping", "explore_anneal", "lr_anneal", "stall_end", "noise_type"]),
       value=anything)
def test_hyperparameters_take_any_value(key, value):
    pytest.importorskip("stable_baselines3")
    from baselines.training import split_hyperparams

    settled(lambda: split_hyperparams({key: value}, "ppo"))


@pytest.mark.parametrize("stages", [(0, 10 ** 400), [math.inf], [math.nan], [True, 1]])
def test_a_curriculum_of_non_finite_scales_is_refused(stages):
    """A scale past float's range (``float(10**400)`` overflows), inf, nan or a boolean: a
    ``ValueError`` that names the setting."""
    pytest.importorskip("stable_baselines3")
    from baselines.training import split_hyperparams

    with pytest.raises(ValueError, match="curriculum="):
        split_hyperparams({"curriculum": stages}, "ppo")


@SETTINGS
@given(doc=st.dictionaries(st.sampled_from(["name", "env", "algo", "seeds", "timesteps", "hp", "samples",
                                            "evaluation", "cpus_per_trial", "env_kwargs", "init"]),
                           anything, max_size=6))
def test_sweep_files_of_any_content_load_or_are_refused(tmp_path_factory, doc):
    yaml = pytest.importorskip("yaml")
    from baselines.sweep import load_spec

    path = tmp_path_factory.mktemp("sweep") / "s.yaml"
    try:
        path.write_text(yaml.safe_dump(doc))
    except yaml.YAMLError:
        return
    settled(lambda: load_spec(str(path)))


URDF_ATTR = re.compile(r'(value|ixx|iyy|izz|ixy|effort|xyz|rpy)="[^"]*"')


@SETTINGS
@given(data=st.data())
def test_urdf_attributes_of_any_text_load_or_are_refused(tmp_path_factory, data):
    pytest.importorskip("pinocchio")
    from ftsolver import from_urdf, solve
    from ftsolver.articulated import URDF_PATH

    src = open(URDF_PATH).read()
    spots = list(URDF_ATTR.finditer(src))
    m = data.draw(st.sampled_from(spots))
    text = data.draw(st.one_of(st.text(alphabet="0123456789.-+eE naif&;<>\"' ", max_size=8),
                               st.sampled_from(["nan", "inf", "-inf", "1e400", "-1", "0", "", "1 2", "&x;"])))
    mutated = src[:m.start()] + f'{m.group(1)}="{text}"' + src[m.end():]
    path = tmp_path_factory.mktemp("urdf") / "robot.urdf"
    path.write_text(mutated)
    robot = settled(lambda: from_urdf(str(path)))
    if robot is not None:
        assert all(math.isfinite(i.mass) and i.mass >= 0 for i in robot.model.inertias)
        assert np.all(np.isfinite(robot.limits))
        res = settled(lambda: solve(robot, robot_path(robot)))
        assert res is None or not res.success or math.isfinite(res.t_f)


def robot_path(robot):
    from ftsolver.systems import Path

    return Path(np.linspace([0.0] * robot.n_dof, [0.5] * robot.n_dof, 13))


@SETTINGS
@given(key=st.sampled_from(["start", "end", "g", "segments", "mu", "drag_linear", "drag_quadratic", "grid",
                            "substeps", "tol", "maxiter"]), value=anything)
def test_brachistochrone_takes_any_argument(key, value):
    from ftsolver.brachistochrone import solve_brachistochrone

    kw = {"segments": 20, **{key: value}}
    res = settled(lambda: solve_brachistochrone(**kw))
    if res is not None and res.success:
        assert math.isfinite(res.t_f) and res.t_f > 0


@SETTINGS
@given(field=st.sampled_from(["d1", "l2", "l3", "m1", "m2", "m3", "torque_limits", "g"]), value=anything)
def test_articulated_arm_takes_any_value(field, value):
    from ftsolver import ArticulatedArm, solve

    arm = settled(lambda: ArticulatedArm(**{field: value}))
    if arm is None:
        return
    path = settled(lambda: arm.default_path(24))
    if path is not None:
        res = settled(lambda: solve(arm, path))
        assert res is None or not res.success or math.isfinite(res.t_f)


@SETTINGS
@given(limits=anything)
def test_urdf_force_limits_of_any_value(limits):
    pytest.importorskip("pinocchio")
    from ftsolver import from_urdf

    settled(lambda: from_urdf(force_limits=limits))


@SETTINGS
@given(n=anything, mode=st.sampled_from(["vector_entry_point", "sync"]))
def test_vector_envs_take_any_count(n, mode):
    import gymnasium as gym

    import envs  # noqa: F401

    if mode == "sync" and isinstance(n, int) and not isinstance(n, bool) and n > 8:
        return  # Gymnasium's own vector env: n copies, not ours to cap
    venv = settled(lambda: gym.make_vec("ftgym/SlidingMass-v0", num_envs=n, vectorization_mode=mode)
                   if mode == "vector_entry_point" else None)
    if venv is not None:
        obs, _ = venv.reset(seed=0)
        assert np.all(np.isfinite(obs))
        venv.close()


@SETTINGS
@given(key=st.sampled_from(["velocity_limits", "acceleration_limits", "tool_speed"]), value=anything)
def test_a_urdf_robots_limits_take_any_value(key, value):
    """A URDF robot's velocity, acceleration and tool-speed limits of any value: a certified
    motion whose every kind of bound holds, or a ValueError."""
    pytest.importorskip("pinocchio")
    from ftsolver import from_urdf, solve
    from ftsolver.systems import Path

    robot = from_urdf()
    if key == "tool_speed" and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = ("tip", value)
    res = settled(lambda: solve(robot, Path(np.linspace([0.0, 1.0, -1.0], [0.5, 1.2, -0.8], 25)), **{key: value}))
    if res is not None and res.success:
        assert res.verification.passed and max(res.verification.margins.values()) <= 1e-6


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(key=st.sampled_from(["start", "end", "control", "dt", "substeps", "tube", "pos_tol", "vel_tol",
                            "task_distribution", "max_time", "goal_scale", "physics", "payload", "tool",
                            "force_limits", "observe_params", "waypoints"]), value=anything)
def test_the_robot_env_takes_any_constructor_argument(key, value):
    pytest.importorskip("pinocchio")
    from envs.robot_path import RobotPathEnv

    env = settled(lambda: RobotPathEnv(**{key: value}))
    if env is None:
        return
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    obs, r, term, trunc, info = env.step(env.action_space.sample())
    assert np.isfinite(r) and env.observation_space.contains(obs)


coordinate = st.one_of(st.floats(-4.0, 4.0), st.sampled_from([0.0, 1e-300, 1e300, float("nan"), float("inf")]))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(points=st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=0, max_size=5),
       control=st.sampled_from(["torque", "path"]))
def test_the_robot_env_takes_any_waypoints(points, control):
    """Any list of configurations as a spline path: an env that steps (its optimum found), or a
    ``ValueError`` naming what is wrong; never a traceback from inside scipy or the kernels."""
    pytest.importorskip("pinocchio")
    from envs.robot_path import RobotPathEnv

    env = settled(lambda: RobotPathEnv(waypoints=np.array(points, dtype=float).reshape(-1, 3) if points else points,
                                       control=control))
    if env is None:
        return
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs) and np.isfinite(env.optimal().t_f)
    obs, r, term, trunc, info = env.step(env.action_space.sample())
    assert np.isfinite(r) and env.observation_space.contains(obs)
