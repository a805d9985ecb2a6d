"""Composites from several Python threads at once, and the GIL being
released during C calls (cffi does so for every call it makes)."""

import os
import sys
import threading
import time

import numpy as np

import vrc
from conftest import blob, tf_ramp, tf_step, tf_random


def one_cache():
    """A 64x48 cache, three TFs and each one's composite on one thread."""
    v = vrc.Volume(blob(32))
    cam = vrc.Camera.orbit(v, 20, 30, 1.2, 64, 48)
    cache = vrc.Cache.build(v, cam)
    tfs = [tf_ramp(), tf_step(), tf_random()]
    return cam, cache, tfs, [cache.composite(t, threads=1).copy() for t in tfs]


def test_concurrent_composites_of_one_cache():
    cam, cache, tfs, refs = one_cache()
    errors = []
    barrier = threading.Barrier(4)

    def work(k):
        try:
            barrier.wait()
            out = vrc.Image(cam.width, cam.height)
            for i in range(15):
                j = (i + k) % len(tfs)
                img = cache.composite(tfs[j], threads=1, out=out if i % 2 else None)
                if not np.array_equal(img, refs[j]):
                    errors.append("thread %d iteration %d differs" % (k, i))
        except Exception as e:  # pragma: no cover
            errors.append(repr(e))
    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors


def test_concurrent_builds_and_direct_renders():
    v = vrc.Volume(blob(32))
    tf = tf_ramp()
    cams = [vrc.Camera.orbit(v, 15 * k, 10, 1.0, 32) for k in range(4)]
    refs = [vrc.render_direct(v, c, tf, threads=1).copy() for c in cams]
    out = [None] * 4

    def work(k):
        cache = vrc.Cache.build(v, cams[k], threads=1)
        a = cache.composite(tf, threads=1)
        b = vrc.render_direct(v, cams[k], tf, threads=1)
        out[k] = np.array_equal(a, refs[k]) and np.array_equal(b, refs[k])
    ts = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert out == [True] * 4


def test_gil_is_released_during_c_calls():
    """While one thread sits in a long C call, another Python thread keeps
    running. With the GIL held, the other thread could not take a single
    step during the call, leaving a gap in its ticks as long as the call."""
    v = vrc.Volume(blob(48))
    tf = tf_ramp()
    # Size the call so that it lasts about 0.25 s on this machine.
    size = 96
    while True:
        cam = vrc.Camera.orbit(v, 10, 10, 1.0, size, size)
        t0 = time.perf_counter()
        vrc.render_direct(v, cam, tf, threads=1, step=0.5)
        once = time.perf_counter() - t0
        if once >= 0.2 or size >= 4096:
            break
        size = min(4096, int(size * min(4.0, max(1.2, (0.25 / max(once, 1e-4)) ** 0.5))))
    old = sys.getswitchinterval()
    sys.setswitchinterval(0.001)
    try:
        ticks = []
        stop = threading.Event()

        def ticker():
            while not stop.is_set():
                ticks.append(time.perf_counter())
                time.sleep(0.0005)
        th = threading.Thread(target=ticker)
        th.start()
        time.sleep(0.02)
        spans = []
        for _ in range(2):
            a = time.perf_counter()
            vrc.render_direct(v, cam, tf, threads=1, step=0.5)
            spans.append((a, time.perf_counter()))
        stop.set()
        th.join()
    finally:
        sys.setswitchinterval(old)
    shortest = min(b - a for a, b in spans)
    assert shortest > 0.1, spans
    for a, b in spans:
        inside = [t for t in ticks if a < t < b]
        # Ticks kept coming during the call: many of them, and no gap
        # anywhere near the length of the call.
        assert len(inside) > 20, (len(inside), b - a)
        gaps = np.diff([a] + inside + [b])
        assert gaps.max() < 0.5 * shortest, (gaps.max(), b - a)


def test_thread_pool_gives_the_same_bits():
    cam, cache, tfs, refs = one_cache()
    with vrc.ThreadPool(3) as pool:
        assert pool.threads == 3
        out = vrc.Image(cam.width, cam.height)
        for i in range(12):
            assert np.array_equal(cache.composite(tfs[i % 3], threads=pool, out=out), refs[i % 3])
        # the progressive calls and a composite state take it as well
        img = vrc.Image(cam.width, cam.height)
        cache.composite_coarse(tfs[1], 4, out=img, threads=pool)
        cache.composite_refine(tfs[1], 4, out=img, threads=pool)
        assert np.array_equal(img.array, refs[1])
        state = cache.composite_state(threads=pool)
        for i in range(6):
            pixels, _ = state.update(tfs[i % 3])
            assert np.array_equal(pixels, refs[i % 3])
        # the direct raycaster takes it too
        assert np.array_equal(vrc.render_direct(vrc.Volume(blob(32)), cam, tfs[0], threads=pool), refs[0])
    # the state keeps the pool's handle alive after the pool's close
    pixels, _ = state.update(tfs[2])
    assert np.array_equal(pixels, refs[2])
    assert vrc.ThreadPool().threads == vrc.default_threads()


def test_thread_pool_from_two_python_threads():
    _, cache, tfs, refs = one_cache()
    pool = vrc.ThreadPool(2)
    errors = []

    def work(k):
        for i in range(20):
            j = (i + k) % len(tfs)
            if not np.array_equal(cache.composite(tfs[j], threads=pool), refs[j]):
                errors.append((k, i))
    ts = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()
    assert not errors, errors


def test_thread_pool_arguments():
    import pytest
    with pytest.raises(vrc.InvalidArgument):
        vrc.ThreadPool(-1)
    with pytest.raises(vrc.LimitExceeded):
        vrc.ThreadPool(257)
    v = vrc.Volume(blob(16))
    cam = vrc.Camera.orbit(v, 20, 30, 1.2, 16)
    with pytest.raises(TypeError):
        vrc.Cache.build(v, cam, threads=vrc.ThreadPool(1))
    pool = vrc.ThreadPool(1)
    pool.close()
    with pytest.raises(ValueError):
        vrc.Cache.build(v, cam).composite(tf_ramp(), threads=pool)


def test_one_composite_state_from_several_threads():
    """A composite state serves one call at a time (vrc/progressive.h):
    updates from four Python threads at once take turns, and the state then
    composites as before. Without the binding's lock they corrupted the C
    heap and aborted Python, so it runs in a child process."""
    import subprocess
    code = """if True:
        import sys, threading
        sys.path.insert(0, %r)
        import numpy as np
        from test_threads import one_cache
        cam, cache, tfs, refs = one_cache()
        state = cache.composite_state(threads=1)

        def work(seed):
            for i in np.random.default_rng(seed).integers(len(tfs), size=300):
                state.update(tfs[i])
        threads = [threading.Thread(target=work, args=(s,)) for s in range(4)]
        [t.start() for t in threads]
        [t.join() for t in threads]
        for tf, ref in zip(tfs, refs):
            assert np.array_equal(state.update(tf)[0], ref)
        print("same")
    """ % (os.path.dirname(os.path.abspath(__file__)),)
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert run.returncode == 0 and run.stdout.strip() == "same", (run.returncode, run.stderr[-2000:])


def test_a_forked_child_neither_uses_nor_frees_the_parents_pool():
    """A child of fork() has none of a pool's threads (vrc/thread_pool.h):
    its composites given the parent's pool run on threads of their own, and
    dropping the pool there does not join the parent's workers (the child
    hung in vrc_thread_pool_free)."""
    import gc
    cam, cache, tfs, refs = one_cache()
    pool = vrc.ThreadPool(3)
    assert np.array_equal(cache.composite(tfs[0], threads=pool), refs[0])
    pid = os.fork()
    if pid == 0:  # the child: report by exit status only
        ok = False
        try:
            ok = np.array_equal(cache.composite(tfs[1], threads=pool), refs[1])
            del pool
            gc.collect()
        finally:
            os._exit(0 if ok else 1)
    deadline = time.time() + 30
    while time.time() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        time.sleep(0.02)
    else:
        os.kill(pid, 9)
        os.waitpid(pid, 0)
        raise AssertionError("the child hung")
    assert os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0, status
    assert np.array_equal(cache.composite(tfs[2], threads=pool), refs[2])  # the parent's pool still works
