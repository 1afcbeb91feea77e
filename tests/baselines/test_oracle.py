"""The closed-loop oracle's controllers: each system's arrival within two steps of the
optimum, clean and under action noise (its reserves, noise estimates and landings)."""

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

import gymnasium as gym
import numpy as np
import pytest

import envs  # noqa: F401  (registers the ids)


@pytest.mark.parametrize("preset,seeds", [("chapter", range(16)),
                                           ("workspace", (*range(8), 30060, 50149, 70096, 70017, 70124, 110184, 110239))])
def test_replanning_arm_oracle_arrives_within_two_steps_of_the_optimum(preset, seeds):
    """Torque control: the terminal phase commits to an arrival step (one later where the
    continuous stop falls just before a boundary), and takes the shortest horizon that lands in
    the goal set.  Seeds 13 and 15 of the chapter preset were 2.3 and 2.8 steps late before.
    Workspace seed 30060 (found on 150 unseen instances) was 2.6 steps late: from 3 steps out
    no deadbeat landed within the limits; one step earlier one does, which the terminal phase
    now looks for (taken where it lands before what the next step would reach).  Workspace
    seeds 50149 and 70096 (found on 350 unseen instances) were 5.4 and 2.3 steps late: on the
    final braking arc the state lies on the boundary of the stoppable set, which re-planning
    (conservative by its discretization) calls "too fast", and the oracle played the last plan
    by its clock through the whole arc (on 155 of 188 steps) and drifted ahead; there it now
    brakes as hard as the line allows from the state itself.  Workspace seeds 70017, 70124,
    110184 and 110239 (found on 500 more) were 2.1, 3.6, 2.1 and 2.5 steps late: the step's
    averaged torques ended a little above the plan's phase curve (over a switch onto a braking
    arc, 1.4e-3 of the speed), every later plan called the state too fast to stop and the arm
    overshot the end; each step is now braked just enough to end on or below the curve."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode

    env = gym.make("ftgym/TwoLinkLine-v0", task_distribution=preset)
    pol = OraclePolicy(env)
    for seed in seeds:
        ep = run_episode(env, pol, seed=seed)
        assert ep["is_success"] and ep["time"] <= ep["t_opt"] + 2 * ep["dt"], (seed, ep)


def test_clean_path_control_sees_no_noise_and_arrives_within_two_steps():
    """Path control's noise estimate recovers each step's action from the observed path speed.
    Where a step's end crosses the edge of the admissible set, the speed is not monotone in the
    action: a root anywhere in [-1, 1] read a draw of 1.3 on clean workspace seed 1020, the
    estimate then aimed 8 % below the optimum's curve and arrived 3.8 steps late (1041: 2.9)."""
    from baselines import OraclePolicy

    env = gym.make("ftgym/TwoLinkLine-v0", control="path", task_distribution="workspace")
    for seed in (1020, 1041, 3, 7):
        obs, _ = env.reset(seed=seed)
        pol, done = OraclePolicy(env), False
        while not done:
            a, _ = pol.predict(obs)
            obs, _, term, trunc, info = env.step(a)
            done = term or trunc
            assert pol.controller._noise_sd() == 0.0, (seed, env.unwrapped.time, max(map(abs, pol.controller._noise_draws)))
        t_opt = env.unwrapped.optimal().t_f
        assert info["is_success"] and env.unwrapped.time <= t_opt + 2 * env.unwrapped.dt, (seed, env.unwrapped.time, t_opt)


def test_path_control_oracle_stops_short_of_an_end_that_is_not_extended():
    """Where the line cannot be extended past its end (the rim of the workspace), a step past
    s = 1 fails the episode although the goal set reaches beyond it; the optimum's braking
    stops exactly at s = 1, so a held step stopped just past it.  Chapter seeds 90171 and 90190
    (found by benchmarks/oracle_unseen.py) failed 0.16 mm past the end; the oracle now brakes
    onto a curve that stops half the goal tolerance short of the end and lands in the near
    half of the goal set."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode

    env = gym.make("ftgym/TwoLinkLine-v0", task_distribution="chapter", control="path")
    for seed in (90171, 90190):
        ep = run_episode(env, OraclePolicy(env), seed=seed)
        assert env.unwrapped.path_range[1] == 1.0, seed  # the end is not extended there
        assert ep["is_success"] and ep["time"] <= ep["t_opt"] + 2 * ep["dt"], (seed, ep)


@pytest.mark.parametrize("preset", ["chapter", "workspace"])
def test_mass_oracle_arrives_within_two_steps_of_the_optimum(preset):
    """The mass's terminal phase first aims one step into the goal box (workspace seed 64
    stopped 1.05 tolerances past the goal, stuck in static friction, and took 2 more steps).
    It begins where two steps of full braking stop the mass, played through the env's model:
    a bound from the brake and friction alone, without the spring and the damping, began it
    two steps late on a stiff spring (workspace seed 50080, found on 150 unseen instances:
    2.2 steps late; from the step it now begins at, a two-step deadbeat lands)."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode

    env = gym.make("ftgym/SlidingMass-v0", task_distribution=preset)
    pol = OraclePolicy(env)
    for seed in [64, 50080, *range(24)]:
        ep = run_episode(env, pol, seed=seed)
        assert ep["is_success"] and ep["time"] <= ep["t_opt"] + 2 * ep["dt"], (seed, ep)


@pytest.mark.parametrize("replan", [True, False])
def test_oracle_reaches_the_goal_on_workspace_arms(replan):
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode

    env = gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace")
    for seed in range(4):
        ep = run_episode(env, OraclePolicy(env, replan=replan), seed=seed)
        assert ep["is_success"] and ep["time"] <= ep["t_opt"] + 6 * ep["dt"], ep


def test_the_oracle_with_a_torque_reserve_survives_action_noise():
    """OraclePolicy(margin=0.05) plans within limits pulled in by 5 % and spends the reserve on
    feedback to the line.  Clean, it is slower by about what the reserve costs (sqrt(1/0.9));
    under 5 % Gaussian action noise it arrives on most seeded episodes of the default line,
    where the exact oracle leaves the line on every one."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from envs.wrappers import ActionNoise

    env = gym.make("ftgym/TwoLinkLine-v0")
    clean = run_episode(env, OraclePolicy(env, margin=0.05), seed=0)
    assert clean["is_success"] and 1.0 < clean["ratio"] < 1.08
    wins = {}
    for m in (0.0, 0.05):
        ok = []
        for seed in range(3100, 3108):
            noisy = ActionNoise(gym.make("ftgym/TwoLinkLine-v0"), 0.05)
            ok.append(run_episode(noisy, OraclePolicy(noisy, margin=m), seed=seed)["is_success"])
        wins[m] = sum(ok)
    assert wins[0.05] >= 5 and wins[0.05] > wins[0.0]
    with pytest.raises(ValueError, match="margin=0.6"):
        OraclePolicy(env, margin=0.6)
    with pytest.raises(ValueError, match="replan='yes': True"):
        OraclePolicy(env, replan="yes")
    with pytest.raises(ValueError, match="ftgym's envs only"):
        OraclePolicy(gym.make("Pendulum-v1"))


def test_the_torque_oracle_tracks_the_phase_curve_under_noise():
    """Under 5 % action noise the default torque-mode oracle, once it has seen the noise, plays
    path control's phase-plane feedback through computed torque (with a PD across the line) and
    lands by the step most likely to arrive.  The chapter episodes failed with the plan's clock
    (it fell behind and overshot the end by more than line_tol; workspace seed 35 took 5.0 x
    t_opt); the workspace ones failed when the tracking aimed at the reserve plan's curve itself,
    without staying below it by 0.4 x the noise.  Clean, nothing changes (the same episode as
    margin=0).

    The tracking is judged by the approach (the tip first within 2 pos_tol of the end), not by
    the arrival: once there, each step lands with the probability the noise leaves (on seed 35
    about 0.06 per step, results/noise_floor.md), a lottery whose outcome no policy controls
    (seed 35 arrives at 1.37 or 5.44 x t_opt for sigma 0.05 (1 + 1e-6) or 0.05)."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from envs.wrappers import ActionNoise

    approach = {}
    for preset, seed in [("chapter", 5), ("chapter", 8), ("chapter", 16), ("workspace", 0), ("workspace", 2),
                         ("workspace", 9), ("workspace", 35)]:
        noisy = ActionNoise(gym.make("ftgym/TwoLinkLine-v0", task_distribution=preset), 0.05)
        obs, _ = noisy.reset(seed=seed)
        u, pol, done, t_near = noisy.unwrapped, OraclePolicy(noisy), False, None
        while not done:
            a, _ = pol.predict(obs)
            obs, _, term, trunc, info = noisy.step(a)
            done = term or trunc
            if t_near is None and np.hypot(*(u.arm.forward_kinematics(u.state[:2]) - u.end)) <= 2 * u.pos_tol:
                t_near = u.time
        assert info["is_success"], (preset, seed, info)
        approach[preset, seed] = t_near / u.optimal().t_f
    assert max(approach.values()) < 1.15 and np.mean(list(approach.values())) < 1.10, approach
    env = gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace")
    auto, exact = (run_episode(env, OraclePolicy(env, margin=m), seed=2) for m in ("auto", 0.0))
    assert auto["is_success"] and auto["time"] == exact["time"]


def test_path_control_under_noise_stays_below_the_edge_of_what_brakes():
    """Path control under 5 % noise aims no higher than a fraction of the exact optimum's
    curve (1 - 0.4 x the noise): workspace seed 2005 was pushed above it on a braking arc and
    left the admissible set (a failure) with the reserve curve alone."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from envs.wrappers import ActionNoise

    noisy = ActionNoise(gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace", control="path"), 0.05)
    assert run_episode(noisy, OraclePolicy(noisy), seed=2005)["is_success"]
    # clean: "auto" and 0 play the exact optimum; a fixed reserve plans with the limits pulled in
    env = gym.make("ftgym/TwoLinkLine-v0", control="path")
    auto, exact, fixed = (run_episode(env, OraclePolicy(env, margin=m), seed=0) for m in ("auto", 0.0, 0.05))
    assert auto["time"] == exact["time"] and fixed["is_success"] and fixed["time"] > exact["time"] + 2 * env.unwrapped.dt


@pytest.mark.parametrize("preset", ["chapter", "workspace"])
def test_path_controls_noisy_braking_curve_is_the_optimums_arc_pulled_in(preset):
    """The braking curve into the end that path control under noise keeps below
    (``_ArmController._noisy_braking``): without a reserve it is the solver's own final braking
    arc (the backward integration of the lowest admissible acceleration from rest at the end,
    on the env's table, against the solver's 400-segment optimum: in sd^2 within 2e-3 of the
    top speed's square); with one it lies below."""
    from baselines import OraclePolicy
    from baselines.oracle import _PhaseCurve

    for seed in np.random.default_rng({"chapter": 51, "workspace": 52}[preset]).integers(0, 10**6, 3):
        env = gym.make("ftgym/TwoLinkLine-v0", task_distribution=preset, control="path")
        env.reset(seed=int(seed))
        u, pol = env.unwrapped, OraclePolicy(env)
        ref = u.optimal()
        opt = _PhaseCurve(ref.s, ref.sd)
        shift = 0.5 * u.pos_tol / float(np.hypot(*(u.end - u.start))) if u.path_range[1] <= 1.0 else 0.0
        exact, pulled = pol.controller._noisy_braking(u, 0.0), pol.controller._noisy_braking(u, 0.1)
        ss = np.linspace(0.9, 0.999, 60)
        assert all(np.isfinite(exact(s)) for s in ss)
        err = max(abs(exact(s) ** 2 - opt(min(s + shift, 1.0)) ** 2) for s in ss) / float(ref.sd.max()) ** 2
        assert err < 2e-3, (seed, err)
        assert all(pulled(s) < exact(s) for s in ss)


def test_path_control_under_noise_brakes_with_a_reserve():
    """Under 5 % noise path control keeps below the final braking curve with the braking
    pulled in by half the noise (a full brake loses 0.4 of the noise to clipping on average):
    workspace seeds 2055 and 2075, whose braking authority is a fifth of the admissible
    interval, ran past the end of the line (failed) on the exact optimum's braking arc."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from envs.wrappers import ActionNoise

    for seed in (2055, 2075):
        noisy = ActionNoise(gym.make("ftgym/TwoLinkLine-v0", task_distribution="workspace", control="path"), 0.05)
        assert run_episode(noisy, OraclePolicy(noisy), seed=seed)["is_success"], seed


def test_the_mass_oracle_adapts_to_action_noise_it_sees():
    """The default OraclePolicy (margin="auto") recovers each step's applied action from the
    observed velocity: clean it sees no noise and plays the exact optimum (the same episode as
    margin=0); under 5 % noise its estimate is near the truth (0.1 in action units, a bit less:
    clipped draws are left out), it keeps a braking reserve, and it loses much less than the
    fixed exact oracle, whose full braking cannot absorb the noise's clipping and overshoots."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from envs.wrappers import ActionNoise

    env = gym.make("ftgym/SlidingMass-v0", task_distribution="chapter")
    for seed in (2000, 2001):
        auto, exact = (run_episode(env, OraclePolicy(env, margin=m), seed=seed) for m in ("auto", 0.0))
        assert auto["is_success"] and auto["time"] == exact["time"]
    loss = {}
    for m in ("auto", 0.0):
        ratios = []
        for seed in range(2000, 2006):
            clean = run_episode(env, OraclePolicy(env, margin=0.0), seed=seed)
            noisy = ActionNoise(gym.make("ftgym/SlidingMass-v0", task_distribution="chapter"), 0.05)
            pol = OraclePolicy(noisy, margin=m)
            ep = run_episode(noisy, pol, seed=seed)
            assert ep["is_success"], (m, seed)
            ratios.append(ep["time"] / clean["time"])
            if m == "auto":
                assert 0.07 < pol.controller._noise_estimate(noisy.unwrapped) < 0.12
                assert 0.03 < pol.controller._reserve < 0.075
        loss[m] = np.mean(ratios) - 1.0
    assert loss["auto"] < 0.10 and loss["auto"] < 0.6 * loss[0.0], loss


def test_the_mass_deadbeat_breaks_away_from_static_friction():
    """Stuck at rest a hair short of the goal (static friction holds it), the Gauss-Newton
    deadbeat started from zero force has a zero Jacobian and would push nothing for ever; the
    terminal phase starts it also from pushes that break away, and its plan lands in the goal set."""
    from baselines.oracle import _mass_deadbeat, _mirrored_mass_step

    env = gym.make("ftgym/SlidingMass-v0", mu=0.3)
    env.reset(seed=0)
    u = env.unwrapped
    goal, tol = abs(u.distance), (u.pos_tol, u.vel_tol)
    sim = _mirrored_mass_step(u, 1.0)
    y = np.array([goal - 1.5 * u.pos_tol, 0.0])
    assert np.array_equal(sim(y, 0.0), y)  # stuck
    a = _mass_deadbeat(sim, y, goal, tol)
    assert a > 0.0  # it pushes towards the goal
    # and the plan it starts arrives: replay the deadbeat's steps from the mirrored state
    yy, steps = sim(y, a), 1
    while not (abs(yy[0] - goal) <= tol[0] and abs(yy[1]) <= tol[1]) and steps < 8:
        yy, steps = sim(yy, _mass_deadbeat(sim, yy, goal, tol)), steps + 1
    assert abs(yy[0] - goal) <= tol[0] and abs(yy[1]) <= tol[1], (yy, steps)


def test_the_noise_estimate_learns_only_from_a_step_it_sent():
    """A second predict on the same state (no step between) must not count as a noise draw:
    the estimate reads the step after the action it sent, nothing else."""
    from baselines import OraclePolicy
    from envs.wrappers import ActionNoise

    env = ActionNoise(gym.make("ftgym/SlidingMass-v0", task_distribution="chapter"), 0.05)
    obs, _ = env.reset(seed=3)
    pol = OraclePolicy(env)
    for _ in range(12):
        a, _ = pol.predict(obs)
        obs, *_ = env.step(a)
    assert len(pol.controller._noise_draws) >= 5
    pol.predict(obs)  # reads the last step's draw (if it is one: not clipped, moving)
    m = len(pol.controller._noise_draws)
    for _ in range(3):
        pol.predict(obs)  # the same state again: nothing new to learn
    assert len(pol.controller._noise_draws) == m


def test_the_bead_oracle_lands_under_heading_noise():
    """The bead's goal is passing within pos_tol (5 mm) of B; a step passing B from d misses
    it when d |sin e| > pos_tol (e the heading error), and at 5 % noise (0.16 rad) from a
    whole step (~45 mm) that is a coin toss.  The auto oracle sees the noise (the direction the
    bead moved in is the applied heading) and zigzags off progress so that the last step
    starts close to B: on the same 40 instances it arrives more often than the exact oracle,
    clean it plays the same episodes, and it loses little time."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from envs.wrappers import ActionNoise

    env = gym.make("ftgym/Brachistochrone-v0", task_distribution="chapter")
    for seed in (2000, 2001):
        auto, exact = (run_episode(env, OraclePolicy(env, margin=m), seed=seed) for m in ("auto", 0.0))
        assert auto["is_success"] and auto["time"] == exact["time"]
    arrived, loss = {}, []
    for m in ("auto", 0.0):
        arrived[m] = 0
        for seed in range(2000, 2040):
            noisy = ActionNoise(gym.make("ftgym/Brachistochrone-v0", task_distribution="chapter"), 0.05)
            pol = OraclePolicy(noisy, margin=m)
            ep = run_episode(noisy, pol, seed=seed)
            arrived[m] += ep["is_success"]
            if m == "auto":
                assert 0.07 < pol.controller._noise_sd() < 0.13  # 0.1 in action units
                if ep["is_success"]:
                    loss.append(ep["time"] / run_episode(env, OraclePolicy(env), seed=seed)["time"] - 1.0)
    assert arrived["auto"] >= 39 and arrived["auto"] > arrived[0.0] + 1, arrived
    assert np.mean(loss) < 0.03, np.mean(loss)


def test_the_bead_zigzag_alternates_once_under_way():
    """The landing zigzag is re-chosen every step; chosen freely, two steps could deviate to
    the same side of the plan's heading, which steers off the line and loses next to no
    progress.  On chapter seed 2024 that happened for ten steps, the last step started 0.96 of
    a step from B, and it missed; each deviation now has the opposite sign of the one before."""
    from baselines import OraclePolicy
    from baselines.evaluate import run_episode
    from envs.wrappers import ActionNoise

    def spied(pol):  # the bead controller's landing, its deviations from the plan's heading recorded
        ctl, landing = pol.controller, pol.controller._bead_landing

        def spy(u, h_plan, sigma):
            h = landing(u, h_plan, sigma)
            pol.devs.append((u.time, h - h_plan))
            return h

        ctl._bead_landing = spy
        pol.devs = []
        return pol

    for seed in (2024, 2062, 2075, 2089):
        noisy = ActionNoise(gym.make("ftgym/Brachistochrone-v0", task_distribution="chapter"), 0.05)
        pol = spied(OraclePolicy(noisy))
        ep = run_episode(noisy, pol, seed=seed)
        assert ep["is_success"], seed
        zig = [(t, d) for t, d in pol.devs if abs(d) > 1e-12]
        assert len(zig) >= 2, (seed, pol.devs)
        for (t0, d0), (t1, d1) in zip(zig, zig[1:]):
            if abs(t1 - t0 - noisy.unwrapped.dt) < 1e-9:
                assert d0 * d1 < 0, (seed, t0, d0, d1)
