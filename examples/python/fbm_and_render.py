"""Notebook-style tour of texfrac from Python: exact fBm at three Hurst exponents, h
estimated back from each trace, a plot of the traces; then a scene rendered and shown
with its depth AOV.

    .venv/bin/python examples/python/fbm_and_render.py [OUT_DIR]

writes OUT_DIR/fbm.png and OUT_DIR/render.png (default target/examples-python) and prints
the estimates. tools/test runs it and fails when an estimate strays more than 0.05 from
the h asked for.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed: the figures go to PNG files
import matplotlib.pyplot as plt
import numpy as np

import texfrac

REPO = Path(__file__).resolve().parents[2]
out = Path(sys.argv[1]) if len(sys.argv) > 1 else REPO / "target" / "examples-python"
out.mkdir(parents=True, exist_ok=True)

# 1. fBm at three roughnesses, and h estimated back from each trace.
lags = list(range(1, 33))
fig, axes = plt.subplots(3, 1, figsize=(8, 6), sharex=True)
worst = 0.0
for ax, h in zip(axes, (0.2, 0.5, 0.8)):
    x = texfrac.fbm(h=h, levels=14, seed=7, method="exact")
    estimate = texfrac.hurst_fit(x, lags)
    worst = max(worst, abs(estimate - h))
    print(f"h = {h}: estimated {estimate:.3f} from {x.size} samples (variogram, lags 1-32)")
    t = np.linspace(0.0, 1.0, x.size)
    ax.plot(t, x, linewidth=0.5, color="tab:blue")
    ax.set_ylabel(f"h = {h}")
    ax.set_title(f"exact fBm, h = {h}: estimated {estimate:.3f}, graph dimension {2 - h:.1f}", fontsize=9)
axes[-1].set_xlabel("t")
fig.tight_layout()
fig.savefig(out / "fbm.png", dpi=100)
print(f"wrote {out / 'fbm.png'}")
if worst > 0.05:
    sys.exit(f"an estimate of h strayed {worst:.3f} from the h asked for")

# 2. A scene rendered from Python, with one of its AOVs.
color, aovs = texfrac.render(REPO / "tests" / "scenes" / "bumps.toml", width=256, height=256)
srgb = np.where(color <= 0.0031308, 12.92 * color, 1.055 * np.power(color, 1 / 2.4) - 0.055)
fig, (left, right) = plt.subplots(1, 2, figsize=(8, 4))
left.imshow(np.clip(srgb, 0.0, 1.0))
left.set_title("tests/scenes/bumps.toml", fontsize=9)
depth = np.where(aovs["id"] > 0, aovs["depth"], np.nan)
shown = right.imshow(depth, cmap="viridis")
right.set_title("depth AOV (eye to surface)", fontsize=9)
fig.colorbar(shown, ax=right, fraction=0.046)
for ax in (left, right):
    ax.axis("off")
fig.tight_layout()
fig.savefig(out / "render.png", dpi=100)
print(f"rendered {color.shape[1]} x {color.shape[0]}, objects {sorted(set(np.unique(aovs['id']).tolist()) - {0})}")
print(f"wrote {out / 'render.png'}")
