"""What the Python binding adds to a composite: the same composite timed
three ways in one run, as ratios (medians of N calls):
  - cache.composite(tf): the binding, allocating a new NumPy array per call
  - cache.composite(tf, out=image): the binding, writing a reused image
  - lib.vrc_composite(...): the raw C call through cffi, no binding code
on the CT head at 512x512 when it is found ($VRC_DATA_DIR, or shared/data
above this folder, from any working directory; example_data.py), else a
phantom.

    VRC_LIBRARY=build/lib/libvrc.so PYTHONPATH=bindings/python \\
        python3 bindings/python/examples/bench_overhead.py [CTHEAD.raw]
"""
import gc
import os
import statistics
import sys
import time

import numpy as np
import vrc
from vrc._lib import ffi, lib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import example_data  # noqa: E402


def median_ms(fn, n):
    gc.collect()  # the garbage of earlier runs is not this run's cost
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append((time.perf_counter() - t) * 1e3)
    return statistics.median(times)


path = sys.argv[1] if len(sys.argv) > 1 else example_data.find("cthead_256x256x99_uint8.raw")
if path and os.path.exists(path):
    vol = vrc.Volume(np.fromfile(path, np.uint8).reshape(99, 256, 256), spacing=(1, 1, 2))
    what = "CT head"
else:
    vol = vrc.Volume.phantom("shepp_logan", 128, np.uint8)
    what = "Shepp-Logan 128^3"
n = 30
for size in (512, 64):
    cam = vrc.Camera.orbit(vol, azimuth=30, elevation=20, zoom=1.0, width=size, height=size)
    cache = vrc.Cache.build(vol, cam)
    tf = vrc.TransferFunction.from_points(color=[(0, .9, .5, .3), (1, 1, 1, .95)],
                                          opacity=[(0, 0), (.4, 0), (.6, .5), (1, .9)])
    image = vrc.Image(size, size)
    raw_image, raw_cache, raw_tf = image._handle(), cache._handle(), tf._handle()
    cache.composite(tf)  # warm up
    new = median_ms(lambda: cache.composite(tf), n)
    reuse = median_ms(lambda: cache.composite(tf, out=image), n)
    raw = median_ms(lambda: lib.vrc_composite(raw_image, raw_cache, raw_tf, ffi.NULL), n)
    print(f"{what} {size}x{size}: raw C {raw:.3f} ms, binding (out=) {reuse:.3f} ms "
          f"({reuse / raw:.3f}x, +{(reuse - raw) * 1e3:.0f} us), binding (new array) {new:.3f} ms "
          f"({new / raw:.3f}x, +{(new - raw) * 1e3:.0f} us)")
