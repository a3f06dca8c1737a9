"""Compares two 8-bit RGB PNGs: fails when more than a fraction of pixels differ by more
than 8 codes in any channel. Usage: compare-images.py EXPECTED ACTUAL [FRACTION]."""

import sys

import numpy as np
from PIL import Image

expected, actual = (np.asarray(Image.open(p).convert("RGB"), dtype=np.int16) for p in sys.argv[1:3])
limit = float(sys.argv[3]) if len(sys.argv) > 3 else 0.001
if expected.shape != actual.shape:
    sys.exit(f"compare-images: {sys.argv[2]} is {actual.shape}, {sys.argv[1]} is {expected.shape}")
over = float((np.abs(expected - actual).max(axis=2) > 8).mean())
print(f"compare-images: {over:.4%} of pixels over 8 codes from {sys.argv[1]} (limit {limit:.2%})")
sys.exit(1 if over > limit else 0)
