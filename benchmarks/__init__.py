"""The benchmarks behind every number in ``results/``: each module writes its tables there
with the command that made them.  Run one from the repo root as

    .venv/bin/python -m benchmarks NAME [ARGS]

(``python -m benchmarks`` lists them, ``python -m benchmarks NAME --help`` gives a
benchmark's options).  They import ``ftsolver``, ``envs`` and ``baselines``; nothing imports
them except their tests."""
