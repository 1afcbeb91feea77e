# Two commands do all the set-up on a fresh machine:
#   make demo   - the main job: solve the chapter's examples (figures in results/demo), play
#                 every env with the oracle, then a short PPO training on the default env
#                 (SlidingMass-v0, 500k steps, ~2 min on 2 cores) that ends with the table
#   make test   - the test-suite
# Both create .venv at the repo root and install into it, idempotently: the install
# step reruns only when pyproject.toml changes.  torch 2.13.0 (a CPU build) goes in
# first so that nothing pulls a multi-GB CUDA build.

PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-$(shell cksum pyproject.toml | cut -d' ' -f1)

.PHONY: demo test test-fast docs bench leaderboard install clean

install: $(STAMP)

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --disable-pip-version-check torch==2.13.0
	$(BIN)/python -m pip install -q --disable-pip-version-check -e '.[all]'
	rm -f $(VENV)/.installed-*
	touch $@

test: $(STAMP)
	$(BIN)/python -m pytest -q -n 2

# the tests without the slow tier (fuzzing, training runs, sweeps, installs)
test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 -m "not slow"

# the documentation site into site/ (the tests build it too, with --strict)
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

demo: $(STAMP)
	$(BIN)/python demo.py --out results/demo
	rm -rf runs/demo
	$(BIN)/python train.py --env ftgym/SlidingMass-v0 --timesteps 500000 --eval-freq 20000 \
	    --hp "curriculum=[10,3,1]" --out runs/demo --no-tensorboard

bench: $(STAMP)
	$(BIN)/python -m benchmarks solver_convergence
	$(BIN)/python -m benchmarks solver_speed
	$(BIN)/python -m benchmarks oracle_truth
	$(BIN)/python -m benchmarks phase_plane_truth
	$(BIN)/python -m benchmarks certificate_density
	$(BIN)/python -m benchmarks brachistochrone_cost
	$(BIN)/python -m benchmarks env_speed
	$(BIN)/python -m benchmarks train_profile
	$(BIN)/python -m benchmarks ppo_study
	$(BIN)/python -m benchmarks ppo_seeds --envs ftgym/TwoLinkLine-v0 ftgym/Brachistochrone-v0
	for e in SlidingMass TwoLinkLine Brachistochrone; do $(BIN)/python -m baselines.evaluate --env ftgym/$$e-v0; done
	for v in SlidingMass:mu0.3 TwoLinkLine:path; do \
	    $(BIN)/python -m baselines.evaluate --env ftgym/$${v%%:*}-v0 --variant $${v##*:}; done
	$(BIN)/python -m baselines.benchmark
	$(BIN)/python -m benchmarks oracle_unseen
	$(BIN)/python -m benchmarks oracle_noise
	$(BIN)/python -m benchmarks update_docs

# PPO, SAC and TD3 generalists, 5 seeds x 6 cells, on a local Ray (about 1.7 h on 2 cores)
leaderboard: $(STAMP)
	$(BIN)/python -m benchmarks leaderboard
	$(BIN)/python -m benchmarks update_docs

clean:
	rm -rf $(VENV) .pytest_cache
