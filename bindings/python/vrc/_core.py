"""The Python objects over the C handles. No rendering happens here: every
method checks its Python arguments, fills an options struct and calls one C
function.

Lifetime: each object holds its C handle through ``ffi.gc`` and releases it
when the last Python reference goes (immediately on CPython). ``close()``
drops the object's own reference; a call running in another thread, or a
NumPy view of C memory, keeps the handle alive until it is done with it.
"""

import os
import threading
from dataclasses import dataclass

import numpy as np

from ._lib import ffi, lib, has
from .errors import check

_VOXEL_TYPES = {
    np.dtype(np.uint8): lib.VRC_VOXEL_U8,
    np.dtype(np.uint16): lib.VRC_VOXEL_U16,
    np.dtype(np.float32): lib.VRC_VOXEL_F32,
}
_VOXEL_DTYPES = {v: k for k, v in _VOXEL_TYPES.items()}
# Converted once to float32 (a copy the Volume keeps), values unchanged, as
# vrc_volume_load converts these voxel types of files.
_CONVERTED_DTYPES = (np.dtype(np.int8), np.dtype(np.int16), np.dtype(np.int32),
                     np.dtype(np.uint32), np.dtype(np.float64), np.dtype(np.float16))
_ACCEPTED = "uint8, uint16, float32 (used as they are), int8, int16, int32, uint32, float16, float64 (converted)"
_SPACES = {"unknown": 0, "ras": 1, "lps": 2}


def _space_name(value):
    return {0: "unknown", 1: "RAS", 2: "LPS"}.get(int(value), int(value))


class VolumeFileWarning(UserWarning):
    """A volume file was read although it got something wrong (a stale
    MetaImage CompressedDataSize, ...): vrc_volume_load_warning's text."""
_VIEWS = ("anterior", "posterior", "left", "right", "superior", "inferior")


def _voxels_for_vrc(array):
    """(array vrc can read, converted?): uint8/uint16/float32 in native
    order as they are; the other numeric types, and other byte orders,
    converted once to float32 or to native order (one copy)."""
    dt = array.dtype
    native = dt.newbyteorder("=") if dt.byteorder in "<>" else dt
    if native in _VOXEL_TYPES:
        if native != dt:
            return array.astype(native), True  # byte order: one copy
        return array, False
    if native in _CONVERTED_DTYPES:
        if native.kind == "f" and array.size:
            finite = np.isfinite(array)
            if not finite.all():
                bad = np.argwhere(~finite)[0]
                raise ValueError("Volume voxel %s (z, y, x) is not finite" % (tuple(int(i) for i in bad),))
            big = np.abs(array) > np.finfo(np.float32).max
            if big.any():
                bad = np.argwhere(big)[0]
                raise ValueError("Volume voxel %s (z, y, x) = %g is outside the float32 range"
                                 % (tuple(int(i) for i in bad), array[tuple(bad)]))
        return np.ascontiguousarray(array, dtype=np.float32), True
    if native.kind in "iu" and native.itemsize == 8:
        raise TypeError("Volume voxels of %s (64-bit integers) are not taken: convert them, e.g. "
                        "array.astype(numpy.float32) or numpy.int32; vrc takes %s" % (dt.name, _ACCEPTED))
    raise TypeError("Volume voxels of %s are not taken; vrc takes %s" % (dt.name, _ACCEPTED))


@dataclass(frozen=True, eq=False)  # an array field: compare its parts yourself
class Geometry:
    """Where a volume's voxels lie: world = origin + directions @ (x, y, z)
    for voxel (x, y, z), so column a of the 3x3 `directions` is the world
    step of index axis a (spacing included; x is the last NumPy axis).
    `space` is "RAS", "LPS" or "unknown"."""
    space: str
    directions: np.ndarray
    origin: tuple

_PROJECTIONS = {
    "perspective": lib.VRC_PROJECTION_PERSPECTIVE,
    "orthographic": lib.VRC_PROJECTION_ORTHOGRAPHIC,
}
_STORAGES = {
    "default": lib.VRC_STORAGE_DEFAULT,
    "preshade": lib.VRC_STORAGE_PRESHADE,
    "reflection_cube": lib.VRC_STORAGE_REFLECTION_CUBE,
    "none": lib.VRC_STORAGE_NONE,
}
_ENCODINGS = {
    "default": lib.VRC_ENCODING_DEFAULT,
    "plain": lib.VRC_ENCODING_PLAIN,
    "packed": lib.VRC_ENCODING_PACKED,
}
_MIXES = {
    "none": lib.VRC_MIX_NONE,
    "post": lib.VRC_MIX_POST,
    "intermix_sum": lib.VRC_MIX_INTERMIX_SUM,
    "intermix_max": lib.VRC_MIX_INTERMIX_MAX,
}


def _name_of(table, value):
    for k, v in table.items():
        if v == value and k != "default":
            return k
    return int(value)


def _enum(table, value, what):
    if isinstance(value, str):
        try:
            return table[value.lower()]
        except KeyError:
            raise ValueError("%s must be one of %s, not %r"
                             % (what, ", ".join(sorted(table)), value)) from None
    if isinstance(value, (bool, float)) or not isinstance(value, (int, np.integer)):
        raise TypeError("%s must be a name (%s), not %r" % (what, ", ".join(sorted(table)), value))
    return int(value)


def _floats(value, n, what):
    """A sequence of n finite-or-not floats (C checks ranges)."""
    if isinstance(value, (str, bytes)):
        raise TypeError("%s must be %d numbers, not %r" % (what, n, value))
    try:
        seq = [float(x) for x in value]
    except TypeError:
        raise TypeError("%s must be a sequence of %d numbers, not %r" % (what, n, value)) from None
    if len(seq) != n:
        raise ValueError("%s must have %d numbers, not %d" % (what, n, len(seq)))
    return seq


def _ints(value, n, what):
    if isinstance(value, (str, bytes)):
        raise TypeError("%s must be %d integers, not %r" % (what, n, value))
    try:
        seq = list(value)
    except TypeError:
        raise TypeError("%s must be a sequence of %d integers, not %r" % (what, n, value)) from None
    if len(seq) != n:
        raise ValueError("%s must have %d integers, not %d" % (what, n, len(seq)))
    out = []
    for x in seq:
        if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
            raise TypeError("%s must be integers, not %r" % (what, x))
        out.append(int(x))
    return out


def _int(value, what, lo=-2**31, hi=2**31 - 1):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError("%s must be an integer, not %r" % (what, value))
    value = int(value)
    if not lo <= value <= hi:
        raise ValueError("%s=%d is out of range [%d, %d]" % (what, value, lo, hi))
    return value


def _num(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError("%s must be a number, not %r" % (what, value))
    return float(value)


def _require(obj, cls, what):
    if not isinstance(obj, cls):
        raise TypeError("%s must be a vrc.%s, not %s" % (what, cls.__name__, type(obj).__name__))
    return obj._handle()


class _Handle:
    """Base of objects that own one C handle."""

    _p = None

    def _set(self, ptr, free):
        self._p = ffi.gc(ptr, free)

    def _handle(self):
        p = self._p
        if p is None:
            raise ValueError("this vrc.%s is closed" % type(self).__name__)
        return p

    @property
    def closed(self):
        return self._p is None

    def close(self):
        """Drop this object's reference to its C handle. The handle is freed
        once nothing else (a running call, a NumPy view) uses it."""
        self._p = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _view(owner_ptr, data_ptr, nbytes, dtype, shape, readonly):
    """A NumPy array over C memory that keeps `owner_ptr` (the gc'd handle)
    alive for as long as the array or any view of it exists."""
    holder = ffi.gc(ffi.cast("char *", data_ptr), lambda _p, _owner=owner_ptr: None)
    arr = np.frombuffer(ffi.buffer(holder, nbytes), dtype=dtype).reshape(shape)
    if readonly:
        arr.flags.writeable = False
    return arr


# ---------------------------------------------------------------------------
# progress callbacks


class _Progress:
    """Wraps a Python progress callable as a vrc_progress_cb.

    The callable gets the fraction done in [0, 1]; a true return value
    cancels the call (vrc.Cancelled). An exception inside it cancels the
    call too and is re-raised once the C call has returned."""

    def __init__(self, fn):
        if fn is not None and not callable(fn):
            raise TypeError("progress must be callable, not %r" % (fn,))
        self.fn = fn
        self.exc = None
        self.cb = ffi.NULL if fn is None else ffi.callback("vrc_progress_cb", self._call, error=1)

    def _call(self, fraction, _payload):
        if self.exc is not None:
            return 1
        try:
            return 1 if self.fn(fraction) else 0
        except BaseException as e:  # noqa: BLE001 - re-raised after the call
            self.exc = e
            return 1

    def finish(self, rc):
        """Re-raise the callback's exception, else check rc."""
        self.cb = None  # the C call is over: break the self -> cb -> self cycle
        if self.exc is not None:
            exc, self.exc = self.exc, None
            raise exc
        return check(rc)


# ---------------------------------------------------------------------------
# Volume


class Volume(_Handle):
    """A scalar volume.

    ``Volume(array, spacing=None, window=None, copy=False)``: `array` is a
    3-D NumPy array, shape (Z, Y, X) (so x varies fastest, as vrc lays
    voxels out), C-contiguous, each axis at least 2. uint8, uint16 and
    float32 in native byte order are used as they are. int8, int16, int32,
    uint32, float16 and float64 (CT data is int16) are converted once to
    float32 with their values unchanged, as vrc_volume_load converts files:
    that is one copy, which the Volume keeps (int32/uint32 above 2^24 and
    float64 lose precision; a non-finite float is a ValueError). Other byte
    orders are converted to native order (one copy). Any other dtype (int64,
    bool, complex, ...) is a TypeError that names it.

    `spacing` is (sx, sy, sz) in world units, in x, y, z order (the reverse
    of the array's axes); None = 1. `window` is (value at density 0, value
    at density 1), or "auto" for the 1st and 99th percentiles of the voxel
    values; None = the library default (0..255, 0..65535, float min..max).
    `geometry` (optional) places the voxels in the world, see
    :meth:`set_geometry`.

    By default the voxels are not copied (VRC_VOLUME_BORROW): the Volume
    keeps `array` (or its converted copy) alive, and the caller must not
    modify it while the Volume or any lazily shaded Cache built from it
    lives. ``copy=True`` lets the library take its own copy.
    """

    def __init__(self, array, spacing=None, window=None, *, copy=False, geometry=None):
        if not isinstance(array, np.ndarray):
            raise TypeError("Volume needs a numpy.ndarray, not %s" % type(array).__name__)
        if array.ndim != 3:
            raise ValueError("Volume array must be 3-D (Z, Y, X), not of shape %s" % (array.shape,))
        if min(array.shape) < 2:
            raise ValueError("each Volume axis needs at least 2 voxels, not shape %s" % (array.shape,))
        if not (array.flags.c_contiguous and array.flags.aligned):
            raise ValueError("Volume array must be C-contiguous and aligned; "
                             "pass numpy.ascontiguousarray(array)")
        array, converted = _voxels_for_vrc(array)
        vt = _VOXEL_TYPES[array.dtype]
        if isinstance(window, str):
            if window != "auto":
                raise ValueError("window must be (lo, hi), 'auto' or None, not %r" % window)
            window = self._auto_window(array, vt)
        desc = ffi.new("vrc_volume_desc *")
        check(lib.vrc_volume_desc_init(desc, lib.VRC_VOLUME_DESC_VERSION))
        desc.flags = 0 if copy else lib.VRC_VOLUME_BORROW
        desc.voxel_type = vt
        z, y, x = array.shape
        desc.dims = [x, y, z]
        if spacing is not None:
            desc.spacing = _floats(spacing, 3, "spacing")
        if window is not None:
            desc.window = _floats(window, 2, "window")
        out = ffi.new("vrc_volume **")
        buf = ffi.from_buffer(array)
        check(lib.vrc_volume_create(out, buf, array.nbytes, desc))
        self._set(out[0], lib.vrc_volume_free)
        # Borrowed voxels: the array lives as long as this object; caches
        # that keep the volume (lazy shading) keep it too (see Cache).
        self._array = None if copy else array
        self.converted = converted
        if geometry is not None:
            if not isinstance(geometry, Geometry):
                raise TypeError("geometry must be a vrc.Geometry, not %s" % type(geometry).__name__)
            self.set_geometry(geometry.directions, geometry.origin, geometry.space)

    @staticmethod
    def _auto_window(array, vt):
        """The 1st and 99th percentiles, as vrc_volume_percentiles finds them."""
        if not has("vrc_volume_percentiles"):
            raise _missing("vrc_volume_percentiles")
        desc = ffi.new("vrc_volume_desc *")
        check(lib.vrc_volume_desc_init(desc, lib.VRC_VOLUME_DESC_VERSION))
        desc.flags = lib.VRC_VOLUME_BORROW
        desc.voxel_type = vt
        z, y, x = array.shape
        desc.dims = [x, y, z]
        out = ffi.new("vrc_volume **")
        check(lib.vrc_volume_create(out, ffi.from_buffer(array), array.nbytes, desc))
        try:
            f = ffi.new("double[2]", [0.01, 0.99])
            v = ffi.new("double[2]")
            check(lib.vrc_volume_percentiles(out[0], f, 2, v))
        finally:
            lib.vrc_volume_free(out[0])
        return None if v[1] <= v[0] else (v[0], v[1])

    @classmethod
    def _adopt(cls, ptr):
        self = cls.__new__(cls)
        self._set(ptr, lib.vrc_volume_free)
        self._array = None
        self.converted = False
        return self

    @classmethod
    def phantom(cls, name="shepp_logan", size=64, dtype=np.uint8):
        """A procedural size^3 test volume (vrc_volume_create_phantom):
        "shepp_logan", "marschner_lobb" or "tissue", of dtype uint8, uint16
        or float32, unit spacing."""
        if not has("vrc_volume_create_phantom"):
            raise _missing("vrc_volume_create_phantom")
        kinds = {"shepp_logan": lib.VRC_PHANTOM_SHEPP_LOGAN,
                 "marschner_lobb": lib.VRC_PHANTOM_MARSCHNER_LOBB,
                 "tissue": lib.VRC_PHANTOM_TISSUE}
        kind = _enum(kinds, name.replace("-", "_") if isinstance(name, str) else name, "phantom")
        try:
            vt = _VOXEL_TYPES[np.dtype(dtype)]
        except (KeyError, TypeError):
            raise TypeError("phantom dtype must be uint8, uint16 or float32, not %r"
                            % (dtype,)) from None
        out = ffi.new("vrc_volume **")
        check(lib.vrc_volume_create_phantom(out, kind, _int(size, "size"), vt))
        return cls._adopt(out[0])

    # -- files -------------------------------------------------------------

    @staticmethod
    def _load_options(format, raw_type, raw_dims, raw_endian, raw_header_bytes,
                      spacing, window, max_voxels, base_dir, keep):
        opts = ffi.new("vrc_volume_load_options *")
        check(lib.vrc_volume_load_options_init(opts, lib.VRC_VOLUME_LOAD_OPTIONS_VERSION))
        formats = {"auto": lib.VRC_VOLUME_FORMAT_AUTO, "nrrd": lib.VRC_VOLUME_FORMAT_NRRD,
                   "metaimage": lib.VRC_VOLUME_FORMAT_METAIMAGE, "raw": lib.VRC_VOLUME_FORMAT_RAW}
        opts.format = _enum(formats, format, "format")
        if raw_type is not None:
            if isinstance(raw_type, str):
                t = lib.vrc_file_voxel_type_from_name(raw_type.encode())
                if t == lib.VRC_FILE_VOXEL_NONE:
                    raise ValueError("unknown raw_type %r (u8, i8, u16, i16, u32, i32, f32, f64)"
                                     % raw_type)
                opts.raw_type = t
            elif isinstance(raw_type, (np.dtype, type)):
                names = {np.dtype(np.uint8): "u8", np.dtype(np.int8): "i8",
                         np.dtype(np.uint16): "u16", np.dtype(np.int16): "i16",
                         np.dtype(np.uint32): "u32", np.dtype(np.int32): "i32",
                         np.dtype(np.float32): "f32", np.dtype(np.float64): "f64"}
                dt = np.dtype(raw_type)
                native = dt.newbyteorder("=")
                if native not in names:
                    raise TypeError("raw_type %s is not a voxel type vrc reads" % dt)
                opts.raw_type = lib.vrc_file_voxel_type_from_name(names[native].encode())
                if raw_endian is None and dt.itemsize > 1 and dt.byteorder in "<>":
                    raw_endian = "little" if dt.byteorder == "<" else "big"
            else:
                raise TypeError("raw_type must be a name or a numpy dtype, not %r" % (raw_type,))
        if raw_dims is not None:
            opts.raw_dims = _ints(raw_dims, 3, "raw_dims")
        if raw_endian is not None:
            opts.raw_endian = _enum({"default": lib.VRC_ENDIAN_DEFAULT,
                                     "little": lib.VRC_ENDIAN_LITTLE,
                                     "big": lib.VRC_ENDIAN_BIG}, raw_endian, "raw_endian")
        opts.raw_header_bytes = _int(raw_header_bytes, "raw_header_bytes", 0, 2**63 - 1)
        if spacing is not None:
            opts.spacing = _floats(spacing, 3, "spacing")
        if isinstance(window, str):
            if window != "auto":
                raise ValueError("window must be (lo, hi), 'auto' or None, not %r" % window)
            opts.flags |= lib.VRC_VOLUME_LOAD_AUTO_WINDOW
        elif window is not None:
            opts.window = _floats(window, 2, "window")
        opts.max_voxels = _int(max_voxels, "max_voxels", 0, 2**64 - 1)
        if base_dir is not None:
            s = ffi.new("char[]", _fspath(base_dir))
            keep.append(s)
            opts.base_dir = s
        return opts

    @classmethod
    def load(cls, path, *, format="auto", raw_type=None, raw_dims=None, raw_endian=None,
             raw_header_bytes=0, spacing=None, window=None, max_voxels=0):
        """Load a NRRD (.nrrd/.nhdr), MetaImage (.mha/.mhd) or raw file
        (vrc_volume_load). Raw files need `raw_type` ("u8", "i16", ... or a
        numpy dtype) and `raw_dims` (X, Y, Z). `spacing` (x, y, z) and
        `window` override the file's; window="auto" takes the 1st and 99th
        percentiles. The file's orientation becomes the volume's
        :attr:`geometry`; what the file got wrong but was read anyway is in
        `load_warning` and issued as a :class:`VolumeFileWarning`. Raises vrc.Unsupported when the loaded
        library has no file support."""
        if not has("vrc_volume_load"):
            raise _missing("vrc_volume_load")
        keep = []
        opts = cls._load_options(format, raw_type, raw_dims, raw_endian, raw_header_bytes,
                                 spacing, window, max_voxels, None, keep)
        out = ffi.new("vrc_volume **")
        check(lib.vrc_volume_load(out, _fspath(path), opts))
        return cls._adopt(out[0])._take_warning()

    @classmethod
    def load_memory(cls, data, *, format="auto", raw_type=None, raw_dims=None,
                    raw_endian=None, raw_header_bytes=0, spacing=None, window=None,
                    max_voxels=0, base_dir=None):
        """Parse a volume file held in `data` (bytes-like;
        vrc_volume_load_memory). A detached header's data file is read from
        `base_dir`, and refused when it is None."""
        if not has("vrc_volume_load_memory"):
            raise _missing("vrc_volume_load_memory")
        keep = []
        opts = cls._load_options(format, raw_type, raw_dims, raw_endian, raw_header_bytes,
                                 spacing, window, max_voxels, base_dir, keep)
        buf = ffi.from_buffer(data)
        out = ffi.new("vrc_volume **")
        check(lib.vrc_volume_load_memory(out, buf, len(buf), opts))
        return cls._adopt(out[0])._take_warning()

    def _take_warning(self):
        """Keep the load's warnings (vrc_volume_load_warning) as
        `load_warning` and issue them as a VolumeFileWarning."""
        self.load_warning = ""
        if has("vrc_volume_load_warning"):
            self.load_warning = ffi.string(lib.vrc_volume_load_warning()).decode("utf-8", "replace")
        if self.load_warning:
            import warnings
            warnings.warn(self.load_warning, VolumeFileWarning, stacklevel=3)
        return self

    # -- properties ----------------------------------------------------------

    @property
    def dims(self):
        """(X, Y, Z): voxels along x, y, z."""
        d = ffi.new("int32_t[3]")
        lib.vrc_volume_dims(self._handle(), d)
        return (d[0], d[1], d[2])

    @property
    def shape(self):
        """(Z, Y, X), the NumPy shape of the voxels."""
        x, y, z = self.dims
        return (z, y, x)

    @property
    def spacing(self):
        s = ffi.new("double[3]")
        lib.vrc_volume_spacing(self._handle(), s)
        return (s[0], s[1], s[2])

    @property
    def window(self):
        w = ffi.new("double[2]")
        lib.vrc_volume_window(self._handle(), w)
        return (w[0], w[1])

    @property
    def dtype(self):
        return _VOXEL_DTYPES[lib.vrc_volume_voxel_type(self._handle())]

    @property
    def array(self):
        """The voxels as a read-only (Z, Y, X) NumPy array, without a copy.
        It keeps the volume's memory alive on its own."""
        if self._array is not None:
            v = self._array.view()
            v.flags.writeable = False
            return v
        p = self._handle()
        dt = self.dtype
        shape = self.shape
        n = shape[0] * shape[1] * shape[2] * dt.itemsize
        return _view(p, lib.vrc_volume_voxels(p), n, dt, shape, True)

    # -- orientation --------------------------------------------------------

    @property
    def geometry(self):
        """The :class:`Geometry` (vrc_volume_get_geometry): for a volume that
        never had one, diag(spacing) with the box centred on the origin."""
        if not has("vrc_volume_get_geometry"):
            raise _missing("vrc_volume_get_geometry")
        g = ffi.new("vrc_volume_geometry *")
        check(lib.vrc_volume_geometry_init(g, lib.VRC_VOLUME_GEOMETRY_VERSION))
        check(lib.vrc_volume_get_geometry(self._handle(), g))
        d = np.array(list(g.directions), dtype=np.float64).reshape(3, 3).T.copy()  # columns
        return Geometry(_space_name(g.space), d, tuple(g.origin))

    def set_geometry(self, directions, origin=(0.0, 0.0, 0.0), space="unknown"):
        """Place the voxels in the world (vrc_volume_set_geometry): column a
        of the 3x3 `directions` is the world step of index axis a (x, y, z),
        `origin` the world position of voxel (0, 0, 0), `space` "RAS",
        "LPS" or "unknown". Before building caches or cameras from it."""
        if not has("vrc_volume_set_geometry"):
            raise _missing("vrc_volume_set_geometry")
        d = np.asarray(directions, dtype=np.float64)
        if d.shape != (3, 3):
            raise ValueError("directions must be 3x3, not of shape %s" % (d.shape,))
        g = ffi.new("vrc_volume_geometry *")
        check(lib.vrc_volume_geometry_init(g, lib.VRC_VOLUME_GEOMETRY_VERSION))
        g.space = _enum(_SPACES, space, "space")
        g.directions = [float(v) for v in d.T.reshape(9)]
        g.origin = _floats(origin, 3, "origin")
        check(lib.vrc_volume_set_geometry(self._handle(), g))

    def set_model_matrix(self, model):
        """Place the volume in the host's world (vrc_volume_set_model_matrix):
        a 4x4 affine matrix in math layout (m[row][col]) applied after the
        volume's own geometry; each call replaces the last; None removes it."""
        if model is None:
            check(lib.vrc_volume_set_model_matrix(self._handle(), ffi.NULL))
            return
        m = np.asarray(model, dtype=np.float64)
        if m.shape != (4, 4):
            raise ValueError("model must be 4x4, not of shape %s" % (m.shape,))
        check(lib.vrc_volume_set_model_matrix(self._handle(), [float(x) for x in m.T.ravel()]))

    @property
    def center(self):
        """The world position of the centre of the volume's box."""
        c = ffi.new("double[3]")
        lib.vrc_volume_center(self._handle(), c)
        return (c[0], c[1], c[2])

    @property
    def kept_bytes(self):
        """Bytes the volume keeps beyond its voxels to sample views faster
        (vrc_volume_kept_bytes): its gradients' differences once a shaded
        build needed them, and its air blocks."""
        return int(lib.vrc_volume_kept_bytes(self._handle()))

    def percentiles(self, fractions=(0.01, 0.5, 0.99)):
        """Voxel values at these fractions of the sorted voxels
        (vrc_volume_percentiles), in the voxels' own units."""
        fr = [_num(f, "fraction") for f in fractions]
        f = ffi.new("double[]", fr)
        v = ffi.new("double[]", max(1, len(fr)))
        check(lib.vrc_volume_percentiles(self._handle(), f, len(fr), v))
        return tuple(v[i] for i in range(len(fr)))

    def sample(self, point):
        """Density in [0, 1] at the world-space point (x, y, z), trilinear,
        clamped to the box (vrc_volume_sample)."""
        pt = ffi.new("double[3]", _floats(point, 3, "point"))
        return float(lib.vrc_volume_sample(self._handle(), pt))

    def __repr__(self):
        if self.closed:
            return "<vrc.Volume closed>"
        space = self.geometry.space if has("vrc_volume_get_geometry") else "unknown"
        return "<vrc.Volume dims=%s %s spacing=%s window=%s space=%s>" % (
            self.dims, self.dtype, self.spacing, self.window, space)


def _fspath(path):
    import os
    p = os.fsencode(path)
    if b"\0" in p:
        raise ValueError("path contains a NUL byte: %r" % (path,))
    return p


def _missing(name):
    from .errors import Unsupported
    return Unsupported(lib.VRC_EUNSUPPORTED,
                       "%s is not in the loaded libvrc (%s)" % (name, _lib_path()))


def _lib_path():
    from . import _lib
    return _lib.library_path


# ---------------------------------------------------------------------------
# Camera


def _camera_options(width, height, projection, fovy, ortho_height, roll=0.0):
    opts = ffi.new("vrc_camera_options *")
    check(lib.vrc_camera_options_init(opts, lib.VRC_CAMERA_OPTIONS_VERSION))
    opts.projection = _enum(_PROJECTIONS, projection, "projection")
    if width is not None:
        opts.width = _int(width, "width")
    if height is not None:
        opts.height = _int(height, "height")
    if fovy is not None:
        opts.fovy_degrees = _num(fovy, "fovy")
    if ortho_height is not None:
        opts.ortho_height = _num(ortho_height, "ortho_height")
    opts.roll_degrees = _num(roll, "roll")
    return opts


class Camera(_Handle):
    """A view: eye, direction, projection and image size. Make one with
    :meth:`Camera.orbit` or :meth:`Camera.look_at`."""

    def __init__(self):
        raise TypeError("use vrc.Camera.orbit(...) or vrc.Camera.look_at(...)")

    @classmethod
    def _adopt(cls, ptr):
        self = cls.__new__(cls)
        self._set(ptr, lib.vrc_camera_free)
        return self

    @classmethod
    def from_matrices(cls, view, projection, width, height, *, depth_range="opengl", ndc_y_down=False):
        """A camera from the host's 4x4 view and projection matrices
        (vrc_camera_from_matrices), given as arrays in the usual math layout
        (m[row][col]: numpy's, or glm matrices transposed). Any perspective
        or orthographic projection, off-axis too. depth_range "opengl"
        ([-1, 1]) or "zero_to_one" (Vulkan, D3D, reversed-Z)."""
        ranges = {"opengl": 0, "zero_to_one": 1}
        v = np.asarray(view, dtype=np.float64)
        p = np.asarray(projection, dtype=np.float64)
        if v.shape != (4, 4) or p.shape != (4, 4):
            raise ValueError("view and projection must be 4x4")
        o = ffi.new("vrc_camera_matrix_options *")
        check(lib.vrc_camera_matrix_options_init(o, lib.VRC_CAMERA_MATRIX_OPTIONS_VERSION))
        o.depth_range = _enum(ranges, depth_range, "depth_range")
        o.flags = lib.VRC_CAMERA_NDC_Y_DOWN if ndc_y_down else 0
        out = ffi.new("vrc_camera **")
        check(lib.vrc_camera_from_matrices(out, [float(x) for x in v.T.ravel()],
                                           [float(x) for x in p.T.ravel()],
                                           _int(width, "width"), _int(height, "height"), o))
        return cls._adopt(out[0])

    @classmethod
    def orbit(cls, volume, azimuth=0.0, elevation=0.0, zoom=1.0, width=512, height=None,
              projection="perspective", *, fovy=None, ortho_height=None, roll=0.0):
        """Orbit the centre of the volume's box (vrc_camera_orbit): +z is up;
        azimuth 0 and elevation 0 look at the front (from anterior for RAS
        and LPS volumes, from -y along +y for a volume without a space);
        positive azimuth turns toward the patient's left; angles in degrees,
        zoom 1 fits the bounding sphere. height None = width; fovy None = 30
        degrees; roll turns the camera about its view direction."""
        v = _require(volume, Volume, "volume")
        opts = _camera_options(width, height, projection, fovy, ortho_height, roll)
        out = ffi.new("vrc_camera **")
        check(lib.vrc_camera_orbit(out, v, _num(azimuth, "azimuth"),
                                   _num(elevation, "elevation"), _num(zoom, "zoom"), opts))
        return cls._adopt(out[0])

    @classmethod
    def view(cls, volume, view="anterior", zoom=1.0, width=512, height=None,
             projection="perspective", *, fovy=None, ortho_height=None, roll=0.0):
        """A named view (vrc_camera_view), as 3D Slicer's presets:
        "anterior" (the face), "posterior", "left", "right", "superior"
        (looking down, posterior up), "inferior" (looking up, anterior up),
        read in the volume's space (RAS or LPS; none is taken as LPS)."""
        v = _require(volume, Volume, "volume")
        if not has("vrc_camera_view"):
            raise _missing("vrc_camera_view")
        if view not in _VIEWS:
            raise ValueError("unknown view %r (one of %s)" % (view, ", ".join(_VIEWS)))
        opts = _camera_options(width, height, projection, fovy, ortho_height, roll)
        out = ffi.new("vrc_camera **")
        check(lib.vrc_camera_view(out, v, lib.vrc_view_from_name(view.encode()), _num(zoom, "zoom"), opts))
        return cls._adopt(out[0])

    @classmethod
    def look_at(cls, eye, target=(0.0, 0.0, 0.0), up=(0.0, 0.0, 1.0), width=512, height=None,
                projection="perspective", *, fovy=None, ortho_height=None, roll=0.0):
        """Camera at `eye` looking at `target` with `up` (as glm::lookAt;
        vrc_camera_look_at), turned by `roll` degrees about the view."""
        e = ffi.new("double[3]", _floats(eye, 3, "eye"))
        t = ffi.new("double[3]", _floats(target, 3, "target"))
        u = ffi.new("double[3]", _floats(up, 3, "up"))
        opts = _camera_options(width, height, projection, fovy, ortho_height, roll)
        out = ffi.new("vrc_camera **")
        check(lib.vrc_camera_look_at(out, e, t, u, opts))
        return cls._adopt(out[0])

    @property
    def width(self):
        return int(lib.vrc_camera_width(self._handle()))

    @property
    def height(self):
        return int(lib.vrc_camera_height(self._handle()))

    @property
    def shape(self):
        """(height, width, 4): the shape of the images of this view."""
        return (self.height, self.width, 4)

    @property
    def projection(self):
        """'perspective' or 'orthographic'."""
        return _name_of(_PROJECTIONS, lib.vrc_camera_projection(self._handle()))

    @property
    def view_matrix(self):
        """The 4x4 world-to-eye matrix, indexed [row, column]."""
        m = ffi.new("double[16]")
        lib.vrc_camera_view_matrix(self._handle(), m)
        return np.array(list(m), dtype=np.float64).reshape(4, 4).T.copy()

    def projection_matrix(self, near, far):
        """The 4x4 projection matrix for the near and far distances,
        indexed [row, column]."""
        m = ffi.new("double[16]")
        lib.vrc_camera_projection_matrix(self._handle(), _num(near, "near"), _num(far, "far"), m)
        return np.array(list(m), dtype=np.float64).reshape(4, 4).T.copy()

    def ray(self, x, y):
        """(origin, unit direction) of the ray through image point (x, y)
        in pixels; pixel (px, py) has its centre at (px + 0.5, py + 0.5)."""
        o = ffi.new("double[3]")
        d = ffi.new("double[3]")
        lib.vrc_camera_ray(self._handle(), _num(x, "x"), _num(y, "y"), o, d)
        return np.array(list(o)), np.array(list(d))

    @property
    def eye(self):
        e = ffi.new("double[3]")
        f = ffi.new("double[3]")
        lib.vrc_camera_eye(self._handle(), e, f)
        return np.array(list(e))

    @property
    def forward(self):
        e = ffi.new("double[3]")
        f = ffi.new("double[3]")
        lib.vrc_camera_eye(self._handle(), e, f)
        return np.array(list(f))

    def __repr__(self):
        if self.closed:
            return "<vrc.Camera closed>"
        return "<vrc.Camera %dx%d %s eye=%s>" % (self.width, self.height, self.projection,
                                                 tuple(round(float(c), 4) for c in self.eye))


# ---------------------------------------------------------------------------
# Shading


class Shading:
    """One directional light and a Blinn-Phong material (vrc_shading).

    Fields left out keep the library's defaults (vrc_shading_init):
    a headlight (light_direction all zero), ambient 0.25, diffuse 0.75,
    specular 0.35, shininess 24."""

    _FIELDS = ("ambient", "diffuse", "specular", "shininess")

    def __init__(self, light_direction=None, ambient=None, diffuse=None, specular=None,
                 shininess=None):
        self._c = ffi.new("vrc_shading *")
        check(lib.vrc_shading_init(self._c, lib.VRC_SHADING_VERSION))
        if light_direction is not None:
            self.light_direction = light_direction
        for name, value in zip(self._FIELDS, (ambient, diffuse, specular, shininess)):
            if value is not None:
                setattr(self, name, value)

    @property
    def light_direction(self):
        return tuple(self._c.light_direction)

    @light_direction.setter
    def light_direction(self, value):
        self._c.light_direction = _floats(value, 3, "light_direction")

    def _get(name):
        def get(self):
            return float(getattr(self._c, name))

        def set_(self, value):
            setattr(self._c, name, _num(value, name))
        return property(get, set_)

    ambient = _get("ambient")
    diffuse = _get("diffuse")
    specular = _get("specular")
    shininess = _get("shininess")
    del _get

    def __eq__(self, other):
        if not isinstance(other, Shading):
            return NotImplemented
        return (self.light_direction == other.light_direction
                and all(getattr(self, f) == getattr(other, f) for f in self._FIELDS))

    def __repr__(self):
        return "vrc.Shading(light_direction=%r, ambient=%g, diffuse=%g, specular=%g, " \
               "shininess=%g)" % (self.light_direction, self.ambient, self.diffuse,
                                  self.specular, self.shininess)


def _shading_ptr(shading):
    if shading is None:
        return ffi.NULL
    if not isinstance(shading, Shading):
        raise TypeError("shading must be a vrc.Shading or None, not %s" % type(shading).__name__)
    return shading._c


# ---------------------------------------------------------------------------
# Transfer functions


def _points(points, width, what):
    if points is None:
        return ffi.NULL, 0, None
    arr = np.asarray(points, dtype=np.float64)
    if arr.size == 0:
        return ffi.NULL, 0, None
    if arr.ndim != 2 or arr.shape[1] != width:
        raise ValueError("%s must be a list of %d-tuples, got shape %s" % (what, width, arr.shape))
    c = np.ascontiguousarray(arr, dtype=np.float32)
    return ffi.from_buffer("float[]", c), arr.shape[0], c


class TransferFunction(_Handle):
    """A transfer function: a table of straight RGBA entries over the
    density range [0, 1], opacity per unit length (one voxel of the
    smallest spacing); the library corrects it for the sampling step.

    ``TransferFunction(table)``: an (entries, 4) array of floats in [0, 1]
    (2..65536 entries; copied). See also :meth:`from_points`,
    :meth:`from_colormap`, :meth:`load`, :meth:`parse` and :meth:`preset`."""

    def __init__(self, table):
        if not isinstance(table, np.ndarray):
            table = np.asarray(table)
        if table.dtype.kind not in "fiu":
            raise TypeError("TF table must be numeric, not %s" % table.dtype)
        if table.ndim != 2 or table.shape[1] != 4:
            raise ValueError("TF table must have shape (entries, 4), not %s" % (table.shape,))
        c = np.ascontiguousarray(table, dtype=np.float32)
        out = ffi.new("vrc_tf **")
        check(lib.vrc_tf_create(out, ffi.from_buffer("float[]", c), c.shape[0]))
        self._set(out[0], lib.vrc_tf_free)

    @classmethod
    def _adopt(cls, ptr):
        self = cls.__new__(cls)
        self._set(ptr, lib.vrc_tf_free)
        return self

    @classmethod
    def from_points(cls, color=None, opacity=None, entries=256):
        """Piecewise-linear control points (vrc_tf_from_points):
        ``color=[(x, r, g, b), ...]`` (None = white) and
        ``opacity=[(x, a), ...]`` (None = opaque), x in [0, 1]
        non-decreasing (equal x makes a step)."""
        cp, nc, _keep_c = _points(color, 4, "color")
        op, no, _keep_o = _points(opacity, 2, "opacity")
        out = ffi.new("vrc_tf **")
        check(lib.vrc_tf_from_points(out, cp, nc, op, no, _int(entries, "entries", 0, 2**32)))
        return cls._adopt(out[0])

    @classmethod
    def from_colormap(cls, name, opacity=None, entries=256, samples=256):
        """Colours from a matplotlib colormap (a name such as "viridis", or
        a Colormap object) sampled at `samples` evenly spaced points, with
        opacity control points ``[(x, a), ...]``. Needs matplotlib."""
        try:
            import matplotlib
        except ImportError as e:
            raise ImportError("TransferFunction.from_colormap needs matplotlib "
                              "(pip install matplotlib)") from e
        if isinstance(name, str):
            try:
                cmap = matplotlib.colormaps[name]
            except KeyError:
                raise ValueError("unknown matplotlib colormap %r" % name) from None
        else:
            cmap = name
        n = _int(samples, "samples", 2, 65536)
        xs = np.linspace(0.0, 1.0, n)
        rgba = np.asarray(cmap(xs), dtype=np.float64)
        color = np.column_stack([xs, np.clip(rgba[:, :3], 0.0, 1.0)])
        return cls.from_points(color=color, opacity=opacity, entries=entries)

    @classmethod
    def load(cls, path, *, format="auto", entries=0, range=None, name=None, preset=None):
        """Read a TF file (vrc_tf_load): vrc JSON, the one-line text form,
        ParaView presets JSON, Slicer .vp, .vp.json and presets.xml,
        Voreen .tfi, Inviwo .itf. format "auto" detects it. entries:
        table size (0 = 256). range: the file's x interval the table spans
        (None = the format's default). name (or preset): the preset to
        use from a file that holds several (ParaView lists, Slicer
        presets.xml); a name not there raises, listing the names. Each
        format keeps its tool's meaning: see `domain`."""
        if not has("vrc_tf_load"):
            raise _missing("vrc_tf_load")
        keep = []
        opts = _tf_load_options(format, entries, range, _tf_name(name, preset), keep)
        out = ffi.new("vrc_tf **")
        check(lib.vrc_tf_load(out, _fspath(path), opts))
        return cls._adopt(out[0])

    @classmethod
    def parse(cls, text, *, format="auto", entries=0, range=None, name=None, preset=None):
        """Parse a TF held in a str or bytes (vrc_tf_parse), e.g. the text
        form "0:0,0,0,0; 0.5:1,0.5,0.2,0.1; 1:1,1,1,0.9"."""
        if not has("vrc_tf_parse"):
            raise _missing("vrc_tf_parse")
        data = _text_bytes(text, "TF text")
        keep = []
        opts = _tf_load_options("auto", entries, range, _tf_name(name, preset), keep)
        fmt = _enum(_TF_FORMATS, format, "format")
        out = ffi.new("vrc_tf **")
        check(lib.vrc_tf_parse(out, data, len(data), fmt, opts))
        return cls._adopt(out[0])

    @classmethod
    def preset(cls, name):
        """A built-in TF by name (vrc_tf_preset); see presets()."""
        if not has("vrc_tf_preset"):
            raise _missing("vrc_tf_preset")
        if not isinstance(name, str):
            raise TypeError("preset name must be a str, not %s" % type(name).__name__)
        out = ffi.new("vrc_tf **")
        check(lib.vrc_tf_preset(out, name.encode("utf-8")))
        return cls._adopt(out[0])

    @staticmethod
    def presets():
        """The names of the built-in presets (empty when the library has
        none)."""
        if not has("vrc_tf_preset_name"):
            return []
        names = []
        while True:
            p = lib.vrc_tf_preset_name(len(names))
            if p == ffi.NULL:
                return names
            names.append(ffi.string(p).decode("utf-8"))

    @property
    def entries(self):
        return int(lib.vrc_tf_entries(self._handle()))

    def __len__(self):
        return self.entries

    @property
    def table(self):
        """A copy of the table: (entries, 4) float32, straight RGBA."""
        p = self._handle()
        n = int(lib.vrc_tf_entries(p))
        return np.frombuffer(ffi.buffer(lib.vrc_tf_table(p), n * 16), np.float32) \
                 .reshape(n, 4).copy()

    @property
    def domain(self):
        """Where the table lies: ("relative", (0.0, 1.0)) spans the
        volume's window; ("voxel", (lo, hi)) spans voxel values lo..hi
        (vrc_tf_domain)."""
        if not has("vrc_tf_domain"):
            return ("relative", (0.0, 1.0))
        r = ffi.new("double[2]")
        kind = int(lib.vrc_tf_domain(self._handle(), r))
        return ("voxel" if kind == lib.VRC_TF_DOMAIN_VOXEL else "relative", (float(r[0]), float(r[1])))

    @property
    def range(self):
        """The voxel values the table spans, or None when it is relative
        to the window."""
        kind, r = self.domain
        return r if kind == "voxel" else None

    def with_range(self, lo, hi=None):
        """A new TF with this table spanning voxel values lo..hi
        (vrc_tf_with_domain; what the CLI's --tf-range does). with_range(None)
        makes it relative to the window again. Also with_range((lo, hi))."""
        if not has("vrc_tf_with_domain"):
            raise _missing("vrc_tf_with_domain")
        out = ffi.new("vrc_tf **")
        if lo is None:
            check(lib.vrc_tf_with_domain(out, self._handle(), lib.VRC_TF_DOMAIN_RELATIVE, ffi.NULL))
        else:
            pair = lo if hi is None else (lo, hi)
            check(lib.vrc_tf_with_domain(out, self._handle(), lib.VRC_TF_DOMAIN_VOXEL, _floats(pair, 2, "range")))
        return type(self)._adopt(out[0])

    @property
    def gradient_opacity(self):
        """The gradient opacity points [(magnitude, opacity), ...] the TF
        carries (vrc_tf_gradient_opacity; a Slicer .vp's second function),
        or [] for none."""
        if not has("vrc_tf_gradient_opacity"):
            return []
        pp = ffi.new("float **")
        n = int(lib.vrc_tf_gradient_opacity(self._handle(), ffi.cast("const float **", pp)))
        return [(float(pp[0][2 * i]), float(pp[0][2 * i + 1])) for i in range(n)]

    def with_gradient_opacity(self, points):
        """A new TF whose opacity is multiplied by a function of the gradient
        magnitude (vrc_tf_with_gradient_opacity, VTK's SetGradientOpacity):
        points [(magnitude, opacity), ...], magnitude in the TF's units per
        world unit (voxel values per unit for a voxel-domain TF). None or []
        removes it. Caches need gradient_magnitude=True."""
        if not has("vrc_tf_with_gradient_opacity"):
            raise _missing("vrc_tf_with_gradient_opacity")
        ptr, n, _keep = _points(points, 2, "gradient opacity")
        out = ffi.new("vrc_tf **")
        check(lib.vrc_tf_with_gradient_opacity(out, self._handle(), ptr, n))
        return type(self)._adopt(out[0])

    def lookup(self, index, step=1.0):
        """Entry `index` as straight RGBA with its opacity corrected for a
        step of `step` units (vrc_tf_lookup)."""
        rgba = ffi.new("float[4]")
        check(lib.vrc_tf_lookup(self._handle(), _int(index, "index", 0, 2**63),
                                _num(step, "step"), rgba))
        return tuple(float(c) for c in rgba)

    def __repr__(self):
        if self.closed:
            return "<vrc.TransferFunction closed>"
        kind, r = self.domain
        where = " voxel %g..%g" % r if kind == "voxel" else ""
        return "<vrc.TransferFunction entries=%d%s>" % (self.entries, where)


_TF_FORMATS = {"auto": 0, "vrc_json": 1, "json": 1, "text": 2, "paraview": 3, "slicer": 4,
               "voreen": 5, "inviwo": 6, "slicer_presets": 7, "slicer_json": 8}


_TF2D_KINDS = {"rectangle": 1, "triangle": 2}


class TF2D(_Handle):
    """A 2D transfer function over (density, gradient magnitude)
    (vrc/gradient.h): an RGBA table built from Kniss-style widgets.
    Composite it with Cache.composite(tf2d) on a cache built with
    gradient_magnitude=True. See :meth:`from_widgets`, :meth:`load`,
    :meth:`parse` (vrc's 2D TF JSON, doc/tf-formats.md)."""

    def __init__(self):
        raise TypeError("use vrc.TF2D.from_widgets, load or parse")

    @classmethod
    def _adopt(cls, ptr):
        self = cls.__new__(cls)
        self._set(ptr, lib.vrc_tf2d_free)
        return self

    @classmethod
    def from_widgets(cls, widgets, magnitude_max, *, domain="relative", density_range=None, bins=(256, 64)):
        """Widgets are dicts with the keys of the JSON form: "type"
        ("rectangle" or "triangle"), "density" (a, b), "magnitude" (lo, hi),
        "color" (r, g, b; default white), "opacity" (default 1), "falloff"
        (default 0.5). domain "relative" (densities 0..1 of the window) or
        "voxel" (voxel values over density_range); magnitude_max: the
        magnitude of the last magnitude bin, in the domain's units per world
        unit; bins: (density, magnitude) bins."""
        if not has("vrc_tf2d_from_widgets"):
            raise _missing("vrc_tf2d_from_widgets")
        widgets = list(widgets)
        ws = ffi.new("vrc_tf2d_widget[]", max(1, len(widgets)))
        for i, w in enumerate(widgets):
            unknown = set(w) - {"type", "density", "magnitude", "color", "opacity", "falloff"}
            if unknown:
                raise ValueError("widget %d: unknown keys %s" % (i, sorted(unknown)))
            ws[i].kind = _enum(_TF2D_KINDS, w.get("type"), "widget type")
            ws[i].density = _floats(w["density"], 2, "density")
            ws[i].magnitude = _floats(w["magnitude"], 2, "magnitude")
            rgb = tuple(w.get("color", (1.0, 1.0, 1.0)))
            ws[i].rgba = _floats(rgb + (w.get("opacity", 1.0),), 4, "color and opacity")
            ws[i].falloff = _num(w.get("falloff", 0.5), "falloff")
        ax = ffi.new("vrc_tf2d_axes *")
        ax.domain = lib.VRC_TF_DOMAIN_VOXEL if domain == "voxel" else lib.VRC_TF_DOMAIN_RELATIVE
        if domain not in ("voxel", "relative"):
            raise ValueError("domain must be 'relative' or 'voxel', not %r" % (domain,))
        ax.density_bins, ax.magnitude_bins = _ints(bins, 2, "bins")
        if density_range is not None:
            ax.density_range = _floats(density_range, 2, "density_range")
        ax.magnitude_max = _num(magnitude_max, "magnitude_max")
        out = ffi.new("vrc_tf2d **")
        check(lib.vrc_tf2d_from_widgets(out, ax, ws, len(widgets)))
        return cls._adopt(out[0])

    @classmethod
    def load(cls, path):
        """Read vrc's 2D TF JSON from a file (vrc_tf2d_load)."""
        if not has("vrc_tf2d_load"):
            raise _missing("vrc_tf2d_load")
        out = ffi.new("vrc_tf2d **")
        check(lib.vrc_tf2d_load(out, _fspath(path)))
        return cls._adopt(out[0])

    @classmethod
    def parse(cls, text):
        """Parse vrc's 2D TF JSON text (vrc_tf2d_parse)."""
        if not has("vrc_tf2d_parse"):
            raise _missing("vrc_tf2d_parse")
        data = _text_bytes(text, "2D TF text")
        out = ffi.new("vrc_tf2d **")
        check(lib.vrc_tf2d_parse(out, data, len(data)))
        return cls._adopt(out[0])

    @property
    def table(self):
        """The straight RGBA table, shape (density_bins, magnitude_bins, 4)
        float32 (a copy)."""
        ax = ffi.new("vrc_tf2d_axes *")
        ptr = lib.vrc_tf2d_table(self._handle(), ax)
        w, h = int(ax.density_bins), int(ax.magnitude_bins)
        return np.frombuffer(ffi.buffer(ptr, w * h * 16), np.float32).reshape(w, h, 4).copy()

    @property
    def axes(self):
        """(domain, (lo, hi) of the density axis, magnitude_max, (density_bins, magnitude_bins))."""
        ax = ffi.new("vrc_tf2d_axes *")
        lib.vrc_tf2d_table(self._handle(), ax)
        return ("voxel" if ax.domain == lib.VRC_TF_DOMAIN_VOXEL else "relative",
                (float(ax.density_range[0]), float(ax.density_range[1])), float(ax.magnitude_max),
                (int(ax.density_bins), int(ax.magnitude_bins)))


def _text_bytes(text, what):
    """The bytes of a str (UTF-8) or bytes-like text; bytes(n) of an int
    would be n NUL bytes."""
    if isinstance(text, str):
        return text.encode("utf-8")
    if isinstance(text, (bytes, bytearray, memoryview)):
        return bytes(text)
    raise TypeError("%s must be str or bytes, not %s" % (what, type(text).__name__))


def _tf_name(name, preset):
    if name is not None and preset is not None and name != preset:
        raise ValueError("give the preset's name once (name=%r, preset=%r)" % (name, preset))
    return name if name is not None else preset


def _tf_load_options(format, entries, range_, preset, keep):
    opts = ffi.new("vrc_tf_load_options *")
    check(lib.vrc_tf_load_options_init(opts, lib.VRC_TF_LOAD_OPTIONS_VERSION))
    opts.format = _enum(_TF_FORMATS, format, "format")
    opts.entries = _int(entries, "entries", 0, 2**32 - 1)
    if range_ is not None:
        opts.range = _floats(range_, 2, "range")
    if preset is not None:
        if not isinstance(preset, str):
            raise TypeError("preset must be a str, not %s" % type(preset).__name__)
        s = ffi.new("char[]", preset.encode("utf-8"))
        keep.append(s)
        opts.preset = s
    return opts


# ---------------------------------------------------------------------------
# Images


class Image(_Handle):
    """A float RGBA image, premultiplied, row 0 at the top (vrc_image).

    ``Image(width, height)`` is cleared to transparent black. ``array`` is
    a writable (height, width, 4) float32 view of its pixels, without a
    copy; it keeps the image's memory alive on its own."""

    def __init__(self, width, height):
        out = ffi.new("vrc_image **")
        check(lib.vrc_image_create(out, _int(width, "width"), _int(height, "height")))
        self._set(out[0], lib.vrc_image_free)
        self._arr = None

    @classmethod
    def from_array(cls, array):
        """A new image holding a copy of an (H, W, 4) float32 array."""
        _check_rgba(array)
        img = cls(array.shape[1], array.shape[0])
        np.copyto(img.array, array)
        return img

    @property
    def width(self):
        return int(lib.vrc_image_width(self._handle()))

    @property
    def height(self):
        return int(lib.vrc_image_height(self._handle()))

    @property
    def shape(self):
        return (self.height, self.width, 4)

    @property
    def array(self):
        if self._arr is None:
            p = self._handle()
            h = int(lib.vrc_image_height(p))
            w = int(lib.vrc_image_width(p))
            self._arr = _view(p, lib.vrc_image_data(p), w * h * 16, np.float32, (h, w, 4), False)
        return self._arr

    def close(self):
        self._arr = None
        _Handle.close(self)

    def clear(self, rgba=None):
        """Set every pixel to the premultiplied colour (None = transparent)."""
        c = ffi.NULL if rgba is None else ffi.new("float[4]", _floats(rgba, 4, "rgba"))
        lib.vrc_image_clear(self._handle(), c)

    def to_rgba8(self, background=None):
        """8-bit RGBA (H, W, 4) uint8 (vrc_image_to_rgba8). With a straight
        RGB `background`, pixels are composited over it and come out
        opaque; without, the colour is un-premultiplied."""
        p = self._handle()
        h = int(lib.vrc_image_height(p))
        w = int(lib.vrc_image_width(p))
        out = np.empty((h, w, 4), dtype=np.uint8)
        check(lib.vrc_image_to_rgba8(p, ffi.from_buffer("uint8_t[]", out, require_writable=True),
                                     out.nbytes, _background3(background)))
        return out

    def write_png(self, path, background=None):
        """Write an 8-bit RGBA PNG (vrc_image_write_png), atomically."""
        check(lib.vrc_image_write_png(self._handle(), _fspath(path), _background3(background)))

    def encode_png(self, background=None, preset="default", zlib_level=0):
        """The image as 8-bit RGBA PNG bytes, in memory
        (vrc_image_encode_png_alloc; pixels as to_rgba8). preset "default"
        (zlib 6), "fast" (zlib 1, filter none: interactive frames) or
        "small" (zlib 9); zlib_level 1..9 overrides the preset's."""
        if not has("vrc_image_encode_png_alloc"):
            raise _missing("vrc_image_encode_png_alloc")
        opts = ffi.new("vrc_png_options *")
        check(lib.vrc_png_options_init(opts, lib.VRC_PNG_OPTIONS_VERSION))
        opts.preset = _enum(_PNG_PRESETS, preset, "preset")
        opts.zlib_level = _int(zlib_level, "zlib_level", 0, 9)
        out = ffi.new("uint8_t **")
        size = ffi.new("size_t *")
        check(lib.vrc_image_encode_png_alloc(self._handle(), _background3(background), opts, out, size))
        try:
            return bytes(ffi.buffer(out[0], size[0]))
        finally:
            lib.vrc_free(out[0])

    def write_exr(self, path, pixel_type="half", compression="zip"):
        """Write an OpenEXR RGBA file (vrc_image_write_exr), premultiplied.
        pixel_type "half" or "float"; compression "none", "rle", "zips",
        "zip" or "piz". Raises vrc.Unsupported in a build without OpenEXR."""
        if not has("vrc_image_write_exr"):
            raise _missing("vrc_image_write_exr")
        opts = ffi.new("vrc_exr_options *")
        check(lib.vrc_exr_options_init(opts, lib.VRC_EXR_OPTIONS_VERSION))
        opts.pixel_type = _enum(_EXR_PIXELS, pixel_type, "pixel_type")
        opts.compression = _enum(_EXR_COMPRESSIONS, compression, "compression")
        check(lib.vrc_image_write_exr(self._handle(), _fspath(path), opts))

    def __repr__(self):
        if self.closed:
            return "<vrc.Image closed>"
        return "<vrc.Image %dx%d>" % (self.width, self.height)


_PNG_PRESETS = {"default": 0, "fast": 1, "small": 2}
_EXR_PIXELS = {"default": 0, "half": 1, "float": 2}
_EXR_COMPRESSIONS = {"default": 0, "none": 1, "rle": 2, "zips": 3, "zip": 4, "piz": 5}


def write_exr(image, path, pixel_type="half", compression="zip"):
    """Write a vrc.Image or an (H, W, 4) float32 array as OpenEXR. See
    Image.write_exr."""
    _as_image(image).write_exr(path, pixel_type, compression)


def _background3(background):
    if background is None:
        return ffi.NULL
    return ffi.new("float[3]", _floats(background, 3, "background"))


def _check_rgba(array):
    if not isinstance(array, np.ndarray):
        raise TypeError("expected a numpy.ndarray of shape (H, W, 4), not %s"
                        % type(array).__name__)
    if array.dtype != np.float32:
        raise TypeError("expected float32 RGBA pixels, not %s" % array.dtype)
    if array.ndim != 3 or array.shape[2] != 4:
        raise ValueError("expected shape (H, W, 4), not %s" % (array.shape,))


def _as_image(image):
    if isinstance(image, Image):
        return image
    _check_rgba(image)
    return Image.from_array(image)


def write_png(image, path, background=None):
    """Write a vrc.Image or an (H, W, 4) float32 premultiplied RGBA array
    as an 8-bit RGBA PNG. See Image.write_png."""
    _as_image(image).write_png(path, background)


def encode_png(image, background=None, preset="default", zlib_level=0):
    """PNG bytes of a vrc.Image or an (H, W, 4) float32 array. See
    Image.encode_png."""
    return _as_image(image).encode_png(background, preset, zlib_level)


def to_rgba8(image, background=None):
    """Convert a vrc.Image or an (H, W, 4) float32 array to (H, W, 4) uint8.
    See Image.to_rgba8."""
    return _as_image(image).to_rgba8(background)


# ---------------------------------------------------------------------------
# Options structs


def _build_options(step, air_threshold, storage, encoding, lazy_shading, shading, threads,
                   max_bytes, cube_resolution, density_bits, progress, jitter=None):
    opts = ffi.new("vrc_build_options *")
    check(lib.vrc_build_options_init(opts, lib.VRC_BUILD_OPTIONS_VERSION))
    if step is not None:
        opts.step = _num(step, "step")
    if air_threshold is not None:
        opts.air_threshold = _num(air_threshold, "air_threshold")
    if storage is not None:
        opts.storage = _enum(_STORAGES, storage, "storage")
    if encoding is not None:
        opts.encoding = _enum(_ENCODINGS, encoding, "encoding")
    if lazy_shading:
        opts.flags |= lib.VRC_BUILD_LAZY_SHADING
    opts.shading = _shading_ptr(shading)
    if isinstance(threads, ThreadPool):
        raise TypeError("threads: a vrc.ThreadPool serves composites; a build takes a thread count")
    if threads is not None:
        opts.threads = _int(threads, "threads")
    if max_bytes is not None:
        opts.max_bytes = _int(max_bytes, "max_bytes", 0, 2**64 - 1)
    if cube_resolution is not None:
        opts.cube_resolution = _int(cube_resolution, "cube_resolution", 0, 2**32 - 1)
    if density_bits is not None:
        opts.density_bits = _int(density_bits, "density_bits", 0, 2**32 - 1)
    opts.progress = progress.cb
    if jitter is not None and jitter is not False:  # True: seed 1; an int: that seed
        opts.flags |= lib.VRC_BUILD_JITTER
        opts.jitter_seed = 1 if jitter is True else _int(jitter, "jitter", 0, 2**32 - 1)
    return opts


def _set_gradient_magnitude(opts, on):
    """vrc/gradient.h: store (or compute) each sample's gradient magnitude."""
    if on:
        if not has("vrc_tf2d_free"):
            raise _missing("gradient magnitude (vrc/gradient.h)")
        opts.flags |= lib.VRC_BUILD_GRADIENT_MAGNITUDE


_DEPTH_CONVENTIONS = {"buffer": 0, "distance": 1}


def _depth_array(depth, shape, writable, what):
    """A C-contiguous float32 (height, width) array for a depth image."""
    a = np.asarray(depth) if not writable else depth
    if not isinstance(a, np.ndarray) or a.dtype != np.float32 or a.shape != shape \
            or not a.flags["C_CONTIGUOUS"] or (writable and not a.flags["WRITEABLE"]):
        if writable:
            raise ValueError("%s must be a writable C-contiguous float32 array of shape %s" % (what, shape))
        a = np.ascontiguousarray(a, dtype=np.float32)
        if a.shape != shape:
            raise ValueError("%s must have shape %s, not %s" % (what, shape, a.shape))
    return a


def _set_depth_in(opts, depth, convention, bottom_up, shape, keep):
    """host.h depth in: rays stop at the host's depth."""
    if depth is None:
        return
    a = _depth_array(depth, shape, False, "depth")
    keep.append(a)
    opts.depth = ffi.cast("const float *", ffi.from_buffer(a))
    opts.depth_convention = _enum(_DEPTH_CONVENTIONS, convention, "depth_convention")
    opts.depth_flags = lib.VRC_DEPTH_BOTTOM_UP if bottom_up else 0


def _set_depth_out(opts, depth_out, convention, threshold, no_hit, shape, keep):
    """host.h depth out: where the opacity reaches the threshold."""
    if depth_out is None:
        return
    a = _depth_array(depth_out, shape, True, "depth_out")
    keep.append(a)
    opts.depth_out = ffi.cast("float *", ffi.from_buffer(a))
    opts.depth_convention = _enum(_DEPTH_CONVENTIONS, convention, "depth_convention")
    if threshold is not None:
        opts.depth_threshold = _num(threshold, "depth_threshold")
    if no_hit is not None:
        opts.depth_flags |= lib.VRC_DEPTH_NO_HIT_SET
        opts.depth_no_hit = _num(no_hit, "depth_no_hit")


class ThreadPool(_Handle):
    """Worker threads kept between composites (vrc_thread_pool): pass it
    as ``threads=`` to any composite (``cache.composite(tf, threads=pool)``,
    composite_state, composite_coarse, ...). Without one, each call starts
    its threads and joins them before it returns; a pool's workers instead
    wait, blocked and taking no CPU, from one call to the next, which saves
    some 60 to 90 µs a call on a small VM (a few per cent of a 512x512
    composite, more of a coarse pass). Images are the same bit for bit.
    `threads`: all the threads a call runs on, the calling one included
    (None/0 = vrc.default_threads()). A pool serves one call at a time; a
    call from another Python thread meanwhile starts threads of its own.
    The workers are joined when the pool is closed (``with`` or
    :meth:`close`) and no call uses it any more. In a child of fork(),
    which has none of its threads, composites given the parent's pool
    start their own and the child leaves the pool alone (vrc/thread_pool.h)."""

    def __init__(self, threads=None):
        if not has("vrc_thread_pool_create"):
            raise _missing("vrc_thread_pool_create")
        out = ffi.new("vrc_thread_pool **")
        check(lib.vrc_thread_pool_create(out, 0 if threads is None else _int(threads, "threads")))
        self._pid = os.getpid()
        # freeing a fork's copy would join threads the child does not have: it hung
        self._set(out[0], lambda p, pid=self._pid: lib.vrc_thread_pool_free(p) if os.getpid() == pid else None)

    def _here(self):
        """Whether this process made the pool (not a child of fork())."""
        return os.getpid() == self._pid

    @property
    def threads(self):
        """The pool's thread count, the caller's included."""
        return int(lib.vrc_thread_pool_threads(self._handle()))


def _composite_options(termination=None, background=None, threads=None, rect=None, tf2=None,
                       mix=None, mix_weight=None, shading=None, keep=None, pre_integrated=False):
    opts = ffi.new("vrc_composite_options *")
    check(lib.vrc_composite_options_init(opts, lib.VRC_COMPOSITE_OPTIONS_VERSION))
    if termination is not None:
        opts.termination = _num(termination, "termination")
    if background is not None:
        opts.background = _floats(background, 4, "background")
    # keep the owning handles: a pointer read back from opts owns nothing,
    # and the caller may close its object while C still uses the pointer
    if isinstance(threads, ThreadPool) and threads._here():
        keep.append(threads._handle())
        opts.pool = keep[-1]
    elif isinstance(threads, ThreadPool):
        opts.threads = threads.threads  # a fork's child: the pool's count, on threads of its own
    elif threads is not None:
        opts.threads = _int(threads, "threads")
    if rect is not None:
        opts.rect = _ints(rect, 4, "rect")
    if tf2 is not None:
        keep.append(_require(tf2, TransferFunction, "tf2"))
        opts.tf2 = keep[-1]
        if mix is None:
            mix = "post"
    if mix is not None:
        opts.mix = _enum(_MIXES, mix, "mix")
    if mix_weight is not None:
        opts.mix_weight = _num(mix_weight, "mix_weight")
    opts.shading = _shading_ptr(shading)
    keep.append(shading)
    if pre_integrated:
        opts.flags |= lib.VRC_COMPOSITE_PRE_INTEGRATED
    return opts


# ---------------------------------------------------------------------------
# Cache


@dataclass(frozen=True)
class CacheStats:
    """Figures about a cache (vrc_cache_stats)."""
    storage: object
    encoding: object
    flags: int
    width: int
    height: int
    density_bits: int
    cube_resolution: int
    rays: int
    samples: int
    runs: int
    bytes: int
    bytes_per_sample: float
    step: float
    build_ms: float
    #: voxel values of densities 0 and 1 (None from a library before 0.2)
    window: object = None

    def as_dict(self):
        from dataclasses import asdict
        return asdict(self)


@dataclass(frozen=True)
class RaySamples:
    """The stored samples of one ray (Cache.read_ray)."""
    index: np.ndarray
    density: np.ndarray
    record: np.ndarray

    def __len__(self):
        return len(self.index)


def _target_image(out, width, height):
    if out is None:
        return Image(width, height)
    if not isinstance(out, Image):
        raise TypeError("out must be a vrc.Image, not %s" % type(out).__name__)
    return out


class Cache(_Handle):
    """The samples of every ray of one view, uncoloured (vrc_cache). Build
    it once per view with :meth:`Cache.build`, then :meth:`composite` it on
    every transfer-function change. A built cache may be composited from
    many Python threads at once (the C call runs without the GIL)."""

    def __init__(self):
        raise TypeError("use vrc.Cache.build(volume, camera, ...)")

    @classmethod
    def build(cls, volume, camera, *, step=None, air_threshold=None, storage=None,
              encoding=None, lazy_shading=False, shading=None, threads=None, max_bytes=None,
              cube_resolution=None, density_bits=None, progress=None, depth=None,
              depth_convention="buffer", depth_bottom_up=False, jitter=None, gradient_magnitude=False):
        """Cast every ray of `camera` through `volume` once (vrc_cache_build).

        jitter: None/False (off), True (seed 1) or a seed in 0 .. 2^32 - 1:
        each ray's first sample moves by a per-pixel fraction of a step
        (VRC_BUILD_JITTER; see vrc.jitter_fraction). The cache keeps the seed.

        gradient_magnitude: store each sample's gradient magnitude (one byte
        more a sample; vrc/gradient.h), for gradient opacity and 2D TFs.

        depth: the host's (height, width) depth image (vrc/host.h): rays
        keep only the samples at or in front of it. depth_convention
        "buffer" (the depth buffer values of a Camera.from_matrices
        projection) or "distance" (world distance along each ray);
        depth_bottom_up: row 0 is the image's bottom (glReadPixels).

        step: sample distance in units of the smallest spacing (None = 1).
        air_threshold: densities at or below it are air (None = 0).
        storage: "preshade" (default), "reflection_cube" or "none".
        encoding: "plain" (default) or "packed".
        lazy_shading: shade samples on first composite (the cache then
        keeps the volume, and its NumPy array, alive).
        shading: a vrc.Shading (None = defaults). threads: 0/None = one per
        core. max_bytes: cache size limit (None = 8 GiB).
        density_bits: 8, 12 or 16 (None = by voxel type: 8 for uint8, 12
        for wider integers whose window spans at most 4095 values, else 16).
        progress: callable(fraction) called on this thread; a true return
        cancels (vrc.Cancelled); an exception raised in it cancels the build
        and is re-raised here."""
        v = _require(volume, Volume, "volume")
        c = _require(camera, Camera, "camera")
        prog = _Progress(progress)
        opts = _build_options(step, air_threshold, storage, encoding, lazy_shading, shading,
                              threads, max_bytes, cube_resolution, density_bits, prog, jitter)
        _set_gradient_magnitude(opts, gradient_magnitude)
        keep = []
        _set_depth_in(opts, depth, depth_convention, depth_bottom_up,
                      (int(lib.vrc_camera_height(c)), int(lib.vrc_camera_width(c))), keep)
        out = ffi.new("vrc_cache **")
        rc = lib.vrc_cache_build(out, v, c, opts)
        if rc >= 0 and prog.exc is not None:
            lib.vrc_cache_free(out[0])
        prog.finish(rc)
        self = cls._adopt(out[0])
        # A lazily shaded cache reads the volume's voxels later on: keep
        # borrowed NumPy memory alive as long as the cache.
        self._keep = volume._array if lazy_shading else None
        return self

    @property
    def jitter_seed(self):
        """The seed of a jittered build (vrc_cache_jitter_seed), else None."""
        if not self.stats.flags & lib.VRC_BUILD_JITTER:
            return None
        return int(lib.vrc_cache_jitter_seed(self._handle()))

    @property
    def width(self):
        return int(lib.vrc_cache_width(self._handle()))

    @property
    def height(self):
        return int(lib.vrc_cache_height(self._handle()))

    @property
    def shape(self):
        """(height, width, 4): the shape of its images."""
        p = self._handle()
        return (int(lib.vrc_cache_height(p)), int(lib.vrc_cache_width(p)), 4)

    @property
    def stats(self):
        """A CacheStats (vrc_cache_get_stats)."""
        s = ffi.new("vrc_cache_stats *")
        s.version = lib.VRC_CACHE_STATS_VERSION
        rc = lib.vrc_cache_get_stats(s, self._handle())
        if rc == lib.VRC_EVERSION:  # a 0.1 library: stats version 1, no window
            s.version = 1
            rc = lib.vrc_cache_get_stats(s, self._handle())
        check(rc)
        return CacheStats(
            window=(float(s.window[0]), float(s.window[1])) if s.version >= 2 else None,
            storage=_name_of(_STORAGES, s.storage), encoding=_name_of(_ENCODINGS, s.encoding),
            flags=int(s.flags), width=int(s.width), height=int(s.height),
            density_bits=int(s.density_bits), cube_resolution=int(s.cube_resolution),
            rays=int(s.rays), samples=int(s.samples), runs=int(s.runs), bytes=int(s.bytes),
            bytes_per_sample=float(s.bytes_per_sample), step=float(s.step),
            build_ms=float(s.build_ms))

    def composite(self, tf, *, termination=None, background=None, threads=None, rect=None,
                  tf2=None, mix=None, mix_weight=None, shading=None, out=None, depth_out=None,
                  depth_convention="buffer", depth_threshold=None, depth_no_hit=None,
                  pre_integrated=False):
        """Colour the cache through `tf` and composite (vrc_composite).
        pre_integrated: classify each pair of samples by the TF integrated
        between them (VRC_COMPOSITE_PRE_INTEGRATED: no rings at one sample
        per voxel; one TF, no depth_out).
        depth_out: a writable float32 (height, width) array that gets, per
        pixel, the depth where the opacity first reaches depth_threshold
        (None = 0.5), in depth_convention ("buffer" or "distance"), or the
        no-hit value (depth_no_hit; None = the far plane or inf).
        Returns the (height, width, 4) float32 premultiplied RGBA pixels as
        a NumPy array (the pixels of `out`, a vrc.Image of the cache's
        size, when given; else of a new image).

        termination: early-ray-termination opacity (None = 0.99).
        background: premultiplied RGBA behind the rays (None = none).
        threads: 0/None = vrc.default_threads(), or a vrc.ThreadPool to run on
        (its threads kept between calls). rect: (x, y, w, h), only that part
        is written. tf2 + mix ("post", "intermix_sum", "intermix_max") +
        mix_weight: a second TF. shading: for "reflection_cube" caches.
        tf may be a vrc.TF2D (vrc_composite_tf2d; the cache needs
        gradient_magnitude, and there is no mix or depth out)."""
        if isinstance(tf, TF2D):
            return self._composite_tf2d(tf, termination, background, threads, rect, shading, out)
        t = _require(tf, TransferFunction, "tf")
        p = self._handle()
        img = _target_image(out, int(lib.vrc_cache_width(p)), int(lib.vrc_cache_height(p)))
        ip = img._handle()
        keep = []
        opts = _composite_options(termination, background, threads, rect, tf2, mix, mix_weight,
                                  shading, keep, pre_integrated)
        _set_depth_out(opts, depth_out, depth_convention, depth_threshold, depth_no_hit,
                       self.shape[:2], keep)
        check(lib.vrc_composite(ip, p, t, opts))
        return img.array

    def _composite_tf2d(self, tf, termination, background, threads, rect, shading, out):
        if not has("vrc_composite_tf2d"):
            raise _missing("vrc_composite_tf2d")
        p = self._handle()
        img = _target_image(out, int(lib.vrc_cache_width(p)), int(lib.vrc_cache_height(p)))
        keep = []
        opts = _composite_options(termination, background, threads, rect, None, None, None, shading, keep)
        check(lib.vrc_composite_tf2d(img._handle(), p, tf._handle(), opts))
        return img.array

    @property
    def gradient_max(self):
        """The gradient magnitude of code 255 (density per world unit;
        vrc_cache_gradient_max), or None for a cache without magnitudes."""
        if not has("vrc_cache_gradient_max"):
            raise _missing("vrc_cache_gradient_max")
        g = ffi.new("double *")
        rc = lib.vrc_cache_gradient_max(self._handle(), g)
        if rc == lib.VRC_EMISMATCH:
            return None
        check(rc)
        return float(g[0])

    def read_gradient(self, x, y):
        """The gradient magnitude codes (uint8, code c = c * gradient_max /
        255) of the ray of pixel (x, y), in the order of read_ray
        (vrc_cache_read_ray_gm)."""
        if not has("vrc_cache_read_ray_gm"):
            raise _missing("vrc_cache_read_ray_gm")
        p = self._handle()
        xi, yi = _int(x, "x"), _int(y, "y")
        count = ffi.new("size_t *")
        while True:
            n = int(count[0])
            codes = np.empty(n, np.uint8)
            rc = lib.vrc_cache_read_ray_gm(p, xi, yi, ffi.NULL, ffi.NULL, ffi.NULL,
                                           ffi.from_buffer("uint8_t[]", codes, require_writable=True), n, count)
            if rc == lib.VRC_EBUFS and int(count[0]) > n:
                continue
            check(rc)
            return codes

    def composite_state(self, *, termination=None, background=None, threads=None, rect=None,
                        tf2=None, mix=None, mix_weight=None, shading=None):
        """A CompositeState over this cache (vrc_composite_state_create):
        ``img, changed = state.update(tf)`` then recomposites only the rays
        a TF edit touches. Options as :meth:`composite`, fixed for the
        state's life."""
        return CompositeState(self, termination=termination, background=background,
                              threads=threads, rect=rect, tf2=tf2, mix=mix,
                              mix_weight=mix_weight, shading=shading)

    def _progressive(self, function, tf, k, out, options):
        if not has(function):
            raise _missing(function)
        t = _require(tf, TransferFunction, "tf")
        p = self._handle()
        img = _target_image(out, int(lib.vrc_cache_width(p)), int(lib.vrc_cache_height(p)))
        keep = []
        opts = _composite_options(keep=keep, **options)
        check(getattr(lib, function)(img._handle(), p, t, _int(k, "k"), opts))
        return img

    def composite_coarse(self, tf, k=4, *, out=None, termination=None, background=None,
                         threads=None, rect=None, tf2=None, mix=None, mix_weight=None,
                         shading=None):
        """The coarse pass (vrc_composite_coarse): every k-th ray each way
        (k = 2 .. 16), the other pixels filled from the nearest. Returns the
        vrc.Image written (`out`, or a new one): pass it to
        :meth:`composite_refine` to complete it."""
        return self._progressive("vrc_composite_coarse", tf, k, out, dict(
            termination=termination, background=background, threads=threads, rect=rect, tf2=tf2,
            mix=mix, mix_weight=mix_weight, shading=shading))

    def composite_coarse_grid(self, tf, k=4, *, out=None, termination=None, background=None,
                              threads=None, rect=None, tf2=None, mix=None, mix_weight=None,
                              shading=None):
        """The coarse pass's rays only (vrc_composite_coarse_grid), for a host
        that scales the small image up itself: returns a (ceil(h / k),
        ceil(w / k), 4) float32 array (the pixels of `out`, a vrc.Image of
        that size, when given) whose pixel (j, i) is the ray (x + i k,
        y + j k) of `rect` (x, y, w, h; None = the whole image), equal to
        :meth:`composite`'s pixel there bit for bit:
        ``cache.composite_coarse_grid(tf, k)`` is ``cache.composite(tf)[::k,
        ::k]`` at 1/k^2 of the pixels. k = 2 .. 16; options as
        :meth:`composite`."""
        if not has("vrc_composite_coarse_grid"):
            raise _missing("vrc_composite_coarse_grid")
        t = _require(tf, TransferFunction, "tf")
        p = self._handle()
        kk = _int(k, "k")
        w, h = int(lib.vrc_cache_width(p)), int(lib.vrc_cache_height(p))
        if rect is not None:
            r = _ints(rect, 4, "rect")
            if r[2] > 0 and r[3] > 0:  # else C checks the rect (whole image or refused)
                w, h = r[2], r[3]
        # a k outside 2 .. 16 is refused by the C call, whatever the image
        img = _target_image(out, -(-w // kk), -(-h // kk)) if 2 <= kk <= 16 else _target_image(out, 1, 1)
        keep = []
        opts = _composite_options(termination, background, threads, rect, tf2, mix, mix_weight,
                                  shading, keep)
        check(lib.vrc_composite_coarse_grid(img._handle(), p, t, kk, opts))
        return img.array

    def composite_refine(self, tf, k=4, *, out, termination=None, background=None, threads=None,
                         rect=None, tf2=None, mix=None, mix_weight=None, shading=None):
        """Complete a coarse pass made with the same arguments into `out`
        (vrc_composite_refine): it then equals :meth:`composite`'s image, bit
        for bit. Returns `out`."""
        if not isinstance(out, Image):  # a new image holds no coarse pass to complete
            raise TypeError("out must be the vrc.Image of the coarse pass, not %s" % type(out).__name__)
        return self._progressive("vrc_composite_refine", tf, k, out, dict(
            termination=termination, background=background, threads=threads, rect=rect, tf2=tf2,
            mix=mix, mix_weight=mix_weight, shading=shading))

    @classmethod
    def build_coarse(cls, volume, camera, k=4, *, lazy_shading=True, **build_args):
        """A coarse cache of a new view (vrc_cache_build_coarse): the rays of
        `camera` at 1/k of its size (rounded up), for a first image while the
        camera moves; composite it with :meth:`composite_coarse_view`. Other
        arguments as :meth:`build` (lazy shading by default: cheaper)."""
        if not has("vrc_cache_build_coarse"):
            raise _missing("vrc_cache_build_coarse")
        v = _require(volume, Volume, "volume")
        c = _require(camera, Camera, "camera")
        args = dict(step=None, air_threshold=None, storage=None, encoding=None, shading=None,
                    threads=None, max_bytes=None, cube_resolution=None, density_bits=None)
        unknown = set(build_args) - set(args)
        if unknown:
            raise TypeError("build_coarse() got unexpected arguments: %s" % ", ".join(sorted(unknown)))
        args.update(build_args)
        prog = _Progress(None)
        opts = _build_options(args["step"], args["air_threshold"], args["storage"], args["encoding"],
                              lazy_shading, args["shading"], args["threads"], args["max_bytes"],
                              args["cube_resolution"], args["density_bits"], prog)
        out = ffi.new("vrc_cache **")
        rc = lib.vrc_cache_build_coarse(out, v, c, _int(k, "k"), opts)
        prog.finish(rc)
        self = cls._adopt(out[0])
        self._keep = volume._array if lazy_shading else None
        return self

    def composite_coarse_view(self, tf, k, width, height, *, out=None, termination=None,
                              background=None, threads=None, tf2=None, mix=None, mix_weight=None,
                              shading=None):
        """Composite this coarse cache (build_coarse with the same k) into a
        `width` x `height` image, each ray filling its k x k block
        (vrc_composite_coarse_view). Returns the vrc.Image (`out` or new)."""
        if not has("vrc_composite_coarse_view"):
            raise _missing("vrc_composite_coarse_view")
        t = _require(tf, TransferFunction, "tf")
        img = _target_image(out, _int(width, "width"), _int(height, "height"))
        keep = []
        opts = _composite_options(termination, background, threads, None, tf2, mix, mix_weight,
                                  shading, keep)
        check(lib.vrc_composite_coarse_view(img._handle(), self._handle(), t, _int(k, "k"), opts))
        return img

    def composite_to(self, buffer, tf, *, flip_y=False, straight_alpha=False, termination=None,
                     background=None, threads=None, rect=None, tf2=None, mix=None,
                     mix_weight=None, shading=None):
        """Composite straight into the caller's (height, width, 4) uint8 or
        float32 array (vrc_composite_to_buffer): its row stride is kept
        (a view of a larger array works), flip_y puts image row 0 last,
        straight_alpha divides colour by alpha. Returns `buffer`."""
        t = _require(tf, TransferFunction, "tf")
        if not isinstance(buffer, np.ndarray) or buffer.ndim != 3 or buffer.shape[2] != 4 \
                or buffer.dtype not in (np.uint8, np.float32) or not buffer.flags["WRITEABLE"] \
                or buffer.strides[2] != buffer.itemsize or buffer.strides[1] != 4 * buffer.itemsize \
                or buffer.strides[0] <= 0:
            raise ValueError("buffer must be a writable (height, width, 4) uint8 or float32 array "
                             "with contiguous rows")
        b = ffi.new("vrc_host_buffer *")
        check(lib.vrc_host_buffer_init(b, lib.VRC_HOST_BUFFER_VERSION))
        b.format = lib.VRC_BUFFER_RGBA8 if buffer.dtype == np.uint8 else lib.VRC_BUFFER_RGBA32F
        b.flags = (lib.VRC_BUFFER_FLIP_Y if flip_y else 0) | \
            (lib.VRC_BUFFER_STRAIGHT_ALPHA if straight_alpha else 0)
        b.height, b.width = int(buffer.shape[0]), int(buffer.shape[1])
        b.stride = int(buffer.strides[0])
        base = buffer.__array_interface__["data"][0]
        b.pixels = ffi.cast("void *", base)
        keep = [buffer]
        opts = _composite_options(termination, background, threads, rect, tf2, mix, mix_weight,
                                  shading, keep)
        check(lib.vrc_composite_to_buffer(b, self._handle(), t, opts))
        return buffer

    def pick(self, tf, x, y, *, threshold=None, tf2=None, mix=None):
        """The first sample of pixel (x, y)'s ray where the opacity through
        `tf` reaches `threshold` (None = 0.5), vrc_cache_pick: a dict with
        world (x, y, z), voxel_value, density, sample and distance, or None
        when it is never reached."""
        t = _require(tf, TransferFunction, "tf")
        keep = []
        opts = _composite_options(None, None, None, None, tf2, mix, None, None, keep)
        if threshold is not None:
            opts.depth_threshold = _num(threshold, "threshold")
        pk = ffi.new("vrc_pick *")
        pk.version = lib.VRC_PICK_VERSION
        check(lib.vrc_cache_pick(self._handle(), t, _int(x, "x"), _int(y, "y"), opts, pk))
        if not pk.hit:
            return None
        return {"world": tuple(pk.world), "voxel_value": float(pk.voxel_value),
                "density": int(pk.density), "sample": int(pk.sample),
                "distance": float(pk.distance)}

    def _count(self, function, tf, termination, threads, rect, tf2, mix, mix_weight, shading):
        """Call vrc_composite_count_<what>(out, cache, tf, opts)."""
        if not has(function):
            raise _missing(function)
        t = _require(tf, TransferFunction, "tf")
        keep = []
        opts = _composite_options(termination, None, threads, rect, tf2, mix, mix_weight,
                                  shading, keep)
        n = ffi.new("uint64_t *")
        check(getattr(lib, function)(n, self._handle(), t, opts))
        return int(n[0])

    def count_samples(self, tf, *, termination=None, threads=None, rect=None, tf2=None,
                      mix=None, mix_weight=None, shading=None):
        """The stored samples a composite with these arguments reads
        (vrc_composite_count_samples)."""
        return self._count("vrc_composite_count_samples", tf, termination, threads, rect, tf2,
                           mix, mix_weight, shading)

    def count_bytes(self, tf, *, termination=None, threads=None, rect=None, tf2=None,
                    mix=None, mix_weight=None, shading=None):
        """The bytes a composite with these arguments reads from the cache:
        offsets, segment ranges, the densities it visits and the records it
        composites (vrc_composite_count_bytes)."""
        return self._count("vrc_composite_count_bytes", tf, termination, threads, rect, tf2,
                           mix, mix_weight, shading)

    @property
    def stream_bytes(self):
        """(bytes per visited sample, bytes per ray) a composite reads
        (vrc_cache_stream_bytes)."""
        if not has("vrc_cache_stream_bytes"):
            raise _missing("vrc_cache_stream_bytes")
        a = ffi.new("double *")
        b = ffi.new("double *")
        lib.vrc_cache_stream_bytes(self._handle(), a, b)
        return (float(a[0]), float(b[0]))

    @property
    def record_bytes(self):
        """Bytes of one sample's shading record (vrc_cache_record_bytes):
        2 for preshade (diffuse, specular), 2 for reflection_cube, 0 for none."""
        if not has("vrc_cache_record_bytes"):
            raise _missing("vrc_cache_record_bytes")
        return int(lib.vrc_cache_record_bytes(self._handle()))

    def read_ray(self, x, y):
        """The stored samples of the ray of pixel (x, y), front to back
        (vrc_cache_read_ray, vrc_cache_read_ray16): a RaySamples of NumPy
        arrays `index` (uint32, the sample's position along the ray in
        steps), `density` (the quantized level: uint8 for an 8-bit cache,
        uint16 for 12 and 16 bits) and `record` (uint8, shape (n,
        record_bytes))."""
        if not has("vrc_cache_read_ray"):
            raise _missing("vrc_cache_read_ray")
        p = self._handle()
        xi, yi = _int(x, "x"), _int(y, "y")
        rb = int(lib.vrc_cache_record_bytes(p))
        wide = self.stats.density_bits > 8
        if wide and not has("vrc_cache_read_ray16"):
            raise _missing("vrc_cache_read_ray16")
        read, dtype, ctype = ((lib.vrc_cache_read_ray16, np.uint16, "uint16_t[]") if wide else
                              (lib.vrc_cache_read_ray, np.uint8, "uint8_t[]"))
        count = ffi.new("size_t *")
        while True:
            n = int(count[0])
            index = np.empty(n, np.uint32)
            density = np.empty(n, dtype)
            record = np.empty((n, rb), np.uint8)
            rc = read(
                p, xi, yi,
                ffi.from_buffer("uint32_t[]", index, require_writable=True),
                ffi.from_buffer(ctype, density, require_writable=True),
                ffi.from_buffer("uint8_t[]", record, require_writable=True) if rb else ffi.NULL,
                n, count)
            if rc == lib.VRC_EBUFS and int(count[0]) > n:
                continue  # now we know the count: read again with room for it
            check(rc)
            return RaySamples(index, density, record)

    # -- files -------------------------------------------------------------

    def save(self, path):
        """Write the cache to `path` atomically (vrc_cache_save)."""
        if not has("vrc_cache_save"):
            raise _missing("vrc_cache_save")
        opts = ffi.new("vrc_cache_save_options *")
        check(lib.vrc_cache_save_options_init(opts, lib.VRC_CACHE_SAVE_OPTIONS_VERSION))
        check(lib.vrc_cache_save(self._handle(), _fspath(path), opts))

    @staticmethod
    def _load_options(mmap, verify_checksums, max_bytes):
        opts = ffi.new("vrc_cache_load_options *")
        check(lib.vrc_cache_load_options_init(opts, lib.VRC_CACHE_LOAD_OPTIONS_VERSION))
        if not mmap:
            opts.flags |= lib.VRC_CACHE_LOAD_NO_MMAP
        if not verify_checksums:
            opts.flags |= lib.VRC_CACHE_LOAD_SKIP_CHECKSUMS
        if max_bytes is not None:
            opts.max_bytes = _int(max_bytes, "max_bytes", 0, 2**64 - 1)
        return opts

    @classmethod
    def _adopt(cls, ptr):
        self = cls.__new__(cls)
        self._set(ptr, lib.vrc_cache_free)
        self._keep = None
        return self

    @classmethod
    def load(cls, path, *, mmap=True, verify_checksums=True, max_bytes=None):
        """Load a cache saved by save() (vrc_cache_load). With mmap (the
        default) the file is mapped and must not change while the cache
        lives; mmap=False copies it."""
        if not has("vrc_cache_load"):
            raise _missing("vrc_cache_load")
        opts = cls._load_options(mmap, verify_checksums, max_bytes)
        out = ffi.new("vrc_cache **")
        check(lib.vrc_cache_load(out, _fspath(path), opts))
        return cls._adopt(out[0])

    @classmethod
    def load_memory(cls, data, *, verify_checksums=True, max_bytes=None):
        """Load a cache from the bytes of a cache file
        (vrc_cache_load_memory; the cache copies what it needs)."""
        if not has("vrc_cache_load_memory"):
            raise _missing("vrc_cache_load_memory")
        opts = cls._load_options(False, verify_checksums, max_bytes)
        buf = ffi.from_buffer(data)
        out = ffi.new("vrc_cache **")
        check(lib.vrc_cache_load_memory(out, buf, len(buf), opts))
        return cls._adopt(out[0])

    def export_deep_exr(self, tf, path, *, termination=None, rect=None):
        """Write the classified samples of every ray as a deep OpenEXR file
        (vrc_export_deep_exr)."""
        if not has("vrc_export_deep_exr"):
            raise _missing("vrc_export_deep_exr")
        t = _require(tf, TransferFunction, "tf")
        keep = []
        opts = _composite_options(termination, None, None, rect, None, None, None, None, keep)
        check(lib.vrc_export_deep_exr(self._handle(), t, _fspath(path), opts))

    def __repr__(self):
        if self.closed:
            return "<vrc.Cache closed>"
        s = self.stats
        return "<vrc.Cache %dx%d %s samples=%d bytes=%d>" % (s.width, s.height, s.storage,
                                                            s.samples, s.bytes)


class CompositeState(_Handle):
    """The last composite of a cache, to recomposite only what a TF edit
    changes (vrc_composite_state). It owns its image::

        state = cache.composite_state()
        img, changed = state.update(tf)      # the first: every ray
        img, changed = state.update(edited)  # only the rays the edit touches

    `img` is the (H, W, 4) float32 view of :attr:`image`, equal bit for
    bit to ``cache.composite(edited)``; `changed` counts the rays
    composited. The state keeps its cache alive. It serves one call at a
    time: a call from another thread waits for the one running."""

    def __init__(self, cache, **options):
        if not has("vrc_composite_state_create"):
            raise _missing("vrc_composite_state_create")
        self._cache = _require(cache, Cache, "cache")
        self._keep = []
        opts = _composite_options(keep=self._keep, **options)
        out = ffi.new("vrc_composite_state **")
        check(lib.vrc_composite_state_create(out, cache._handle(), opts))
        self._set(out[0], lib.vrc_composite_state_free)
        self._opts = opts  # its tf2 and shading pointers must stay valid
        self.image = Image(cache.width, cache.height)
        # C allows one thread at a time per state; two at once corrupt its heap
        self._lock = threading.Lock()

    def update(self, tf):
        """Composite `tf` (vrc_composite_state_update): returns (pixels,
        rays composited)."""
        t = _require(tf, TransferFunction, "tf")
        n = ffi.new("uint64_t *")
        with self._lock:
            check(lib.vrc_composite_state_update(self._handle(), self.image._handle(), t, n))
        return self.image.array, int(n[0])

    def update_coarse(self, tf, k=4):
        """The coarse pass of `tf` at k (vrc_composite_state_update_coarse),
        for a drag's frames: after the first whole pass at k, only the grid
        rays the edit touches are composited again and only their blocks
        written; the image equals ``cache.composite_coarse(tf, k)``'s bit
        for bit. The next :meth:`update` composites every ray. Returns
        (pixels, rays composited)."""
        if not has("vrc_composite_state_update_coarse"):
            raise _missing("vrc_composite_state_update_coarse")
        t = _require(tf, TransferFunction, "tf")
        n = ffi.new("uint64_t *")
        with self._lock:
            check(lib.vrc_composite_state_update_coarse(self._handle(), self.image._handle(), t, _int(k, "k"), n))
        return self.image.array, int(n[0])

    def reset(self):
        """Forget the last image: the next update composites every ray
        (after writing into :attr:`image` yourself)."""
        with self._lock:
            lib.vrc_composite_state_reset(self._handle())


def render_direct(volume, camera, tf, *, step=None, air_threshold=None, storage=None,
                  encoding=None, lazy_shading=False, shading=None, threads=None, max_bytes=None,
                  cube_resolution=None, density_bits=None, progress=None, termination=None,
                  background=None, rect=None, tf2=None, mix=None, mix_weight=None,
                  composite_shading=None, out=None, depth=None, depth_out=None,
                  depth_convention="buffer", depth_bottom_up=False, depth_threshold=None,
                  depth_no_hit=None, jitter=None, pre_integrated=False,
                  gradient_magnitude=False):
    """The baseline raycaster (vrc_render_direct): the image that
    Cache.build(volume, camera, **build options).composite(tf, **composite
    options) gives, with no cache. Build options as Cache.build; composite
    options as Cache.composite (its `shading` is `composite_shading` here).
    Returns (height, width, 4) float32. tf may be a vrc.TF2D
    (vrc_render_direct_tf2d); it and gradient opacity need
    gradient_magnitude=True, as the cache would."""
    v = _require(volume, Volume, "volume")
    c = _require(camera, Camera, "camera")
    t = tf._handle() if isinstance(tf, TF2D) else _require(tf, TransferFunction, "tf")
    prog = _Progress(progress)
    # a pool runs the render (its composite options); the build options take its count
    bopts = _build_options(step, air_threshold, storage, encoding, lazy_shading, shading,
                           threads.threads if isinstance(threads, ThreadPool) else threads, max_bytes,
                           cube_resolution, density_bits, prog, jitter)
    _set_gradient_magnitude(bopts, gradient_magnitude)
    keep = []
    copts = _composite_options(termination, background, threads, rect, tf2, mix, mix_weight,
                               composite_shading, keep, pre_integrated)
    shape = (int(lib.vrc_camera_height(c)), int(lib.vrc_camera_width(c)))
    _set_depth_in(bopts, depth, depth_convention, depth_bottom_up, shape, keep)
    _set_depth_out(copts, depth_out, depth_convention, depth_threshold, depth_no_hit, shape, keep)
    img = _target_image(out, int(lib.vrc_camera_width(c)), int(lib.vrc_camera_height(c)))
    if isinstance(tf, TF2D):
        if not has("vrc_render_direct_tf2d"):
            raise _missing("vrc_render_direct_tf2d")
        prog.finish(lib.vrc_render_direct_tf2d(img._handle(), v, c, t, bopts, copts))
    else:
        prog.finish(lib.vrc_render_direct(img._handle(), v, c, t, bopts, copts))
    return img.array


def jitter_fraction(seed, x, y):
    """The fraction of a step by which a jittered build (jitter=seed) moves
    the first sample of pixel (x, y) (vrc_jitter_fraction), in [0, 1)."""
    return float(lib.vrc_jitter_fraction(_int(seed, "seed", 0, 2**32 - 1), _int(x, "x"), _int(y, "y")))


__all__ = ["Volume", "Camera", "Shading", "TransferFunction", "TF2D", "Image", "Cache", "CacheStats",
           "RaySamples", "render_direct", "write_png", "write_exr", "to_rgba8", "jitter_fraction"]


# ---------------------------------------------------------------------------
# vrc/distributed.h: tiles, bricks, partial images (vrc.distributed uses them)


def _camera_crop(self, rect):
    """A camera of rect's size (x, y, width, height in this camera's
    pixels) whose pixel (x, y) has exactly this camera's ray of pixel
    (rect x + x, rect y + y) (vrc_camera_crop): a Cache built with it holds
    one tile of the view."""
    if not has("vrc_camera_crop"):
        raise _missing("vrc_camera_crop")
    out = ffi.new("vrc_camera **")
    check(lib.vrc_camera_crop(out, self._handle(), _ints(rect, 4, "rect")))
    return Camera._adopt(out[0])


def _camera_crop_rect(self):
    """(x, y, width, height) of a crop in its whole view, or None."""
    r = ffi.new("int32_t[4]")
    if not has("vrc_camera_crop_rect") or not lib.vrc_camera_crop_rect(self._handle(), r, ffi.NULL):
        return None
    return tuple(int(v) for v in r)


Camera.crop = _camera_crop
Camera.crop_rect = property(_camera_crop_rect)


def _volume_set_region(self, whole_dims, offset, box_lo, box_hi):
    """Make this volume the brick [box_lo, box_hi) of a whole of whole_dims
    voxels, its voxel (0, 0, 0) at the whole's `offset`
    (vrc_volume_set_region). All four in x, y, z order (the reverse of the
    array's axes); the voxels must cover the box plus one voxel each side
    (clipped to the whole). Its builds then store exactly the whole's
    samples that lie in the box."""
    if not has("vrc_volume_set_region"):
        raise _missing("vrc_volume_set_region")
    r = ffi.new("vrc_volume_region *")
    check(lib.vrc_volume_region_init(r, lib.VRC_VOLUME_REGION_VERSION))
    r.whole_dims = _ints(whole_dims, 3, "whole_dims")
    r.offset = _ints(offset, 3, "offset")
    r.box_lo = _ints(box_lo, 3, "box_lo")
    r.box_hi = _ints(box_hi, 3, "box_hi")
    check(lib.vrc_volume_set_region(self._handle(), r))


Volume.set_region = _volume_set_region


def _volume_gradient_max(self):
    """The gmax gradient magnitudes are quantized with (density per world
    unit; vrc_volume_gradient_max): the largest at the voxels, or at a
    brick's box, or the one set with set_gradient_max."""
    g = ffi.new("double *")
    check(lib.vrc_volume_gradient_max(self._handle(), g))
    return float(g[0])


def _volume_set_gradient_max(self, gmax):
    """Quantize this volume's gradient magnitudes with gmax
    (vrc_volume_set_gradient_max): a brick needs the whole's, the largest
    of its bricks' gradient_max, before a build with gradient_magnitude."""
    if not has("vrc_volume_set_gradient_max"):
        raise _missing("vrc_volume_set_gradient_max")
    check(lib.vrc_volume_set_gradient_max(self._handle(), float(gmax)))


Volume.gradient_max = property(_volume_gradient_max)
Volume.set_gradient_max = _volume_set_gradient_max


def brick_entry(volume, camera, *, step=None, air_threshold=None, density_bits=None):
    """Per pixel of `camera`, the world distance of the ray's first sample
    in the brick `volume` (vrc_brick_entry), inf where the ray has none:
    an (H, W) float64 array. Sampling options as Cache.build."""
    v = _require(volume, Volume, "volume")
    c = _require(camera, Camera, "camera")
    opts = _build_options(step, air_threshold, None, None, False, None, None, None, None,
                          density_bits, _Progress(None))
    out = np.empty((int(lib.vrc_camera_height(c)), int(lib.vrc_camera_width(c))), dtype=np.float64)
    check(lib.vrc_brick_entry(ffi.cast("double *", ffi.from_buffer(out)), 0, v, c, opts))
    return out


def merge_partials(partials, entries, background=None):
    """Composite bricks' partial images (vrc.Image or (H, W, 4) float32,
    premultiplied, made with termination above 1) front to back per pixel in increasing
    order of their entries ((H, W) float64 each; inf = the ray misses the
    brick) (vrc_partials_merge). Returns a new (H, W, 4) float32 array."""
    if len(partials) != len(entries) or not partials:
        raise ValueError("merge_partials needs as many entries as partial images, at least one")
    images = [p if isinstance(p, Image) else Image.from_array(np.ascontiguousarray(p, dtype=np.float32))
              for p in partials]
    ents = [np.ascontiguousarray(e, dtype=np.float64) for e in entries]
    for e, img in zip(ents, images):
        if e.shape != img.shape[:2]:
            raise ValueError("entries of shape %s for a partial of shape %s" % (e.shape, img.shape))
    out = Image(images[0].width, images[0].height)
    parts = ffi.new("vrc_image *[]", [i._handle() for i in images])
    eps = ffi.new("double *[]", [ffi.cast("double *", ffi.from_buffer(e)) for e in ents])
    bg = ffi.NULL if background is None else _floats(background, 4, "background")
    check(lib.vrc_partials_merge(out._handle(), parts, eps, len(images), bg))
    return out.array
