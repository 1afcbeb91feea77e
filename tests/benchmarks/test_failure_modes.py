"""benchmarks/failure_modes.py's classes on episodes made up here: at rest, moving, failed."""

import os
from types import SimpleNamespace

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _episode(states, time, max_time=5.0, dt=0.01, pos=-2e-4, vel=0.0):
    return {"trace": {"state": [np.asarray(s, float) for s in states]}, "time": time, "max_time": max_time,
            "dt": dt, "position_error": pos, "velocity_error": vel}


def test_classes_and_errors_in_tolerance_units():
    from benchmarks.failure_modes import classify

    u = SimpleNamespace(pos_tol=1e-4, vel_tol=1e-2)
    still = [[1.0, 0.5]] * 5 + [[2.0, 0.0]] * 21
    kind, err = classify(_episode(still, 5.0), u, 20)
    assert kind == "at rest" and err["position"] == 2.0 and err["velocity"] == 0.0  # |signed error| / tol
    # one step of motion inside the last 20: moving (a creep of 1e-9 m in a 2 m state counts)
    creep = still[:-1] + [[2.0 + 1e-9, 1e-7]]
    assert classify(_episode(creep, 5.0), u, 20)[0] == "moving"
    assert classify(_episode(still, 1.3), u, 20)[0] == "failed"  # ended before the time limit
    assert classify(_episode(still[:10], 5.0), u, 20)[0] == "moving"  # too short to tell: not at rest
    # no velocity tolerance (the bead): no velocity error in its units
    assert classify(_episode(still, 5.0), SimpleNamespace(pos_tol=1e-3), 20)[1]["velocity"] is None
