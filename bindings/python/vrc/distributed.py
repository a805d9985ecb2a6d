"""vrc.distributed: one view's ray-sample cache split over a Dask cluster.

Two ways to split a view (vrc/distributed.h has the C pieces):

- :class:`TiledView` splits the *image*: each tile of pixels gets its own
  cache, built on a worker from the whole volume with a camera cropped to
  the tile (``Camera.crop``). Its composite equals the single-process
  composite of the same view, bit for bit.
- :class:`BrickedView` splits the *volume*: each brick of a Dask array
  (Zarr or NRRD chunks, :func:`nrrd_chunks`) is loaded on a worker with a
  one-voxel border and made a region of the whole (``Volume.set_region``),
  so its cache holds exactly the whole's samples inside the brick, and no
  process ever holds the whole volume. Each brick composites a partial
  image without early termination; the client merges them front to back in
  per-pixel order of entry distance (``vrc.merge_partials``). The result
  equals the single-process composite with ``termination`` above 1 up to
  float re-association (the README's "Scaling past one machine" states the
  bound; bindings/python/tests/test_distributed.py checks it).

Both have ``composite(tf)``, which returns the whole image, and
``update(tf)``, which returns only the parts of the image that changed,
using each piece's composite state (vrc_composite_state: after a narrow TF
edit only the rays whose levels meet the edit are recomposited, and a piece
none of whose rays changed sends nothing back).

Why Dask actors. A piece's cache and composite state are long-lived,
mutable C objects that must stay on the worker that built them: a TF change
sends each piece kilobytes (the TF's table) and gets pixels back, never the
volume or the cache. Dask's actors are exactly that: an object that lives
on one worker, whose method calls go straight from the client to that
worker (no scheduler round trip per call, so the per-call overhead is about
a millisecond), run one at a time per worker on its actor thread, and keep
their state between calls. Plain tasks would have to rebuild or ship the
cache on every call (a cache is 3-4 bytes a sample: hundreds of MB), and
worker-local globals would bypass the scheduler's knowledge of where state
lives. What actors do not give is recovery: the scheduler does not restart
an actor whose worker died. So this module does: a call that fails because
its worker is gone makes a new actor for that piece on a live worker, which
rebuilds the piece from the data the scheduler still has (the scattered
volume for tiles; for bricks the brick's slice of the Dask array, which
Dask recomputes from its source if it was lost), and the call is made
again, so the next composite is complete.
"""

import os
import pickle
import resource
import time

import numpy as np

try:
    import dask.array as da
    from dask.distributed import get_worker, wait
except ImportError as exc:  # pragma: no cover - the tests skip without dask
    raise ImportError("vrc.distributed needs dask and distributed (pip install 'dask[distributed]'): %s"
                      % exc) from None

from . import _core as core
from .errors import VrcError

__all__ = ["Orbit", "TiledView", "BrickedView", "nrrd_chunks", "raw_chunks", "split_tiles"]

NO_TERMINATION = 2.0  # termination above 1: a brick's partial image never stops (vrc/composite.h)


# ---------------------------------------------------------------------------
# what travels: a camera recipe and a TF's table


class Orbit:
    """A camera recipe that travels to the workers (vrc handles do not
    pickle): ``Camera.orbit(volume, ...)`` with these arguments. A brick's
    orbit is the whole volume's (a region volume orbits the whole's box)."""

    def __init__(self, azimuth=0.0, elevation=0.0, zoom=1.0, width=512, height=None,
                 projection="perspective", fovy=None, ortho_height=None, roll=0.0):
        self.kw = dict(azimuth=azimuth, elevation=elevation, zoom=zoom, width=width, height=height,
                       projection=projection, fovy=fovy, ortho_height=ortho_height, roll=roll)

    def make(self, volume):
        return core.Camera.orbit(volume, **self.kw)

    @property
    def size(self):
        w = int(self.kw["width"])
        h = int(self.kw["height"] if self.kw["height"] is not None else w)
        return w, h


def _camera_recipe(camera):
    if hasattr(camera, "make") and hasattr(camera, "size"):
        return camera
    raise TypeError("camera must be a vrc.distributed.Orbit (or a picklable object with make(volume) -> "
                    "vrc.Camera and size = (width, height)), not %s" % type(camera).__name__)


def _make_camera(recipe, volume):
    return recipe.make(volume)


def _tf_message(tf):
    """What a TF change sends: its table (entries x 4 float32, 4 KB for
    256 entries), its voxel-value range if it has one and its gradient
    opacity points if it has them."""
    if not isinstance(tf, core.TransferFunction):
        raise TypeError("tf must be a vrc.TransferFunction, not %s" % type(tf).__name__)
    table = np.ascontiguousarray(tf.table, dtype=np.float32)
    return {"table": table, "range": tf.range, "gradient_opacity": tf.gradient_opacity}


def _tf_from_message(msg):
    tf = core.TransferFunction(msg["table"])
    if msg["range"] is not None:
        tf = tf.with_range(*msg["range"])
    if msg["gradient_opacity"]:
        tf = tf.with_gradient_opacity(msg["gradient_opacity"])
    return tf


def _rss():
    """(current, peak) resident set of this process in bytes: VmRSS and
    VmHWM of /proc/self/status (getrusage's peak would carry the parent's
    across exec, which is how Dask starts its workers)."""
    cur = peak = 0
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    cur = int(line.split()[1]) * 1024
                elif line.startswith("VmHWM:"):
                    peak = int(line.split()[1]) * 1024
    except OSError:
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return cur, peak


def _serialise_seconds(obj):
    t = time.perf_counter()
    pickle.dumps(obj, protocol=5)
    return time.perf_counter() - t


class _Piece:
    """What both actors share: a cache, its composite state and timings."""

    def _start(self, volume, camera, build, composite):
        t = time.perf_counter()
        self.cache = core.Cache.build(volume, camera, **build)
        self.build_s = time.perf_counter() - t
        self.composite_opts = composite
        self.state = self.cache.composite_state(**composite)
        self.state_behind = False  # the client's pixels are not the state's image

    def composite(self, tf_msg, full=True, timing=False):
        """Composite the TF; with full=False only what changed since the
        last call (pixels None when no ray changed)."""
        t = time.perf_counter()
        tf = _tf_from_message(tf_msg)
        if tf_msg["gradient_opacity"]:
            # a composite state takes no gradient opacity: the whole piece
            img = self.cache.composite(tf, **self.composite_opts)
            changed = img.shape[0] * img.shape[1]
            full = self.state_behind = True
        else:
            if full or self.state_behind:
                self.state.reset()
                full, self.state_behind = True, False
            img, changed = self.state.update(tf)
        pixels = None
        if full or changed:
            pixels = core.to_rgba8(img) if getattr(self, "rgba8", False) else img.copy()
        out = {"changed": changed, "composite_s": time.perf_counter() - t, "pixels": pixels}
        if timing and out["pixels"] is not None:
            out["serialise_s"] = _serialise_seconds(out["pixels"])
        return out

    def ping(self, payload=None):
        """A round trip (the benchmark's per-call overhead and transfer rate)."""
        return payload

    def stats(self):
        cur, peak = _rss()
        s = self.cache.stats
        return {"worker": get_worker().address, "pid": os.getpid(), "rss": cur, "peak_rss": peak,
                "voxel_bytes": self.voxel_bytes, "cache_bytes": s.bytes, "samples": s.samples,
                "bytes_per_sample": s.bytes_per_sample, "build_s": self.build_s}


class _TileActor(_Piece):
    def __init__(self, voxels, spacing, window, recipe, rect, build, composite, rgba8=False, geometry=None):
        self.rgba8 = rgba8
        voxels = np.require(voxels, requirements=("C", "A"))  # as it arrived: maybe unaligned
        self.volume = core.Volume(voxels, spacing, window, geometry=geometry)
        self.voxel_bytes = voxels.nbytes
        self.camera = _make_camera(recipe, self.volume).crop(rect)
        self._start(self.volume, self.camera, build, composite)


def _brick_volume(voxels, spacing, window, region):
    # what arrives over the network may be unaligned inside its frame
    volume = core.Volume(np.require(voxels, requirements=("C", "A")), spacing, window)
    volume.set_region(*region)
    return volume


def _brick_gradient_max(voxels, spacing, window, region):
    """A brick's own gmax (over its box): the whole's is the largest of its
    bricks' (vrc/gradient.h)."""
    return _brick_volume(voxels, spacing, window, region).gradient_max


class _BrickActor(_Piece):
    def __init__(self, voxels, spacing, window, region, recipe, build, composite, gradient_max=None):
        self.volume = _brick_volume(voxels, spacing, window, region)
        self.voxel_bytes = voxels.nbytes
        if gradient_max is not None:  # the whole's, so the magnitudes' codes are the whole's
            self.volume.set_gradient_max(gradient_max)
        camera = _make_camera(recipe, self.volume)
        step = build.get("step")
        entry = core.brick_entry(self.volume, camera, step=step)
        rows = np.flatnonzero(np.isfinite(entry).any(axis=1))
        cols = np.flatnonzero(np.isfinite(entry).any(axis=0))
        if rows.size == 0:  # the view misses this brick
            self.rect, self.entry, self.cache, self.build_s = None, None, None, 0.0
            return
        x0, x1, y0, y1 = int(cols[0]), int(cols[-1]) + 1, int(rows[0]), int(rows[-1]) + 1
        self.rect = (x0, y0, x1 - x0, y1 - y0)
        self.entry = np.ascontiguousarray(entry[y0:y1, x0:x1])
        # only the rays of the brick's footprint: a crop of the whole view
        self._start(self.volume, camera.crop(self.rect), build, dict(composite, termination=NO_TERMINATION))

    def footprint(self):
        """(rect, entry distances) of the pixels whose rays meet the brick."""
        return self.rect, self.entry

    def composite(self, tf_msg, full=True, timing=False):
        if self.cache is None:
            return {"changed": 0, "composite_s": 0.0, "pixels": None}
        return _Piece.composite(self, tf_msg, full, timing)

    def stats(self):
        if self.cache is None:
            cur, peak = _rss()
            return {"worker": get_worker().address, "pid": os.getpid(), "rss": cur, "peak_rss": peak,
                    "voxel_bytes": self.voxel_bytes, "cache_bytes": 0, "samples": 0, "bytes_per_sample": 0.0,
                    "build_s": 0.0}
        return _Piece.stats(self)


# ---------------------------------------------------------------------------
# the client side


def _lost(exc):
    """Whether a failed call means its worker is gone (rebuild the piece
    elsewhere) rather than an error of the call itself (raise it)."""
    return not isinstance(exc, (VrcError, TypeError, ValueError, AttributeError, KeyError, MemoryError))


def split_tiles(width, height, tiles):
    """Rectangles (x, y, w, h) of a tiles = (columns, rows) grid, or of an
    int n: the squarest grid of n tiles."""
    if isinstance(tiles, int) and tiles < 1:
        raise ValueError("tiles must be a positive count or (columns, rows), not %r" % (tiles,))
    if isinstance(tiles, int):
        cols = int(np.floor(np.sqrt(tiles)))
        while tiles % cols:
            cols -= 1
        tiles = (tiles // cols, cols)
    nx, ny = tiles
    if not (1 <= nx <= width and 1 <= ny <= height):
        raise ValueError("%s tiles (columns, rows) do not fit a %dx%d image" % ((nx, ny), width, height))
    xs = [width * i // nx for i in range(nx + 1)]
    ys = [height * j // ny for j in range(ny + 1)]
    return [(xs[i], ys[j], xs[i + 1] - xs[i], ys[j + 1] - ys[j]) for j in range(ny) for i in range(nx)]


class _View:
    """Actors, one per piece, and their failover."""

    timeout = 120.0
    rebuilds = 0  # pieces rebuilt after a lost worker, over the view's life

    def _workers(self):
        return sorted(self.client.scheduler_info()["workers"])

    def _place(self, i):
        ws = self._workers()
        return ws[i % len(ws)]

    def _spawn(self, i, worker=None):
        fut = self.client.submit(self._actor_class, *self._actor_args(i), actor=True,
                                 workers=[worker or self._place(i)], allow_other_workers=True, pure=False)
        return fut

    def _start_all(self):
        futs = [self._spawn(i) for i in range(len(self.pieces))]
        wait(futs, timeout=self.timeout)
        self.actors = []
        for i, f in enumerate(futs):
            try:
                self.actors.append(f.result(timeout=self.timeout))
            except Exception as exc:  # its worker went away while building: again elsewhere
                if not _lost(exc):
                    raise
                self.actors.append(self._respawn(i))
        self.rebuilt = []

    def _respawn(self, i):
        live = self._workers()
        if not live:
            raise RuntimeError("vrc.distributed: no live worker to rebuild piece %d on" % i)
        # the piece whose worker is least loaded (fewest pieces)
        load = {w: 0 for w in live}
        for w in getattr(self, "_where", {}).values():
            if w in load:
                load[w] += 1
        w = min(live, key=lambda a: (load[a], a))
        self._refresh_inputs(i)
        actor = self._spawn(i, w).result(timeout=self.timeout)
        self.rebuilt.append(i)
        self.rebuilds += 1
        return actor

    def _refresh_inputs(self, i):
        pass

    def _call(self, method, *args):
        """Call `method` on every piece at once; a piece whose worker is
        gone is rebuilt on a live one and called again."""
        calls = []
        for a in self.actors:
            try:
                calls.append(getattr(a, method)(*args))
            except Exception as exc:
                if not _lost(exc):
                    raise
                calls.append(None)
        out = []
        for i, c in enumerate(calls):
            try:
                if c is None:
                    raise RuntimeError("call failed")
                out.append(c.result(timeout=self.timeout))
            except Exception as exc:
                if not _lost(exc):
                    raise
                self.actors[i] = self._respawn(i)
                out.append(getattr(self.actors[i], method)(*args).result(timeout=self.timeout))
        return out

    def stats(self):
        """Per piece: its worker, the worker's RSS and peak RSS, the voxel
        and cache bytes it holds, samples, build time."""
        return self._call("stats")

    def close(self):
        self.actors = []


class TiledView(_View):
    """A view whose image is split in tiles, one cache per tile on the
    workers. ``volume``: a vrc.Volume (its voxels, window and geometry; a
    `spacing` given replaces the geometry) or a (Z, Y, X) numpy array (sent
    once to every worker); ``camera``: an :class:`Orbit` (or a picklable
    callable(volume) -> Camera); ``tiles``: an int or (columns, rows).
    ``build``: Cache.build options (step, storage, ...); ``threads``: each
    tile's composite threads (1: the workers' processes are the
    parallelism). ``pixels="rgba8"`` returns 8-bit straight RGBA
    (Image.to_rgba8, a quarter of the bytes) instead of the exact float
    premultiplied RGBA."""

    _actor_class = _TileActor

    def __init__(self, client, volume, camera, tiles=4, *, spacing=None, window=None, build=None, threads=1,
                 pixels="float32"):
        if pixels not in ("float32", "rgba8"):
            raise ValueError("pixels must be 'float32' or 'rgba8', not %r" % (pixels,))
        self.rgba8 = pixels == "rgba8"
        self.client = client
        self.geometry = None
        if isinstance(volume, core.Volume):
            # where the voxels lie decides the orbit's centre and front
            self.geometry = volume.geometry if spacing is None else None
            spacing = volume.spacing if spacing is None else spacing
            window = volume.window if window is None else window
            volume = volume.array
        self._voxels = np.ascontiguousarray(volume)
        self.spacing, self.window = spacing, window
        self.recipe = _camera_recipe(camera)
        w, h = self.width, self.height = self.recipe.size
        self.pieces = split_tiles(w, h, tiles)
        self.build = dict(build or {})
        self.composite_opts = {"threads": threads}
        self._data = client.scatter(self._voxels, broadcast=True, hash=False)
        self._start_all()
        self.image = np.zeros((h, w, 4), dtype=np.uint8 if self.rgba8 else np.float32)

    def _refresh_inputs(self, i):
        if self._data.status != "finished":
            self._data = self.client.scatter(self._voxels, broadcast=True, hash=False)

    def _actor_args(self, i):
        return (self._data, self.spacing, self.window, self.recipe, self.pieces[i], self.build,
                self.composite_opts, self.rgba8, self.geometry)

    def _gather(self, tf, full, timing):
        msg = _tf_message(tf)
        return self._call("composite", msg, full, timing)

    def composite(self, tf, timing=False):
        """The whole image for `tf`: (H, W, 4) float32, equal bit for bit to
        Cache.build(volume, camera).composite(tf). With timing, also the
        per-tile replies (composite and serialisation seconds)."""
        replies = self._gather(tf, True, timing)
        for (x, y, w, h), r in zip(self.pieces, replies):
            self.image[y:y + h, x:x + w] = r["pixels"]
        return (self.image, replies) if timing else self.image

    def update(self, tf):
        """Only the tiles that changed since the last composite or update:
        a list of ((x, y, w, h), pixels). A tile rebuilt after a lost worker
        comes back whole, and every tile does for a TF with gradient opacity
        (composited whole: a composite state takes none)."""
        replies = self._gather(tf, False, False)
        out = []
        for (x, y, w, h), r in zip(self.pieces, replies):
            if r["pixels"] is not None:
                self.image[y:y + h, x:x + w] = r["pixels"]
                out.append(((x, y, w, h), r["pixels"]))
        return out


def _boxes(n, chunks):
    """Per chunk along an axis of n voxels, its box [lo, hi) (the last
    hi = n - 1, the whole's edge); a last chunk of one voxel joins the one
    before (its box would be empty)."""
    starts = list(np.cumsum((0,) + tuple(chunks))[:-1])
    if len(starts) > 1 and starts[-1] >= n - 1:
        starts.pop()
    return [(int(s), int(starts[k + 1]) if k + 1 < len(starts) else n - 1) for k, s in enumerate(starts)]


class BrickedView(_View):
    """A view whose volume is split in bricks, one per chunk of a Dask
    array (or ``bricks`` = (bz, by, bx) even splits), each held with its
    one-voxel border by one worker. ``camera`` as TiledView; ``window``:
    the whole's (needed for float data; integer data default to the type's
    range as vrc.Volume does; other types default to the whole's min..max,
    found by a pass over the chunks; with ``build={"gradient_magnitude":
    True}`` so is the whole's gradient scale, `gradient_max`). composite()
    equals the single-process ``composite(tf, termination=2)`` within the
    stated bound."""

    _actor_class = _BrickActor

    def __init__(self, client, volume_chunks, camera, bricks=None, *, spacing=None, window=None, build=None,
                 threads=1, background=None):
        self.client = client
        arr = volume_chunks
        if not isinstance(arr, da.Array):
            raise TypeError("BrickedView needs a dask.array.Array (da.from_zarr, nrrd_chunks), not %s"
                            % type(arr).__name__)
        if arr.ndim != 3:
            raise ValueError("the volume must be 3-D (Z, Y, X)")
        if bricks is not None:
            arr = arr.rechunk(tuple(-(-n // b) for n, b in zip(arr.shape, bricks)))
        self.array = arr
        if window is None and arr.dtype not in (np.uint8, np.uint16):
            # vrc.Volume's default window of such data is its own range: the
            # bricks need the whole's (a reduction over the chunks)
            lo, hi = da.compute(arr.min(), arr.max())
            window = (float(lo), float(hi))
        self.spacing, self.window = spacing, window
        self.recipe = _camera_recipe(camera)
        self.width, self.height = self.recipe.size
        self.build = dict(build or {})
        self.composite_opts = {"threads": threads}
        self.background = background
        Z, Y, X = arr.shape
        self.pieces = []
        for (z0, z1) in _boxes(Z, arr.chunks[0]):
            for (y0, y1) in _boxes(Y, arr.chunks[1]):
                for (x0, x1) in _boxes(X, arr.chunks[2]):
                    lo, hi, whole = (x0, y0, z0), (x1, y1, z1), (X, Y, Z)
                    off = tuple(max(l - 1, 0) for l in lo)
                    end = tuple(min(h + 1, n - 1) for h, n in zip(hi, whole))
                    self.pieces.append({"region": (whole, off, lo, hi), "slice": (
                        slice(off[2], end[2] + 1), slice(off[1], end[1] + 1), slice(off[0], end[0] + 1))})
        # each brick's voxels are computed on a worker from its chunks
        self._data = [client.compute(arr[p["slice"]]) for p in self.pieces]
        self.gradient_max = None
        if self.build.get("gradient_magnitude"):
            self.gradient_max = max(client.gather([
                client.submit(_brick_gradient_max, d, spacing, window, p["region"], pure=False)
                for d, p in zip(self._data, self.pieces)]))
        self._start_all()
        self._footprints = self._call("footprint")
        self._partials = [None] * len(self.pieces)
        self.image = np.zeros((self.height, self.width, 4), dtype=np.float32)

    def _refresh_inputs(self, i):
        if self._data[i].status != "finished":
            self._data[i] = self.client.compute(self.array[self.pieces[i]["slice"]])

    def _actor_args(self, i):
        return (self._data[i], self.spacing, self.window, self.pieces[i]["region"], self.recipe, self.build,
                self.composite_opts, self.gradient_max)

    def _merge(self, rect):
        """Merge every brick's last partial over rect (x, y, w, h) of the image."""
        x, y, w, h = rect
        parts, ents = [], []
        for (frect, fentry), part in zip(self._footprints, self._partials):
            if frect is None or part is None:
                continue
            fx, fy, fw, fh = frect
            ox0, oy0, ox1, oy1 = max(x, fx), max(y, fy), min(x + w, fx + fw), min(y + h, fy + fh)
            if ox0 >= ox1 or oy0 >= oy1:
                continue
            p = core.Image(w, h)  # cleared: transparent outside the brick's footprint
            e = np.full((h, w), np.inf)
            p.array[oy0 - y:oy1 - y, ox0 - x:ox1 - x] = part[oy0 - fy:oy1 - fy, ox0 - fx:ox1 - fx]
            e[oy0 - y:oy1 - y, ox0 - x:ox1 - x] = fentry[oy0 - fy:oy1 - fy, ox0 - fx:ox1 - fx]
            parts.append(p)
            ents.append(e)
        if not parts:
            region = np.zeros((h, w, 4), dtype=np.float32)
            if self.background is not None:
                region[:] = np.asarray(self.background, dtype=np.float32)
        else:
            region = core.merge_partials(parts, ents, self.background)
        self.image[y:y + h, x:x + w] = region
        return region

    def _gather(self, tf, full, timing):
        replies = self._call("composite", _tf_message(tf), full, timing)
        if self.rebuilt:  # a rebuilt brick: its footprint again (the same rays)
            self._footprints = self._call("footprint")
            self.rebuilt = []
        return replies

    def composite(self, tf, timing=False):
        """The whole image for `tf`: (H, W, 4) float32."""
        replies = self._gather(tf, True, timing)
        self._partials = [r["pixels"] for r in replies]
        t = time.perf_counter()
        img = self._merge((0, 0, self.width, self.height))
        merge_s = time.perf_counter() - t
        return (img, replies, merge_s) if timing else img

    def update(self, tf):
        """Only what changed: [((x, y, w, h), pixels)] of the union of the
        changed bricks' footprints, merged again (empty when nothing
        changed)."""
        replies = self._gather(tf, False, False)
        changed = [i for i, r in enumerate(replies) if r["pixels"] is not None]
        if not changed:
            return []
        for i in changed:
            self._partials[i] = replies[i]["pixels"]
        rects = [self._footprints[i][0] for i in changed if self._footprints[i][0] is not None]
        x0 = min(r[0] for r in rects)
        y0 = min(r[1] for r in rects)
        x1 = max(r[0] + r[2] for r in rects)
        y1 = max(r[1] + r[3] for r in rects)
        rect = (x0, y0, x1 - x0, y1 - y0)
        return [(rect, self._merge(rect))]


# ---------------------------------------------------------------------------
# NRRD chunks without reading the file into one process


class _RawFile:
    """A raw voxel block in a file, read a slice at a time (what
    da.from_array asks for), pickled as its path: no process holds it."""

    def __init__(self, path, offset, shape, dtype):
        self.path, self.offset, self.shape, self.dtype = path, offset, tuple(shape), np.dtype(dtype)
        self.ndim = 3

    def __getitem__(self, key):
        m = np.memmap(self.path, dtype=self.dtype, mode="r", offset=self.offset, shape=self.shape)
        return np.array(m[key])


_NRRD_TYPES = {
    "u1": ("uchar", "unsigned char", "uint8", "uint8_t"),
    "i1": ("signed char", "int8", "int8_t"),
    "u2": ("ushort", "unsigned short", "unsigned short int", "uint16", "uint16_t"),
    "i2": ("short", "short int", "signed short", "signed short int", "int16", "int16_t"),
    "u4": ("uint", "unsigned int", "uint32", "uint32_t"),
    "i4": ("int", "signed int", "int32", "int32_t"),
    "f4": ("float",),
    "f8": ("double",),
}


def _nrrd_dtype(header):
    name = str(header["type"]).strip().lower()
    for code, names in _NRRD_TYPES.items():
        if name in names:
            order = "<" if header.get("endian", "little") == "little" else ">"
            return np.dtype(order + code) if code[1] != "1" else np.dtype(code)
    raise ValueError("NRRD type %r is not a voxel type vrc reads" % header["type"])


def nrrd_chunks(path, chunks=64):
    """A Dask array (Z, Y, X) of a raw-encoded NRRD file (a .nrrd with
    attached data or a .nhdr with a raw data file), read chunk by chunk on
    the workers. Gzip-encoded NRRD cannot be read in pieces: use Zarr."""
    import nrrd  # pynrrd: only the header is read here
    header = nrrd.read_header(path)
    if header.get("encoding", "raw") != "raw":
        raise ValueError("%s: NRRD encoding %r cannot be read in chunks (only raw); convert it to Zarr"
                         % (path, header.get("encoding")))
    dtype = _nrrd_dtype(header)
    sizes = [int(s) for s in header["sizes"]]
    if len(sizes) != 3:
        raise ValueError("%s: a 3-D NRRD is needed, not %d-D" % (path, len(sizes)))
    data_file = header.get("data file") or header.get("datafile")
    if data_file:
        data_path = os.path.join(os.path.dirname(path), data_file)
        offset = int(header.get("byte skip", 0))
    else:
        data_path = path
        with open(path, "rb") as f:  # the data follow the blank line after the header
            head = f.read(1 << 20)
        offset = head.index(b"\n\n") + 2
    return raw_chunks(data_path, sizes[::-1], dtype, offset, chunks)


def raw_chunks(path, shape, dtype, offset=0, chunks=64):
    """A Dask array of raw voxels in a file (shape (Z, Y, X), x fastest, as
    ../shared/data's files), read chunk by chunk on the workers."""
    return da.from_array(_RawFile(os.path.abspath(path), int(offset), shape, dtype), chunks=chunks)
