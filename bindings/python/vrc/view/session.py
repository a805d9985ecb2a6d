"""The viewer's model: a volume, its histogram, the caches of the current
view and the one place that turns an editor state into a PNG frame.

An editor state is plain JSON, the same for the browser page and the
Jupyter widget::

    tf    = {"range": [lo, hi], "points": [[x, opacity, "#rrggbb"], ...]}
    view  = {"azimuth": deg, "elevation": deg, "zoom": z, "roll": deg}
    light = [azimuth, elevation] in degrees (reflection-cube caches) or None

x is in voxel values; the editor's axis is the volume's window.
"""

import base64
import os
import threading
import time

import numpy as np

import vrc
from vrc import tf_io

#: numpy dtype names -> the raw_type names of vrc.Volume.load
RAW_TYPES = ("u8", "i8", "u16", "i16", "u32", "i32", "f32", "f64")


def load_volume(path=None, *, raw_type=None, raw_dims=None, spacing=None, raw_endian=None,
                raw_header_bytes=0, phantom_size=128):
    """A vrc.Volume from any file vrc reads (NRRD, MetaImage, raw with
    raw_type and raw_dims), or the built-in Shepp-Logan phantom when path is
    None."""
    if path is None:
        return vrc.Volume.phantom("shepp_logan", phantom_size)
    return vrc.Volume.load(os.fspath(path), raw_type=raw_type, raw_dims=raw_dims, spacing=spacing,
                           raw_endian=raw_endian, raw_header_bytes=raw_header_bytes)


def _hex(rgb):
    return "#%02x%02x%02x" % tuple(int(round(min(max(c, 0.0), 1.0) * 255)) for c in rgb)


def _rgb(hexcolor):
    s = str(hexcolor).lstrip("#")
    if len(s) != 6:
        raise ValueError("colour %r is not #rrggbb" % (hexcolor,))
    return tuple(int(s[i:i + 2], 16) / 255.0 for i in (0, 2, 4))


def _simplify(xs, values, tolerance, max_points):
    """Indices of a piecewise-linear subset of the curve (xs, values[n, k])
    within `tolerance` of it in every channel (Douglas-Peucker)."""
    n = len(xs)
    keep = {0, n - 1}
    stack = [(0, n - 1)]
    t = (xs - xs[0]) / max(xs[-1] - xs[0], 1e-300)
    while stack and len(keep) < max_points:
        i, j = stack.pop()
        if j - i < 2:
            continue
        w = (t[i + 1:j] - t[i]) / max(t[j] - t[i], 1e-300)
        line = values[i] + w[:, None] * (values[j] - values[i])
        err = np.abs(values[i + 1:j] - line).max(axis=1)
        k = int(np.argmax(err))
        if err[k] > tolerance:
            m = i + 1 + k
            keep.add(m)
            stack += [(i, m), (m, j)]
    return sorted(keep)


class Session:
    """One volume in the viewer: histogram, presets, TF conversions and
    frames. render() takes a lock, so pages open at once (each with its
    Controller) share the caches one frame at a time; the other calls touch
    no cache."""

    def __init__(self, volume, *, size=512, coarse_factor=4, storage="preshade", threads=None,
                 view=None, tf=None, tf_drag="grid", coarse_step=2.0, air_threshold=None):
        if tf_drag not in ("grid", "full"):
            raise ValueError("tf_drag is 'grid' or 'full', not %r" % (tf_drag,))
        # both caches leave out the samples at or below this density (a
        # fraction of the window, as Cache.build's; None: 0): a CT's air
        # noise then costs no composite, and the TF there shows nothing
        if air_threshold is not None:
            air_threshold = float(air_threshold)
            if not 0.0 <= air_threshold < 1.0:
                raise ValueError("air_threshold is a density in [0, 1), not %r" % (air_threshold,))
        self.air_threshold = air_threshold
        coarse_step = float(coarse_step)
        if not 1.0 / 64 <= coarse_step <= 64.0:
            raise ValueError("coarse_step is a sample distance in voxels, 1/64 to 64, not %r" % (coarse_step,))
        # an orbit's coarse cache samples every coarse_step voxels (its rays
        # lie some voxels apart anyway): as VTK lengthens its sample distance
        # while the user interacts; the full cache samples every voxel
        self.coarse_step = coarse_step
        self.volume = volume
        self.size = int(size)
        self.coarse_factor = int(coarse_factor)
        # a side of 0 would be the camera's default (512), not what the page draws
        if not 1 <= self.size <= 16384 or self.coarse_factor < 1:
            raise ValueError("size is 1 to 16384 pixels and coarse_factor at least 1, not %r and %r"
                             % (size, coarse_factor))
        self.coarse_size = max(16, self.size // self.coarse_factor)
        # a TF drag's frames: every k-th ray of the full view's cache ("grid"),
        # or every ray ("full"); the release is always a full frame
        grid_ok = 2 <= self.coarse_factor <= 16 and vrc.has_function("vrc_composite_coarse_grid")
        self.tf_drag = tf_drag if grid_ok else "full"
        self.storage = storage
        self.threads = threads
        lo, hi = volume.window
        self.window = (float(lo), float(hi if hi > lo else lo + 1))
        self.view = dict({"azimuth": 30.0, "elevation": 20.0, "zoom": 1.0, "roll": 0.0}, **(view or {}))
        self._caches = {}  # quality -> (view key, vrc.Cache)
        self._tf_key = None
        self._tf = None
        self._image = {}
        self._state = None  # (full cache, its vrc.CompositeState)
        # frame after frame on threads kept between composites (render()
        # holds the lock, so one call uses them at a time)
        self._pool = vrc.ThreadPool(threads) if vrc.has_function("vrc_thread_pool_create") else threads
        self._lock = threading.Lock()
        self.tf = tf if tf is not None else self.preset_state("grayscale")

    # -- describing the volume ---------------------------------------------

    def histogram(self, bins=256):
        """{"range": [lo, hi], "counts": [...]}: voxel counts over the window
        in voxel units."""
        arr = self.volume.array
        counts, _ = np.histogram(arr, bins=bins, range=self.window)
        return {"range": list(self.window), "counts": [int(c) for c in counts]}

    def init_message(self):
        return {"type": "init", "histogram": self.histogram(), "presets": vrc.TransferFunction.presets(),
                "tf": self.tf, "view": self.view, "storage": self.storage, "size": self.size,
                "coarse_size": self.coarse_size,
                "light": self.default_light(),
                "volume": {"dims": list(self.volume.dims), "dtype": str(self.volume.dtype),
                           "window": list(self.window), "air_threshold": self.air_threshold}}

    def default_light(self):
        """[azimuth, elevation] of the light for reflection-cube caches, whose
        light can change without a rebuild; None otherwise (a headlight)."""
        return [45.0, 30.0] if self.storage == "reflection_cube" else None

    # -- transfer functions ------------------------------------------------

    def state_from_tf(self, tf, samples=256, tolerance=1.5 / 255, max_points=48):
        """Editor points approximating a vrc.TransferFunction over the
        window: the TF is evaluated at `samples` voxel values as a composite
        places it (its domain respected), then simplified."""
        lo, hi = self.window
        xs = np.linspace(lo, hi, samples)
        table = tf.table
        kind, (a, b) = tf.domain
        if kind == "voxel":
            t = (xs - a) / (b - a) if b > a else (xs >= a).astype(float)
        else:
            t = (xs - lo) / (hi - lo)
        idx = np.floor(np.clip(t, 0.0, 1.0) * (len(table) - 1) + 0.5).astype(int)
        values = table[idx].astype(np.float64)
        keep = _simplify(xs, values, tolerance, max_points)
        pts = [[float(xs[i]), round(float(values[i, 3]), 4), _hex(values[i, :3])] for i in keep]
        return {"range": [lo, hi], "points": pts}

    def preset_state(self, name):
        return self.state_from_tf(vrc.TransferFunction.preset(name))

    def state_from_file(self, name, data):
        """Editor points of a TF file's bytes (any format vrc reads; the
        file name's extension picks .vp and friends)."""
        if isinstance(data, str):
            data = base64.b64decode(data)
        fmt = "auto"
        lname = (name or "").lower()
        if lname.endswith(".vp.json"):
            fmt = "slicer_json"
        elif lname.endswith(".vp"):
            fmt = "slicer"
        elif lname.endswith(".tfi"):
            fmt = "voreen"
        elif lname.endswith(".itf"):
            fmt = "inviwo"
        return self.state_from_tf(vrc.TransferFunction.parse(data, format=fmt))

    @staticmethod
    def points(state):
        """[(x, opacity, (r, g, b))] of an editor state, checked and sorted."""
        pts = []
        for p in state["points"]:
            x, a, c = p
            x, a = float(x), float(a)
            if not np.isfinite(x) or not 0.0 <= a <= 1.0:
                raise ValueError("bad TF point %r" % (p,))
            pts.append((x, a, _rgb(c)))
        if len(pts) < 1:
            raise ValueError("a TF needs at least one point")
        return sorted(pts, key=lambda p: p[0])

    def tf_from_state(self, state, entries=1024):
        """The vrc.TransferFunction of an editor state: the points over the
        window, in voxel values."""
        lo, hi = self.window
        pts = self.points(state)
        t = [min(max((x - lo) / (hi - lo), 0.0), 1.0) for x, _, _ in pts]
        color = [(ti,) + rgb for ti, (_, _, rgb) in zip(t, pts)]
        opacity = [(ti, a) for ti, (_, a, _) in zip(t, pts)]
        return vrc.TransferFunction.from_points(color=color, opacity=opacity,
                                                entries=entries).with_range(lo, hi)

    def save_tf(self, state, fmt, name="vrc-view"):
        """{"type": "file", ...}: the TF as text in `fmt` (tf_io.FORMATS)."""
        text, suffix, mime = tf_io.write(self.points(state), fmt, name=name)
        return {"type": "file", "name": name + suffix, "mime": mime, "text": text}

    # -- frames ------------------------------------------------------------

    @staticmethod
    def _view_key(view):
        return (round(float(view["azimuth"]), 4), round(float(view["elevation"]), 4),
                round(float(view.get("zoom", 1.0)), 4), round(float(view.get("roll", 0.0)), 4))

    def _has_cache(self, view, quality):
        have = self._caches.get(quality)
        return have is not None and have[0] == self._view_key(view)

    def _cache(self, view, quality, progress):
        key = self._view_key(view)
        have = self._caches.get(quality)
        if self._has_cache(view, quality):
            return have[1], 0.0
        width = self.size if quality == "full" else self.coarse_size
        cam = vrc.Camera.orbit(self.volume, key[0], key[1], key[2], width=width, roll=key[3])
        t0 = time.perf_counter()
        cache = vrc.Cache.build(self.volume, cam, storage=self.storage, threads=self.threads,
                                air_threshold=self.air_threshold, lazy_shading=(quality != "full"),
                                step=None if quality == "full" else self.coarse_step,
                                progress=progress if quality == "full" else None)
        build_ms = (time.perf_counter() - t0) * 1e3
        if have is not None:
            if self._state is not None and self._state[0] is have[1]:
                self._state[1].close()  # before its cache goes
                self._state = None
            have[1].close()
        self._caches[quality] = (key, cache)
        return cache, build_ms

    def _image_of(self, width, height):
        """The session's image of that size, made once."""
        img = self._image.get((width, height))
        if img is None:
            img = self._image[(width, height)] = vrc.Image(width, height)
        return img

    def render(self, tf, view, light=None, quality="full", progress=None, png_preset="fast"):
        """Composite the cache of `view` through the editor state `tf` and
        encode a PNG. Returns (png bytes, meta dict with the times in ms).
        The one place a TF becomes an image. quality:

        - "full": the full cache (built when the view changed); a TF edit
          recomposites only the rays it touches (a composite state);
        - "coarse" (an orbit's drag): a lazily shaded cache at coarse_size,
          sampled every coarse_step voxels (opacity corrected for it);
        - "grid" (a TF drag's frames): every coarse_factor-th ray each way
          of the full cache, an image of size / coarse_factor (rounded up)
          a side equal to the full frame's pixels there
          (vrc_composite_coarse_grid), at about a tenth of its composite and
          encode time. The composite state is left as it was, so the
          release's full frame recomposites only what the whole drag
          changed. With tf_drag "full", a "full" frame instead; while the
          full cache of `view` is still to be built and the coarse one is
          there (just after an orbit), a "coarse" one."""
        with self._lock:
            return self._render(tf, view, light, quality, progress, png_preset)

    def _render(self, tf, view, light, quality, progress, png_preset):
        if quality == "grid":
            if self.tf_drag != "grid":
                quality = "full"
            elif not self._has_cache(view, "full") and self._has_cache(view, "coarse"):
                quality = "coarse"  # just after an orbit: no full build inside a drag
        cache, build_ms = self._cache(view, "full" if quality == "grid" else quality, progress)
        key = repr(tf)
        if key != self._tf_key:
            self._tf, self._tf_key = self.tf_from_state(tf), key
        shading = None
        if light is not None and self.storage == "reflection_cube":
            az, el = np.radians(float(light[0])), np.radians(float(light[1]))
            shading = vrc.Shading(light_direction=(np.cos(el) * np.sin(az), -np.cos(el) * np.cos(az), np.sin(el)))
        t0 = time.perf_counter()
        rays = None
        if quality == "grid":
            k = self.coarse_factor
            img = self._image_of(-(-cache.width // k), -(-cache.height // k))
            cache.composite_coarse_grid(self._tf, k, out=img, threads=self._pool, shading=shading)
        elif quality == "full" and shading is None and vrc.has_function("vrc_composite_state_create"):
            # a TF edit recomposites only the rays it touches (equal, bit for
            # bit, to a full composite); a new cache starts a new state
            if self._state is None or self._state[0] is not cache:
                self._state = (cache, cache.composite_state(threads=self._pool))
            _, rays = self._state[1].update(self._tf)
            img = self._state[1].image
        else:
            img = self._image_of(cache.width, cache.height)
            cache.composite(self._tf, out=img, threads=self._pool, shading=shading)
        t1 = time.perf_counter()
        png = img.encode_png(preset=png_preset)
        t2 = time.perf_counter()
        self.tf, self.view = tf, dict(view)
        return png, {"quality": quality, "width": img.width, "height": img.height,
                     "build_ms": build_ms, "composite_ms": (t1 - t0) * 1e3, "encode_ms": (t2 - t1) * 1e3,
                     "rays_composited": rays}
