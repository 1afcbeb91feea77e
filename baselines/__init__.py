"""Baselines behind one interface (SB3's ``predict``): the oracle, analytic laws, PPO."""

from .oracle import OraclePolicy, SwitchingCurvePolicy

__all__ = ["OraclePolicy", "SwitchingCurvePolicy"]
