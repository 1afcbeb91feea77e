"""rejax's PPO, SAC and TD3 as the JAX backend trains them (:mod:`baselines.jax_training`):
the network of SB3's layout (PPO: separate actor and critic widths, ``log_std_init``, SB3's
orthogonal initialization; TD3: the width of ``net_arch``), VecNormalize's clipping of
normalized observations, the time limit treated as SB3 treats it, and SB3's uniform replay
sampling.  Imported only when the JAX backend trains (it needs the ``jax`` extra)."""

from __future__ import annotations

from functools import partial

import distrax
import jax
import jax.numpy as jnp
import numpy as np
import rejax
from flax import linen as nn
from flax.linen.initializers import constant, orthogonal
from rejax.algos.algorithm import register_init
from rejax.algos.mixins import RMSState
from rejax.algos.ppo import Trajectory
from rejax.buffers import Minibatch, ReplayBuffer
from rejax.networks import DeterministicPolicy, QNetwork

from baselines.jax_training import CLIP_OBS, NORM_EPS


class OrthoMLP(nn.Module):  # SB3's initialization: orthogonal, gain sqrt 2, zero biases
    hidden_layer_sizes: tuple
    activation: object

    @nn.compact
    def __call__(self, x):
        x = x.reshape((x.shape[0], -1))
        for size in self.hidden_layer_sizes:
            x = self.activation(nn.Dense(size, kernel_init=orthogonal(np.sqrt(2.0)))(x))
        return x


class OrthoVNetwork(OrthoMLP):  # the value head's gain 1, as SB3's
    @nn.compact
    def __call__(self, obs):
        x = super().__call__(obs)  # the hidden layers first: Dense_0, Dense_1, ..., the head last
        return nn.Dense(1, kernel_init=orthogonal(1.0))(x).squeeze(1)


class GaussianPolicy(nn.Module):
    action_dim: int
    action_range: tuple
    hidden_layer_sizes: tuple
    activation: object
    log_std_init: float = 0.0

    def setup(self):
        self.features = OrthoMLP(self.hidden_layer_sizes, self.activation)
        self.action_mean = nn.Dense(self.action_dim, kernel_init=orthogonal(0.01))  # SB3's gain 0.01
        self.action_log_std = self.param("action_log_std", constant(self.log_std_init, jnp.float32),
                                         (self.action_dim,))

    def _action_dist(self, obs):
        return distrax.MultivariateNormalDiag(loc=self.action_mean(self.features(obs)),
                                              scale_diag=jnp.exp(self.action_log_std))

    def __call__(self, obs, rng):
        d = self._action_dist(obs)
        a = d.sample(seed=rng)
        return a, d.log_prob(a), d.entropy()

    def act(self, obs, rng):
        return jnp.clip(self.action_mean(self.features(obs)), self.action_range[0], self.action_range[1])

    def log_prob_entropy(self, obs, action):
        d = self._action_dist(obs)
        return d.log_prob(action), d.entropy()

    def action_log_prob(self, obs, rng):
        d = self._action_dist(obs)
        a = d.sample(seed=rng)
        return a, d.log_prob(a)


def clip_norm(self, rms_state, x):
    z = (x - rms_state.mean) / jnp.sqrt(rms_state.var + NORM_EPS)
    return jnp.clip(z, -CLIP_OBS, CLIP_OBS).astype(jnp.float32)


@register_init
def rms_init(self, rng):  # the statistics in float64, as VecNormalize's
    shape = self.env.observation_space(self.env_params).shape
    return {"obs_rms_state": RMSState(mean=jnp.zeros(shape, jnp.float64), var=jnp.ones(shape, jnp.float64),
                                      count=jnp.asarray(1e-4, jnp.float64))}


class PPO(rejax.PPO):
    normalize_obs = clip_norm
    initialize_obs_rms_state = rms_init

    def collect_trajectories(self, ts):
        """rejax's rollout, with SB3's treatment of the time limit: a truncated step's
        reward gets ``gamma V(s_T)`` of the observation it ended in (rejax ends it as
        a termination; the critic runs on those only on steps where some env was
        truncated).  The scan carries the env's part of the state alone, the networks
        are its constants (rejax's carries the whole training state, optimizers
        included: half the rollout's time on one core went to moving it)."""
        actor_p, critic_p = ts.actor_ts.params, ts.critic_ts.params
        space = self.env.action_space(self.env_params)
        norm = self.normalize_observations

        def env_step(carry, unused):
            rng, env_state, last_obs, rms = carry
            rng, new_rng = jax.random.split(rng)
            rng_steps, rng_action = jax.random.split(new_rng, 2)
            rng_steps = jax.random.split(rng_steps, self.num_envs)
            unclipped, log_prob = self.actor.apply(actor_p, last_obs, rng_action, method="action_log_prob")
            value = self.critic.apply(critic_p, last_obs)
            action = jnp.clip(unclipped, space.low, space.high)
            next_obs, env_state, reward, done, info = self.vmap_step(rng_steps, env_state, action,
                                                                     self.env_params)
            if norm:
                rms, next_obs = self.update_and_normalize_obs(rms, next_obs)
                term_obs = self.normalize_obs(rms, info["terminal_obs"])
            else:
                term_obs = info["terminal_obs"]
            trunc = info["truncated"]
            boot = jax.lax.cond(jnp.any(trunc), lambda: self.critic.apply(critic_p, term_obs),
                                lambda: jnp.zeros_like(value))
            reward = reward + jnp.where(trunc, self.gamma * boot, 0.0).astype(reward.dtype)
            return (rng, env_state, next_obs, rms), Trajectory(last_obs, unclipped, log_prob, reward, value,
                                                               done)

        rms0 = ts.obs_rms_state if norm else None
        (rng, env_state, last_obs, rms), traj = jax.lax.scan(
            env_step, (ts.rng, ts.env_state, ts.last_obs, rms0), None, self.num_steps)
        ts = ts.replace(rng=rng, env_state=env_state, last_obs=last_obs, last_done=traj.done[-1],
                        global_step=ts.global_step + self.num_steps * self.num_envs)
        if norm:
            ts = ts.replace(obs_rms_state=rms)
        return ts, traj

    def train_iteration(self, ts):
        """rejax's iteration (rollout, GAE, epochs of shuffled minibatches; the same
        random numbers, so the same numbers), with the update loops carrying the two
        networks' training states alone: rejax's carry the whole training state, env
        and rollout included, through every minibatch."""
        from rejax.algos.ppo import AdvantageMinibatch

        ts, traj = self.collect_trajectories(ts)
        last_val = self.critic.apply(ts.critic_ts.params, ts.last_obs)
        last_val = jnp.where(ts.last_done, 0, last_val)
        advantages, targets = self.calculate_gae(traj, last_val)
        batch = AdvantageMinibatch(traj, advantages, targets)

        def minibatch(nets, mb):
            t = self.update(ts.replace(actor_ts=nets[0], critic_ts=nets[1]), mb)
            return (t.actor_ts, t.critic_ts), None

        def epoch(carry, unused):
            rng, nets = carry
            rng, mb_rng = jax.random.split(rng)
            nets, _ = jax.lax.scan(minibatch, nets, self.shuffle_and_split(batch, mb_rng))
            return (rng, nets), None

        (rng, (actor_ts, critic_ts)), _ = jax.lax.scan(epoch, (ts.rng, (ts.actor_ts, ts.critic_ts)), None,
                                                        self.num_epochs)
        return ts.replace(rng=rng, actor_ts=actor_ts, critic_ts=critic_ts)

    @classmethod
    def create_agent(cls, config, env, env_params):
        kw = config.pop("agent_kwargs")
        act = getattr(nn, kw["activation"])
        space = env.action_space(env_params)
        actor = GaussianPolicy(int(np.prod(space.shape)), (space.low, space.high), tuple(kw["pi"]), act,
                               kw["log_std_init"])
        return {"actor": actor, "critic": OrthoVNetwork(tuple(kw["vf"]), act)}


class UniformReplay(ReplayBuffer):
    """rejax's buffer sampling as SB3 samples: uniform indices with replacement (rejax draws
    without replacement through ``random.choice`` over the whole buffer, a sort of
    ``buffer_size`` entries per gradient step)."""

    @partial(jax.jit, static_argnames=("num",))
    def sample(self, num, rng):
        idx = jax.random.randint(rng, (num,), 0, jnp.maximum(self.num_entries, 1))
        return jax.tree.map(lambda arr: arr[idx], self.data)


@register_init
def replay_init(self, rng):
    buf = ReplayBuffer.empty(self.buffer_size, self.obs_space, self.action_space)
    return {"replay_buffer": UniformReplay(size=buf.size, data=buf.data, index=buf.index, full=buf.full)}


def step_and_store(self, ts, actions, rng_steps):
    """The vector step of an off-policy collection and what the replay buffer keeps of it,
    as SB3's does at a time limit: the observation the step ended in (not the auto-reset's)
    and ``done`` only for a termination (a truncated step is bootstrapped)."""
    next_obs, env_state, rewards, dones, info = self.vmap_step(jax.random.split(rng_steps, self.num_envs),
                                                               ts.env_state, actions, self.env_params)
    if self.normalize_observations:
        ts = ts.replace(obs_rms_state=self.update_obs_rms(ts.obs_rms_state, next_obs))
    ended = jnp.where(dones[:, None], info["terminal_obs"], next_obs)
    batch = Minibatch(obs=ts.last_obs, action=actions, reward=rewards, next_obs=ended,
                      done=dones & ~info["truncated"])
    ts = ts.replace(last_obs=next_obs, env_state=env_state, global_step=ts.global_step + self.num_envs)
    return ts, batch


class SAC(rejax.SAC):
    normalize_obs = clip_norm
    initialize_obs_rms_state = rms_init
    initialize_replay_buffer = replay_init

    def collect_transitions(self, ts):
        """rejax's, with the time limit bootstrapped (:func:`step_and_store`)."""
        rng, rng_action = jax.random.split(ts.rng)
        ts = ts.replace(rng=rng)
        obs = self.normalize_obs(ts.obs_rms_state, ts.last_obs) if self.normalize_observations else ts.last_obs
        actions = self.actor.apply(ts.actor_ts.params, obs, rng_action, method="act")
        rng, rng_steps = jax.random.split(ts.rng)
        return step_and_store(self, ts.replace(rng=rng), actions, rng_steps)


class TD3(rejax.TD3):
    normalize_obs = clip_norm
    initialize_obs_rms_state = rms_init
    initialize_replay_buffer = replay_init

    def collect_transitions(self, ts, uniform=False):
        """rejax's, with the exploration noise drawn in the actions' float32 (its default
        dtype is float64 under x64, which its ``cond`` against uniform actions refuses) and
        the time limit bootstrapped (:func:`step_and_store`)."""

        rng, rng_action = jax.random.split(ts.rng)
        ts = ts.replace(rng=rng)

        def sample_uniform(rng):
            return jax.vmap(self.env.action_space(self.env_params).sample)(jax.random.split(rng, self.num_envs))

        def sample_policy(rng):
            obs = self.normalize_obs(ts.obs_rms_state, ts.last_obs) if self.normalize_observations else ts.last_obs
            a = self.actor.apply(ts.actor_ts.params, obs)
            noise = self.exploration_noise * jax.random.normal(rng, a.shape, a.dtype)
            return jnp.clip(a + noise, self.action_space.low, self.action_space.high).astype(jnp.float32)

        actions = jax.lax.cond(uniform, sample_uniform, sample_policy, rng_action)
        rng, rng_steps = jax.random.split(ts.rng)
        return step_and_store(self, ts.replace(rng=rng), actions, rng_steps)

    @classmethod
    def create_agent(cls, config, env, env_params):
        kw = config.pop("agent_kwargs")
        act = getattr(nn, kw["activation"])
        space = env.action_space(env_params)
        actor = DeterministicPolicy(int(np.prod(space.shape)), (space.low, space.high), tuple(kw["pi"]), act)
        return {"actor": actor, "critic": QNetwork(tuple(kw["pi"]), act)}


CLASSES = {"ppo": PPO, "sac": SAC, "td3": TD3}
