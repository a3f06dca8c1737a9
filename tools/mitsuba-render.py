#!/usr/bin/env python3
"""Renders a texfrac-exported Mitsuba 3 scene (scalar_rgb variant, CPU) to OpenEXR.

Usage: mitsuba-render.py SCENE.xml OUT.exr

An `aov` scene (12 channels) is written with the channel names texfrac reads: depth,
sn.* (shading normal), gn.* (geometric normal), p.* (position), uv.*; a colour render
(3 channels) as R, G, B. All comparison logic lives in Rust (crates/crossval); this only
drives Mitsuba.
"""
import sys

import mitsuba as mi

mi.set_variant("scalar_rgb")
scene = mi.load_file(sys.argv[1])
img = mi.render(scene)
channels = img.shape[2] if len(img.shape) == 3 else 1
if channels == 12:
    names = ["depth", "sn.x", "sn.y", "sn.z", "gn.x", "gn.y", "gn.z",
             "p.x", "p.y", "p.z", "uv.u", "uv.v"]
elif channels == 3:
    names = ["R", "G", "B"]
else:
    sys.exit(f"unexpected {channels}-channel image from {sys.argv[1]}")
mi.Bitmap(img, channel_names=names).write(sys.argv[2])
