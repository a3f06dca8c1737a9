#!/usr/bin/env python3
"""Renders a texfrac-exported Mitsuba 3 scene with its `aov` integrator (scalar_rgb, CPU).

Usage: mitsuba-aov.py SCENE.xml OUT.exr
Writes the AOVs (depth, shading normal, geometric normal, position, uv) as an OpenEXR
file. All comparison logic lives in Rust; this only drives Mitsuba.
"""
import sys

import mitsuba as mi

mi.set_variant("scalar_rgb")
scene = mi.load_file(sys.argv[1])
img = mi.render(scene)
mi.Bitmap(img, channel_names=[
    "depth", "sn.x", "sn.y", "sn.z", "gn.x", "gn.y", "gn.z", "p.x", "p.y", "p.z", "uv.u", "uv.v",
]).write(sys.argv[2])
