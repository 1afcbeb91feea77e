"""Train PPO on an ftgym env and measure it against the optimum: the command line.

    python train.py --env ftgym/SlidingMass-v0 [--timesteps N] [--seed S] [--out DIR] [--resume] ...
    python train.py --help

The library behind it is :mod:`baselines.training` (installed as ``ftgym-train`` too).
"""

from baselines.training import cli

if __name__ == "__main__":
    raise SystemExit(cli())
