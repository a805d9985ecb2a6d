"""Memory stays alive as long as something uses it: drop the Python objects
in various orders, collect, and the cache (or a view) still works."""

import gc
import itertools
import weakref

import numpy as np
import pytest

import vrc
from conftest import blob, tf_ramp, build_or_fail


def _reference(lazy=False):
    a = blob(32)
    v = vrc.Volume(a)
    cam = vrc.Camera.orbit(v, 40, 25, 1.1, 32, 24)
    build_or_fail(v, cam, lazy_shading=lazy)
    return vrc.render_direct(v, cam, tf_ramp(), lazy_shading=lazy).copy()


@pytest.mark.parametrize("order", list(itertools.permutations(["array", "volume", "camera", "tf"])))
@pytest.mark.parametrize("lazy", [False, True])
def test_drop_inputs_before_compositing(order, lazy):
    ref = _reference(lazy)
    objs = {"array": blob(32)}
    objs["volume"] = vrc.Volume(objs["array"])
    objs["camera"] = vrc.Camera.orbit(objs["volume"], 40, 25, 1.1, 32, 24)
    objs["tf"] = tf_ramp()
    cache = vrc.Cache.build(objs["volume"], objs["camera"], lazy_shading=lazy)
    results = []
    for name in order:
        if name == "tf":
            img = cache.composite(objs["tf"])
            results.append(img.copy())
        del objs[name]
        gc.collect()
        # Scribble over freed memory a little so use-after-free shows.
        junk = [np.full(32 ** 3, 7, np.uint8) for _ in range(4)]
        del junk
    results.append(cache.composite(tf_ramp()))
    for r in results:
        assert np.array_equal(r, ref)


def test_lazy_cache_keeps_borrowed_array_alive():
    a = blob(32)
    ref_arr = weakref.ref(a)
    v = vrc.Volume(a)
    cam = vrc.Camera.orbit(v, 40, 25, 1.1, 32, 24)
    cache = build_or_fail(v, cam, lazy_shading=True)
    expect = vrc.render_direct(v, cam, tf_ramp()).copy()
    del a, v
    gc.collect()
    assert ref_arr() is not None  # the cache holds it
    assert np.array_equal(cache.composite(tf_ramp()), expect)
    del cache
    gc.collect()
    assert ref_arr() is None  # and lets it go with the cache


def test_volume_keeps_array_alive():
    a = blob(16)
    r = weakref.ref(a)
    v = vrc.Volume(a)
    del a
    gc.collect()
    assert r() is not None
    del v
    gc.collect()
    assert r() is None


def test_composite_result_outlives_cache_and_image(volume, camera, tf):
    cache = vrc.Cache.build(volume, camera)
    img = cache.composite(tf)
    ref = img.copy()
    del cache
    gc.collect()
    junk = [vrc.Image(camera.width, camera.height).array for _ in range(8)]
    del junk
    assert np.array_equal(img, ref)
    view = img[2:10, 3:7]
    del img
    gc.collect()
    assert np.array_equal(view, ref[2:10, 3:7])


def test_image_array_outlives_image_close():
    im = vrc.Image(8, 4)
    arr = im.array
    arr[:] = 0.5
    im.close()
    assert im.closed
    gc.collect()
    assert (arr == 0.5).all()
    with pytest.raises(ValueError):
        im.array


def test_loaded_volume_view_outlives_volume():
    if not vrc.has_function("vrc_volume_create_phantom"):
        pytest.skip("libvrc has no vrc_volume_create_phantom")
    v = vrc.Volume.phantom("shepp_logan", 24)
    arr = v.array
    copy = arr.copy()
    assert arr.shape == (24, 24, 24) and arr.dtype == np.uint8 and not arr.flags.writeable
    del v
    gc.collect()
    junk = [np.full(24 ** 3, 9, np.uint8) for _ in range(4)]
    del junk
    assert np.array_equal(arr, copy)


def test_close_while_other_thread_composites(volume, camera, tf):
    """close() only drops the Python reference: a composite running in
    another thread keeps the cache alive until it returns."""
    import threading
    cache = vrc.Cache.build(volume, camera)
    ref = cache.composite(tf).copy()
    results, errors = [], []
    started = threading.Event()

    def work():
        started.set()
        try:
            for _ in range(50):
                results.append(cache.composite(tf, threads=1).copy())
        except ValueError:
            pass  # closed between two calls: expected
        except Exception as e:  # pragma: no cover
            errors.append(e)
    t = threading.Thread(target=work)
    t.start()
    started.wait()
    cache.close()
    t.join()
    assert not errors
    for r in results:
        assert np.array_equal(r, ref)


def test_many_objects_no_leak_crash(voxels):
    for i in range(200):
        v = vrc.Volume(voxels)
        cam = vrc.Camera.orbit(v, i, 0, 1.0, 8)
        cache = vrc.Cache.build(v, cam, threads=1)
        del v, cam
        cache.composite(tf_ramp(), threads=1)
    gc.collect()


def test_composite_state_keeps_its_tf2_and_pool(volume, camera, tf):
    """The state keeps pointers to its options' tf2 and pool: they live as
    long as it, whatever the caller does with its own objects."""
    cache = vrc.Cache.build(volume, camera)
    tf2 = vrc.TransferFunction.from_points(color=[(0, 1, 0, 0), (1, 1, 0, 0)], opacity=[(0, 0), (1, 0.9)])
    pool = vrc.ThreadPool(2)
    ref = cache.composite(tf, tf2=tf2, mix="post").copy()
    state = cache.composite_state(tf2=tf2, mix="post", threads=pool)
    handles = [weakref.ref(tf2._handle()), weakref.ref(pool._handle())]
    tf2.close()
    pool.close()
    del tf2, pool
    gc.collect()
    assert all(h() is not None for h in handles)
    junk = [vrc.TransferFunction(np.zeros((256, 4))) for _ in range(50)]
    img, _ = state.update(tf)
    assert np.array_equal(img, ref)
    del state, junk
    gc.collect()
    assert all(h() is None for h in handles)
