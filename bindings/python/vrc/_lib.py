"""Finding and opening libvrc (cffi, ABI mode: no compiler involved).

Search order (the first that applies wins):

1. ``VRC_LIBRARY``: the full path of a libvrc shared library. When it is
   set, nothing else is tried; a path that does not load is an ImportError.
2. The package's own folder: a ``libvrc.so.*`` (or ``libvrc.so``,
   ``libvrc*.dylib``, ``vrc.dll``) beside this module, or in
   ``.vrc.mesonpy.libs`` beside the package, where the meson-python build of
   ``pip install ./bindings/python`` bundles it.
3. The system: ``ctypes.util.find_library("vrc")``, then ``libvrc.so.0``
   through the dynamic loader's own search (LD_LIBRARY_PATH, ld.so.cache).
"""

import ctypes.util
import glob
import os

from cffi import FFI

from . import _cdef

ABI_VERSION = 0  # the soname number (libvrc.so.0) this binding was written for

ffi = FFI()
ffi.cdef(_cdef.CORE)
for _decl in _cdef.OPTIONAL:
    ffi.cdef(_decl)

_HERE = os.path.dirname(os.path.abspath(__file__))


_BUNDLED = os.path.join(os.path.dirname(_HERE), ".vrc.mesonpy.libs")


def _candidates_beside():
    names = []
    for folder in (_HERE, _BUNDLED):
        for pattern in ("libvrc.so.%d" % ABI_VERSION, "libvrc.so.*", "libvrc.so",
                        "libvrc*.dylib", "vrc.dll"):
            for path in sorted(glob.glob(os.path.join(folder, pattern))):
                if path not in names:
                    names.append(path)
    return names


def _open():
    env = os.environ.get("VRC_LIBRARY")
    if env:
        if os.sep in env:
            env = os.path.abspath(env)
        try:
            return ffi.dlopen(env), env
        except OSError as e:
            raise ImportError("vrc: VRC_LIBRARY=%r could not be loaded: %s" % (env, e)) from e
    tried = []
    for path in _candidates_beside():
        try:
            return ffi.dlopen(path), path
        except OSError as e:
            tried.append("%s (%s)" % (path, e))
    system = []
    found = ctypes.util.find_library("vrc")
    if found:
        system.append(found)
    system.append("libvrc.so.%d" % ABI_VERSION)
    for name in system:
        try:
            return ffi.dlopen(name), name
        except OSError as e:
            tried.append("%s (%s)" % (name, e))
    raise ImportError(
        "vrc: libvrc was not found. Set VRC_LIBRARY to the full path of libvrc.so "
        "(e.g. build/lib/libvrc.so), install the package with pip so the library "
        "sits beside the module, or install libvrc system-wide. Tried: "
        + "; ".join(tried))


lib, library_path = _open()


def has(name):
    """True when the loaded library exports the function `name`."""
    try:
        getattr(lib, name)
    except AttributeError:
        return False
    return True


def _version():
    major = ffi.new("int *")
    minor = ffi.new("int *")
    patch = ffi.new("int *")
    lib.vrc_version(major, minor, patch)
    return (major[0], minor[0], patch[0])


library_version = _version()
