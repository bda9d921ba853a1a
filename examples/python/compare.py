# %% [markdown]
# # A Python planner against `rrt`
#
# Runs as a script (`python examples/python/compare.py` from the repository root) or cell by
# cell in Jupyter (VS Code and JupyterLab read the `# %%` markers). Needs
# `pip install ./crates/umbra-py matplotlib`.
#
# `Lookahead` is a planner written here, in Python: every interval it draws candidate control
# sequences for the team, flies each through the flight model (13) with `problem.fly`, and keeps
# the one that stays closest to every node's listening range while keeping the mean distance
# D_i of (12). Umbra flies it through the same mission loop and evaluator as its own planners,
# so its E (the share of steps meeting (10)) and D (the mean disguise (7)) compare with `rrt`'s
# on equal terms: same scenario, same seeds, paired runs.

# %%
from __future__ import annotations

import tomllib
from pathlib import Path

import matplotlib
import numpy as np

import umbra

if __name__ == "__main__" and not hasattr(__builtins__, "__IPYTHON__"):
    matplotlib.use("Agg")  # as a script: write the figure to a file
import matplotlib.pyplot as plt


class Lookahead:
    """Random search over the interval's control sequences, scored by distance to the nodes."""

    name = "py-lookahead"

    def __init__(self, candidates: int = 48, listen_m: float = 550.0) -> None:
        self.candidates = candidates
        self.listen_m = listen_m

    def plan(self, problem: umbra.Problem) -> np.ndarray:
        doc = tomllib.loads(problem.scenario.to_toml())
        nodes = np.array([n["position_m"] + [0.0] * (3 - len(n["position_m"])) for n in doc["node"]])
        d_min = np.array([u["mean_distance_min_m"] for u in doc["uav"]])
        rng = np.random.default_rng(problem.seed)
        n, slots = len(problem.start), problem.slots
        best, best_score = None, -np.inf
        for _ in range(self.candidates):
            c = np.zeros((slots, n, 2), dtype=np.int64)
            c[:, :, 0] = rng.integers(-1, 2, size=(slots, n))  # turn choices; level flight
            states = problem.fly(c)  # (L, N, 4) by (13)
            d = np.linalg.norm(states[:, :, None, :3] - nodes[None, None], axis=-1)  # (L, N, M)
            # Each node heard by its nearest UAV at every slot, every UAV far enough on average.
            too_far = np.clip(d.min(axis=1) - self.listen_m, 0, None).sum()
            too_near = np.clip(d_min[:, None] - d.mean(axis=0), 0, None).sum()
            score = -too_far - 10 * too_near
            if score > best_score:
                best, best_score = c, score
        return best


# %% Compare with rrt on Case 5: 20 paired runs (run r of both planners uses seed 1 + r).
root = Path.cwd()
scenario = umbra.Scenario.load(root / "scenarios" / "paper" / "case5.toml")
# On this machine's cores. For a pool, pass executor=ProcessPoolExecutor() (with Lookahead in
# an importable module, where worker processes can unpickle it), or a Dask or Ray executor.
runs = umbra.compare(scenario, [Lookahead(), "rrt"], runs=20, as_frame=False)

for name in ("py-lookahead", "rrt"):
    mine = runs["planner"] == name
    e, d = runs["eavesdropping_ratio"][mine], runs["mean_disguise"][mine]
    print(f"{name:>13}: E = {e.mean():.3f} ± {e.std(ddof=1):.3f}, D = {d.mean():.3f} ± {d.std(ddof=1):.3f}")

# %% E and D per run, paired by seed.
fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
for ax, key, label in [
    (axes[0], "eavesdropping_ratio", "E: share of steps meeting (10)"),
    (axes[1], "mean_disguise", "D: mean disguise (7)"),
]:
    for k, name in enumerate(("py-lookahead", "rrt")):
        v = runs[key][runs["planner"] == name]
        x = k + np.linspace(-0.15, 0.15, len(v))
        ax.scatter(x, v, s=14, alpha=0.7)
        ax.errorbar(k + 0.3, v.mean(), yerr=1.96 * v.std(ddof=1) / np.sqrt(len(v)), fmt="o", color="k", capsize=4)
    ax.set_xticks([0, 1], ["py-lookahead", "rrt"])
    ax.set_ylabel(label)
    ax.grid(alpha=0.3)
fig.suptitle("Case 5, 20 runs per planner (mean and 95% CI in black)")
out = root / "out" / "python-compare.png"
out.parent.mkdir(exist_ok=True)
fig.savefig(out, dpi=120)
print(f"wrote {out}")
