"""Baselines behind one interface (SB3's ``predict``): the oracle, analytic laws, PPO."""

from .oracle import OraclePolicy, SwitchingCurvePolicy
from .policies import TrainedPolicy, load_trained

__all__ = ["OraclePolicy", "SwitchingCurvePolicy", "TrainedPolicy", "load_trained"]
