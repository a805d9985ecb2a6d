"""Render the CT head of ../shared/data with two transfer functions from one
cache, and both at once; print each composite's time.

    VRC_LIBRARY=build/lib/libvrc.so PYTHONPATH=bindings/python \\
        python3 bindings/python/examples/cthead.py [CTHEAD.raw [OUTDIR]]

Without CTHEAD.raw it looks in $VRC_DATA_DIR, then for shared/data above
this folder (example_data.py), from any working directory.
"""
import os
import sys
import time

import numpy as np
import vrc

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import example_data  # noqa: E402

path = sys.argv[1] if len(sys.argv) > 1 else example_data.find("cthead_256x256x99_uint8.raw")
out = sys.argv[2] if len(sys.argv) > 2 else "."
if path is None:
    sys.exit("cthead.py: pass the CT head (cthead_256x256x99_uint8.raw, 256x256x99 u8) "
             "or set VRC_DATA_DIR to the folder holding it")

voxels = np.fromfile(path, np.uint8).reshape(99, 256, 256)  # (Z, Y, X)
head = vrc.Volume(voxels, spacing=(1, 1, 2))                 # zero-copy, keeps `voxels` alive
cam = vrc.Camera.orbit(head, azimuth=30, elevation=15, zoom=1.1, width=512, height=512,
                       roll=180)                            # its slices run from the crown down
cache = vrc.Cache.build(head, cam)                           # once per view; the GIL is released
skin = vrc.TransferFunction.from_points(color=[(0, .9, .6, .5)], opacity=[(.15, 0), (.3, .1), (.4, 0)])
bone = vrc.TransferFunction.from_points(color=[(0, 1, 1, .9)], opacity=[(.42, 0), (.6, .9)])
for name, tf in (("skin", skin), ("bone", bone)):
    t = time.perf_counter()
    pixels = cache.composite(tf)                             # (H, W, 4) float32, premultiplied
    print(f"{name}: composite {1e3 * (time.perf_counter() - t):.2f} ms")
    vrc.write_png(pixels, f"{out}/cthead-{name}.png")
both = cache.composite(skin, tf2=bone, mix="intermix_sum")   # both at once, per sample
vrc.write_png(both, f"{out}/cthead-skin+bone.png")
