"""Shared fixtures: small procedural volumes, cameras and TFs.

Run from the repository root:
    VRC_LIBRARY=build/lib/libvrc.so PYTHONPATH=bindings/python python3 -m pytest -q bindings/python/tests
(or with the package installed by pip, without either variable).
"""

import os

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
PKG_ROOT = os.path.dirname(HERE)            # bindings/python
REPO_ROOT = os.path.dirname(os.path.dirname(PKG_ROOT))

import vrc  # noqa: E402


def blob(n=32, dtype=np.uint8, seed=1):
    """A (Z, Y, X) volume: a few soft Gaussian blobs and a hard shell, so
    rays see air, gradients of every direction and steep edges."""
    rng = np.random.default_rng(seed)
    ax = np.linspace(-1.0, 1.0, n)
    z, y, x = np.meshgrid(ax, ax * 0.9, ax * 1.1, indexing="ij")
    d = np.zeros_like(x)
    for _ in range(5):
        c = rng.uniform(-0.5, 0.5, 3)
        s = rng.uniform(0.15, 0.35)
        d += rng.uniform(0.4, 1.0) * np.exp(-((x - c[0]) ** 2 + (y - c[1]) ** 2
                                               + (z - c[2]) ** 2) / (2 * s * s))
    r = np.sqrt(x * x + y * y + z * z)
    d += 0.8 * ((r > 0.75) & (r < 0.85))
    d = np.clip(d, 0.0, 1.0)
    if dtype == np.uint8:
        return np.ascontiguousarray((d * 255 + 0.5).astype(np.uint8))
    if dtype == np.uint16:
        return np.ascontiguousarray((d * 65535 + 0.5).astype(np.uint16))
    return np.ascontiguousarray((d * 1000.0 - 200.0).astype(np.float32))


@pytest.fixture(scope="session")
def voxels():
    return blob(32, np.uint8)


@pytest.fixture
def volume(voxels):
    return vrc.Volume(voxels)


@pytest.fixture
def camera(volume):
    return vrc.Camera.orbit(volume, 30, 20, 1.0, 48, 40)


def tf_ramp():
    return vrc.TransferFunction.from_points(
        color=[(0.0, 0.2, 0.3, 1.0), (0.5, 1.0, 0.6, 0.2), (1.0, 1.0, 1.0, 1.0)],
        opacity=[(0.1, 0.0), (0.6, 0.3), (1.0, 0.9)])


def tf_step():
    return vrc.TransferFunction.from_points(
        color=[(0.0, 1.0, 0.0, 0.0), (0.5, 1.0, 0.0, 0.0), (0.5, 0.0, 0.0, 1.0), (1.0, 0.0, 1.0, 1.0)],
        opacity=[(0.3, 0.0), (0.3, 0.8), (1.0, 0.8)])


def tf_random(entries=256, seed=3):
    rng = np.random.default_rng(seed)
    t = rng.uniform(0.0, 1.0, (entries, 4)).astype(np.float32)
    t[:, 3] *= 0.2
    return vrc.TransferFunction(t)


def tf_opaque():
    return vrc.TransferFunction.from_points(color=[(0, 0.9, 0.9, 0.8)])


TF_MAKERS = {"ramp": tf_ramp, "step": tf_step, "random": tf_random,
             "random_1024": lambda: tf_random(1024, 5), "opaque": tf_opaque}


@pytest.fixture
def tf():
    return tf_ramp()


def lib_dir():
    """The folder of the libvrc the tests loaded."""
    return os.path.dirname(os.path.abspath(vrc.library_path))


def skip_unless(function):
    if not vrc.has_function(function):
        pytest.skip("the loaded libvrc (%s) has no %s" % (vrc.library_path, function))



def data_file(name):
    """The path of `name` in VRC_DATA_DIR (../shared/data), or skip the
    test with the "SKIP (no data)" reason that ./run.sh test checks: with
    the folder present, nothing may skip for lack of it."""
    path = os.path.join(os.environ.get("VRC_DATA_DIR", ""), name)
    if not os.environ.get("VRC_DATA_DIR") or not os.path.isfile(path):
        pytest.skip("SKIP (no data): %s not found (set VRC_DATA_DIR to ../shared/data)" % path)
    return path


def build_or_fail(volume, camera, **opts):
    """Cache.build. Every storage, encoding, lazy shading and mix mode is
    always compiled into libvrc (it has no query for a feature compiled
    out), so vrc.Unsupported here is a failure, never a skip."""
    try:
        return vrc.Cache.build(volume, camera, **opts)
    except vrc.Unsupported as e:
        pytest.fail("libvrc refused %r as unsupported: %s" % (opts, e.message))
