import os

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")


def unsaturated_nodes(res):
    """Nodes whose segment has no actuator on a bound throughout."""
    return [i for i in range(len(res.t)) if not res.saturation[i].any()]


@pytest.fixture
def unsat():
    return unsaturated_nodes
