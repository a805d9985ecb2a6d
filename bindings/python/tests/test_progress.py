"""Progress callbacks from Python: reported fractions, cancelling by return
value, and exceptions raised inside the callback."""

import gc
import threading

import numpy as np
import pytest

import vrc
from conftest import tf_ramp


def test_fractions_reported(volume, camera):
    seen = []
    tid = []

    def progress(f):
        seen.append(f)
        tid.append(threading.get_ident())
    cache = vrc.Cache.build(volume, camera, progress=progress)
    assert seen, "progress was never called"
    assert all(0.0 <= f <= 1.0 for f in seen)
    assert seen == sorted(seen)
    assert seen[-1] == 1.0
    assert set(tid) == {threading.get_ident()}  # on the calling thread
    # A build with a callback gives the same cache as one without.
    tf = tf_ramp()
    assert np.array_equal(cache.composite(tf), vrc.Cache.build(volume, camera).composite(tf))


def test_cancel_by_return_value(volume, camera):
    calls = []

    def progress(f):
        calls.append(f)
        return len(calls) >= 2
    with pytest.raises(vrc.Cancelled) as info:
        vrc.Cache.build(volume, camera, progress=progress, threads=1)
    assert info.value.status == -8
    assert len(calls) == 2  # stopped right after the request


def test_false_and_none_continue(volume, camera):
    vrc.Cache.build(volume, camera, progress=lambda f: False)
    vrc.Cache.build(volume, camera, progress=lambda f: None)
    vrc.Cache.build(volume, camera, progress=lambda f: 0)


class Boom(Exception):
    pass


def test_exception_cancels_and_is_reraised(volume, camera):
    calls = []

    def progress(f):
        calls.append(f)
        if len(calls) == 3:
            raise Boom("from the callback")
    with pytest.raises(Boom, match="from the callback"):
        vrc.Cache.build(volume, camera, progress=progress, threads=1)
    assert len(calls) == 3  # not called again after raising
    gc.collect()
    # Nothing is left in a bad state: the next build works.
    vrc.Cache.build(volume, camera, progress=lambda f: None)


def test_exception_on_last_call_still_raised(volume, camera):
    def progress(f):
        if f >= 1.0:
            raise KeyError("at the end")
    with pytest.raises(KeyError):
        vrc.Cache.build(volume, camera, progress=progress)


def test_base_exceptions_propagate(volume, camera):
    def progress(f):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        vrc.Cache.build(volume, camera, progress=progress)


def test_render_direct_progress(volume, camera, tf):
    seen = []
    img = vrc.render_direct(volume, camera, tf, progress=seen.append)
    assert np.array_equal(img, vrc.render_direct(volume, camera, tf))
    if not seen:
        pytest.skip("this libvrc's vrc_render_direct does not call progress callbacks")
    assert seen[-1] == 1.0
    with pytest.raises(vrc.Cancelled):
        vrc.render_direct(volume, camera, tf, progress=lambda f: True)
    with pytest.raises(ZeroDivisionError):
        vrc.render_direct(volume, camera, tf, progress=lambda f: 1 / 0)


def test_not_callable(volume, camera):
    with pytest.raises(TypeError, match="callable"):
        vrc.Cache.build(volume, camera, progress=42)


def test_progress_from_threads(volume, camera):
    """Callbacks of builds running in several threads each run on their
    own thread and see only their own build."""
    out = {}

    def work(k):
        seen = []
        me = threading.get_ident()
        ok = []
        vrc.Cache.build(volume, camera, threads=1,
                        progress=lambda f: (seen.append(f), ok.append(threading.get_ident() == me)) and None)
        out[k] = (seen[-1], all(ok), len(seen))
    ts = [threading.Thread(target=work, args=(k,)) for k in range(3)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert len(out) == 3
    for last, same_thread, n in out.values():
        assert last == 1.0 and same_thread and n > 0
