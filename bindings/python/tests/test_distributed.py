"""vrc.distributed on a LocalCluster of 2 worker processes: tiles equal the
single-process composite bit for bit, bricks equal the single-process
composite without early termination within the stated bound, update after
a narrow edit sends back only the changed tiles, and a killed worker's
pieces are rebuilt so the next composite is complete."""

import os
import signal
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed", reason="dask.distributed is not installed: "
                                  "pip install 'dask[distributed]' to run the LocalCluster tests")
da = pytest.importorskip("dask.array", reason="dask.array is not installed")

import vrc  # noqa: E402
from vrc import distributed as vd  # noqa: E402

from conftest import blob  # noqa: E402

# README, "Scaling past one machine": a merge of bricks' partial images
# against one composite without early termination (float re-association of
# the bricks' sums; tests/test_distributed.c measures 2e-7 on its views).
MERGE_BOUND = 2e-6


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def scene():
    """A (Z, Y, X) volume with a small dense cube in one corner whose level
    nothing else has, so a TF edit at that level touches few tiles."""
    v = (blob(40, np.uint8, seed=4).astype(np.float64) * 0.6).astype(np.uint8)
    v[4:10, 5:11, 28:35] = 230
    return np.ascontiguousarray(v)


def tf_base(peak=0.9):
    return vrc.TransferFunction.from_points(
        color=[(0.0, 0.2, 0.3, 1.0), (0.5, 1.0, 0.6, 0.2), (1.0, 1.0, 1.0, 1.0)],
        opacity=[(0.1, 0.0), (0.5, 0.25), (0.85, 0.3), (0.88, peak), (0.92, peak), (0.95, 0.3)])


ORBIT = vd.Orbit(30.0, 20.0, 1.1, width=96, height=80)


def single(voxels, termination=None, tf=None):
    vol = vrc.Volume(voxels)
    cache = vrc.Cache.build(vol, ORBIT.make(vol))
    return cache.composite(tf or tf_base(), termination=termination, threads=1)


def test_tiled_equals_single_process(client):
    voxels = scene()
    view = vd.TiledView(client, voxels, ORBIT, tiles=4)
    img = view.composite(tf_base())
    ref = single(voxels)
    assert (ref[..., 3] > 0.05).mean() > 0.2  # a real picture, not an empty one
    assert img.dtype == np.float32 and img.shape == ref.shape
    assert np.array_equal(img, ref)


def test_tiled_view_of_a_volume_keeps_its_geometry(client):
    """A vrc.Volume's geometry (a file's orientation) places the orbit: the
    tiles of a Volume show its view, with a geometry or without one."""
    voxels = scene()
    tf = tf_base()
    for geometry in (None, vrc.Geometry("LPS", np.array([[0, 1.0, 0], [0, 0, 2.0], [1.0, 0, 0]]), (10, 20, 30))):
        vol = vrc.Volume(voxels, spacing=(1, 1, 2), geometry=geometry)
        ref = vrc.Cache.build(vol, ORBIT.make(vol)).composite(tf, threads=1)
        assert np.array_equal(vd.TiledView(client, vol, ORBIT, tiles=4).composite(tf), ref), geometry


def test_tiles_composite_a_tfs_gradient_opacity(client):
    """A TF's gradient opacity travels with its table: the tiles of a
    gradient_magnitude build composite it as one process does."""
    voxels = scene()
    tf = tf_base().with_gradient_opacity([(0.0, 0.0), (0.02, 1.0)])
    vol = vrc.Volume(voxels)
    cache = vrc.Cache.build(vol, ORBIT.make(vol), gradient_magnitude=True)
    ref = cache.composite(tf, threads=1)
    assert not np.array_equal(ref, cache.composite(tf_base(), threads=1))  # it changes the picture
    view = vd.TiledView(client, voxels, ORBIT, tiles=4, build={"gradient_magnitude": True})
    view.composite(tf_base())
    assert np.array_equal(view.composite(tf), ref)
    view.update(tf_base())  # and back: every tile, as the client's pixels are the gradient TF's
    assert np.array_equal(view.image, cache.composite(tf_base(), threads=1))


def test_bricked_equals_single_without_termination(client, tmp_path):
    voxels = scene()
    zarr = pytest.importorskip("zarr", reason="zarr is not installed")
    store = str(tmp_path / "scene.zarr")
    z = zarr.open_array(store, mode="w", shape=voxels.shape, chunks=(14, 17, 23), dtype=voxels.dtype)
    z[...] = voxels
    arr = da.from_zarr(store)
    view = vd.BrickedView(client, arr, ORBIT)
    assert len(view.pieces) == 3 * 3 * 2  # (40, 40, 40) in chunks of (14, 17, 23)
    img = view.composite(tf_base())
    ref = single(voxels, termination=2.0)
    err = float(np.abs(img - ref).max())
    assert err <= MERGE_BOUND, err
    early = single(voxels)
    assert float(np.abs(early - ref).max()) > 100 * MERGE_BOUND  # the bound is tighter than termination's effect
    # no piece holds half the volume, no worker all of it (borders are a
    # large share of these small bricks; the benchmark shows < 1/2 a worker)
    stats = view.stats()
    held = {}
    for s in stats:
        assert s["voxel_bytes"] < voxels.nbytes / 2
        held[s["worker"]] = held.get(s["worker"], 0) + s["voxel_bytes"]
    assert len(held) == 2 and max(held.values()) < voxels.nbytes
    # update after an edit: only changed bricks' footprint comes back, merged
    edited = tf_base(peak=0.2)
    parts = view.update(edited)
    assert parts
    ref2 = single(voxels, termination=2.0, tf=edited)
    assert float(np.abs(view.image - ref2).max()) <= MERGE_BOUND
    assert view.update(edited) == []


def test_bricks_quantize_gradient_magnitudes_with_the_wholes_scale(client):
    """A gradient_magnitude build of bricks takes the whole's gmax (the
    largest of the bricks'), which a brick needs, so a gradient opacity TF
    composites as one process does without early termination."""
    voxels = scene()
    tf = tf_base().with_gradient_opacity([(0.0, 0.0), (0.02, 1.0)])
    vol = vrc.Volume(voxels)
    ref = vrc.Cache.build(vol, ORBIT.make(vol), gradient_magnitude=True).composite(tf, termination=2.0, threads=1)
    view = vd.BrickedView(client, da.from_array(voxels, chunks=(14, 17, 23)), ORBIT,
                          build={"gradient_magnitude": True})
    assert view.gradient_max == vol.gradient_max
    err = float(np.abs(view.composite(tf) - ref).max())
    assert err <= MERGE_BOUND, err


def test_update_returns_only_changed_tiles(client):
    voxels = scene()
    view = vd.TiledView(client, voxels, ORBIT, tiles=(4, 4))
    view.composite(tf_base())
    edited = tf_base(peak=0.2)  # only the cube's level (0.9 of the range) changes
    parts = view.update(edited)
    ref = single(voxels, tf=edited)
    assert 0 < len(parts) < 16, len(parts)
    for (x, y, w, h), pixels in parts:
        assert np.array_equal(pixels, ref[y:y + h, x:x + w])
    assert np.array_equal(view.image, ref)
    assert view.update(edited) == []  # nothing changed: nothing sent


def _kill_a_worker(client, view):
    pids = client.run(os.getpid)
    victim = view.stats()[0]["worker"]
    os.kill(pids[victim], signal.SIGKILL)
    deadline = time.time() + 30
    while victim in client.scheduler_info()["workers"] and time.time() < deadline:
        time.sleep(0.1)
    return victim


def test_killed_worker_is_survived(client):
    voxels = scene()
    view = vd.TiledView(client, voxels, ORBIT, tiles=4)
    view.composite(tf_base())
    _kill_a_worker(client, view)
    edited = tf_base(peak=0.5)
    img = view.composite(edited)
    assert view.rebuilds >= 1
    assert np.array_equal(img, single(voxels, tf=edited))
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it: later tests see 2 workers


def test_killed_worker_is_survived_bricked(client):
    voxels = scene()
    arr = da.from_array(voxels, chunks=(20, 20, 40))
    view = vd.BrickedView(client, arr, ORBIT)
    view.composite(tf_base())
    _kill_a_worker(client, view)
    img = view.composite(tf_base())
    assert view.rebuilds >= 1
    assert float(np.abs(img - single(voxels, termination=2.0)).max()) <= MERGE_BOUND
    client.wait_for_workers(2, timeout=60)


def test_tf_change_sends_kilobytes():
    msg = vd._tf_message(tf_base())
    import pickle
    assert len(pickle.dumps(msg, protocol=5)) < 8 * 1024


def test_split_tiles_cover_the_image():
    for tiles in (1, 4, 6, (3, 2), (5, 1)):
        rects = vd.split_tiles(101, 67, tiles)
        cover = np.zeros((67, 101), int)
        for x, y, w, h in rects:
            cover[y:y + h, x:x + w] += 1
        assert (cover == 1).all()


def test_bricked_from_nrrd_chunks(client, tmp_path):
    nrrd = pytest.importorskip("nrrd", reason="pynrrd is not installed")
    voxels = scene()
    path = str(tmp_path / "scene.nrrd")
    nrrd.write(path, voxels.transpose(2, 1, 0), {"encoding": "raw"})  # pynrrd takes (X, Y, Z)
    arr = vd.nrrd_chunks(path, chunks=(20, 40, 20))
    import pickle
    # the graph names the file, it does not carry the voxels
    assert len(pickle.dumps(dict(arr.__dask_graph__()))) < 16 * 1024
    assert np.array_equal(arr.compute(), voxels)
    view = vd.BrickedView(client, arr, ORBIT)
    img = view.composite(tf_base())
    assert float(np.abs(img - single(voxels, termination=2.0)).max()) <= MERGE_BOUND


def test_tiled_rgba8(client):
    voxels = scene()
    view = vd.TiledView(client, voxels, ORBIT, tiles=(2, 1), pixels="rgba8")
    img = view.composite(tf_base())
    assert img.dtype == np.uint8
    assert np.array_equal(img, vrc.to_rgba8(single(voxels)))


def test_bricked_int16_takes_the_whole_window(client):
    # int16 becomes float32 in vrc.Volume, whose default window is the data's
    # own range: the bricks must get the whole's, not each their own
    voxels = (scene().astype(np.int16) * 7 - 600).astype(np.int16)
    arr = da.from_array(voxels, chunks=(20, 40, 20))
    view = vd.BrickedView(client, arr, ORBIT)
    img = view.composite(tf_base())
    assert float(np.abs(img - single(voxels, termination=2.0)).max()) <= MERGE_BOUND


def test_errors_are_raised_not_rebuilt(client):
    view = vd.TiledView(client, scene(), ORBIT, tiles=2)
    with pytest.raises(TypeError):
        view.composite("not a tf")
    with pytest.raises(ValueError):
        vd.TiledView(client, scene(), ORBIT, tiles=2, pixels="rgb16")
    with pytest.raises(TypeError):
        vd.BrickedView(client, scene(), ORBIT)  # a numpy array, not a Dask one
    assert view.rebuilds == 0


def test_split_tiles_refuses_grids_that_do_not_fit():
    assert vd.split_tiles(8, 6, 4) == [(0, 0, 4, 3), (4, 0, 4, 3), (0, 3, 4, 3), (4, 3, 4, 3)]
    for tiles in (0, -4, (0, 2), (9, 1), (1, 7)):
        with pytest.raises(ValueError, match="tiles"):
            vd.split_tiles(8, 6, tiles)
