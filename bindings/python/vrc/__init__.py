"""vrc: the volume ray-sample cache, from Python.

A thin layer over libvrc's public C ABI (cffi in ABI mode: ``ffi.cdef`` of
the declarations and ``ffi.dlopen`` of the shared library; nothing is
compiled and nothing is reimplemented here)::

    import numpy as np, vrc
    vol = vrc.Volume(np.asarray(voxels, np.uint8), spacing=(1, 1, 1))  # (Z, Y, X)
    cam = vrc.Camera.orbit(vol, azimuth=30, elevation=20, width=256)
    cache = vrc.Cache.build(vol, cam)                 # once per view
    tf = vrc.TransferFunction.from_points(color=[(0, 1, .5, .2), (1, 1, 1, 1)],
                                          opacity=[(0.2, 0), (1, 0.5)])
    img = cache.composite(tf)                         # (H, W, 4) float32
    vrc.write_png(img, "out.png")

Finding libvrc (the first that applies wins):

1. the environment variable ``VRC_LIBRARY``: the full path of the library
   (e.g. ``build/lib/libvrc.so``); when set, nothing else is tried;
2. the package's own folder: a ``libvrc.so.*`` installed beside this
   module (``pip install ./bindings/python`` puts it there);
3. the system: ``ctypes.util.find_library("vrc")``, then ``libvrc.so.0``
   through the dynamic loader (LD_LIBRARY_PATH, ld.so.cache).

``vrc.library_path`` tells which file was loaded.

Threads and the GIL: cffi releases the GIL around every C call, so
composites, builds and direct renders from several Python threads run in
parallel (a built Cache may be composited from many threads at once).
Progress callbacks take the GIL again while they run.

Errors: a failing call raises a subclass of :class:`VrcError` carrying the
status code and the library's message; invalid arguments raise
``InvalidArgument`` (a ValueError), file errors ``VrcIOError`` (an
OSError), and so on. Wrong dtypes or shapes are refused with TypeError or
ValueError before any C call.

Functions of optional modules (volume files, TF files, presets, cache files,
EXR, phantoms) are looked up when called: with an older or smaller libvrc
they raise ``vrc.Unsupported`` instead of failing at import.
"""

from . import _lib
from ._lib import library_path, library_version, has as _has
from .errors import (VrcError, InvalidArgument, OutOfMemory, LimitExceeded, VrcIOError,
                     FormatError, Unsupported, VersionError, Cancelled, BufferTooSmall,
                     Mismatch, InternalError, check)
from ._core import (Volume, Geometry, VolumeFileWarning, Camera, Shading, TransferFunction, TF2D, Image, Cache, CacheStats, RaySamples,
                    CompositeState, ThreadPool, render_direct, write_png, write_exr, to_rgba8, encode_png, jitter_fraction,
                    brick_entry, merge_partials)

__version__ = "0.1.0"


def library_version_string():
    """The loaded libvrc's version string, e.g. "0.1.0"."""
    return _lib.ffi.string(_lib.lib.vrc_version_string()).decode("ascii")


def composite_path():
    """The composite's inner loop in this process: "avx2" (the SSE2 loop
    built for AVX2 and BMI2 CPUs), "sse2" (on other x86-64 CPUs, or with
    the environment variable VRC_NO_AVX2 set), or "scalar" when the library
    lacks SSE2 or VRC_SCALAR is set (either variable to anything but "" or
    "0"). All give the same bits."""
    return _lib.ffi.string(_lib.lib.vrc_composite_path()).decode("ascii")


def default_threads():
    """The workers `threads=None` (or 0) stands for: the CPUs this thread
    may run on (its affinity, on Linux), at most 256 (vrc_default_threads)."""
    if not _has("vrc_default_threads"):
        from ._core import _missing
        raise _missing("vrc_default_threads")
    return int(_lib.lib.vrc_default_threads())


def has_function(name):
    """True when the loaded libvrc exports the C function `name`
    (e.g. "vrc_volume_load")."""
    return _has(name)


__all__ = [
    "Volume", "Geometry", "VolumeFileWarning", "Camera", "Shading", "TransferFunction", "Image", "Cache", "CacheStats", "RaySamples",
    "CompositeState", "ThreadPool", "TF2D",
    "render_direct", "composite_path", "default_threads", "write_png", "write_exr", "to_rgba8", "encode_png", "jitter_fraction", "brick_entry",
    "merge_partials",
    "VrcError", "InvalidArgument", "OutOfMemory", "LimitExceeded", "VrcIOError", "FormatError",
    "Unsupported", "VersionError", "Cancelled", "BufferTooSmall", "Mismatch", "InternalError",
    "check", "library_path", "library_version", "library_version_string", "has_function",
]
