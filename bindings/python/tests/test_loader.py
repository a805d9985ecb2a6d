"""The library search order: VRC_LIBRARY, then the package's folder, then
the system. Each case runs a fresh interpreter on a copy of the package."""

import os
import shutil
import subprocess
import sys

import pytest

import vrc
from conftest import PKG_ROOT


def _real_library():
    p = vrc.library_path
    return os.path.realpath(p) if os.sep in p and os.path.exists(p) else None


@pytest.fixture
def pkg_copy(tmp_path):
    """A copy of the vrc package (no library inside) in tmp_path/site."""
    site = tmp_path / "site"
    shutil.copytree(os.path.join(PKG_ROOT, "vrc"), site / "vrc",
                    ignore=shutil.ignore_patterns("__pycache__", "libvrc*"))
    return site


def _run(site, env_extra, code="import vrc; print(vrc.library_path)"):
    env = {k: v for k, v in os.environ.items()
           if k not in ("VRC_LIBRARY", "PYTHONPATH", "LD_LIBRARY_PATH")}
    env["PYTHONPATH"] = str(site)
    env.update(env_extra)
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          cwd=str(site))


def test_env_var_first(pkg_copy, tmp_path):
    lib = _real_library()
    if lib is None:
        pytest.skip("the tests loaded libvrc through the system search")
    # A library beside the package loses against VRC_LIBRARY.
    shutil.copy(lib, pkg_copy / "vrc" / "libvrc.so.0")
    other = tmp_path / "elsewhere"
    other.mkdir()
    shutil.copy(lib, other / "libvrc.so.0")
    r = _run(pkg_copy, {"VRC_LIBRARY": str(other / "libvrc.so.0")})
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(other / "libvrc.so.0")


def test_env_var_bad_path_is_an_error(pkg_copy, tmp_path):
    lib = _real_library()
    if lib is not None:
        shutil.copy(lib, pkg_copy / "vrc" / "libvrc.so.0")
    r = _run(pkg_copy, {"VRC_LIBRARY": str(tmp_path / "nope.so")})
    assert r.returncode != 0
    assert "ImportError" in r.stderr and "VRC_LIBRARY" in r.stderr and "nope.so" in r.stderr


def test_package_folder_second(pkg_copy):
    lib = _real_library()
    if lib is None:
        pytest.skip("the tests loaded libvrc through the system search")
    shutil.copy(lib, pkg_copy / "vrc" / "libvrc.so.0")
    r = _run(pkg_copy, {}, "import vrc, numpy as np\n"
             "v = vrc.Volume(np.zeros((2, 2, 2), np.uint8))\n"
             "print(vrc.library_path)")
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == str(pkg_copy / "vrc" / "libvrc.so.0")


def test_system_last(pkg_copy, tmp_path):
    lib = _real_library()
    if lib is None:
        pytest.skip("the tests loaded libvrc through the system search")
    d = tmp_path / "syslib"
    d.mkdir()
    shutil.copy(lib, d / "libvrc.so.0")
    r = _run(pkg_copy, {"LD_LIBRARY_PATH": str(d)})
    assert r.returncode == 0, r.stderr
    # Not an absolute path: the dynamic loader resolved the name.
    assert r.stdout.strip() in ("libvrc.so.0", "libvrc.so")


def test_not_found_message(pkg_copy):
    r = _run(pkg_copy, {"LD_LIBRARY_PATH": ""})
    if r.returncode == 0:
        pytest.skip("a libvrc is installed system-wide: %s" % r.stdout.strip())
    assert "ImportError" in r.stderr and "VRC_LIBRARY" in r.stderr
