#!/usr/bin/env python3
"""Renders texfrac-exported Mitsuba 3 scenes (scalar_rgb variant, CPU) to OpenEXR.

Usage: mitsuba-render.py SCENE.xml OUT.exr [SCENE.xml OUT.exr ...]

texfrac embeds this script in its binary and writes it beside the report it runs for,
so that verification works from any folder. Several scenes in one run share one start
of Mitsuba. An `aov` scene (12 channels) is written with the channel names texfrac
reads: depth, sn.* (shading normal), gn.* (geometric normal), p.* (position), uv.*; a
colour render (3 channels) as R, G, B. All comparison logic lives in Rust
(crates/crossval); this only drives Mitsuba.
"""
import sys

import mitsuba as mi

AOV_NAMES = ["depth", "sn.x", "sn.y", "sn.z", "gn.x", "gn.y", "gn.z",
             "p.x", "p.y", "p.z", "uv.u", "uv.v"]

args = sys.argv[1:]
if not args or len(args) % 2:
    sys.exit("usage: mitsuba-render.py SCENE.xml OUT.exr [SCENE.xml OUT.exr ...]")
mi.set_variant("scalar_rgb")
for xml, exr in zip(args[0::2], args[1::2]):
    img = mi.render(mi.load_file(xml))
    channels = img.shape[2] if len(img.shape) == 3 else 1
    if channels == 12:
        names = AOV_NAMES
    elif channels == 3:
        names = ["R", "G", "B"]
    else:
        sys.exit(f"unexpected {channels}-channel image from {xml}")
    mi.Bitmap(img, channel_names=names).write(exr)
