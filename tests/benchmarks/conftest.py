import pytest


@pytest.fixture(autouse=True)
def _fewer_bootstrap_replications(monkeypatch):
    """The leaderboard's statistics on made-up runs with 200 bootstrap replications instead of
    the committed board's 2000: the tests compare the statistics with direct computations and
    with themselves, not with committed numbers."""
    from benchmarks import leaderboard

    monkeypatch.setattr(leaderboard, "REPS", 200)
