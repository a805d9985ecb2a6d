"""The meson-python build stays in step with the repository: the
subproject's symlinks cover what the root meson.build enters, and every
module of the package is installed."""

import os
import re

import pytest

from conftest import PKG_ROOT, REPO_ROOT

SUB = os.path.join(PKG_ROOT, "subprojects", "vrc")


def _root_meson():
    path = os.path.join(REPO_ROOT, "meson.build")
    if not os.path.exists(path):
        pytest.skip("not in a source checkout")
    return open(path).read()


def test_subproject_links_resolve_to_the_repository():
    _root_meson()
    for name in os.listdir(SUB):
        link = os.path.join(SUB, name)
        assert os.path.islink(link), name
        assert os.path.realpath(link) == os.path.realpath(os.path.join(REPO_ROOT, name)), name
        assert os.path.exists(link), "dangling: %s" % name


def test_subproject_has_every_folder_the_root_build_enters():
    text = re.sub(r"#.*", "", _root_meson())
    # Folders entered only for the test suites are not needed (tests=false).
    entered = {m.split("/")[0] for m in re.findall(r"subdir\(\s*'([^']+)'\s*\)", text)}
    entered -= {"tests", "fuzz"}
    files = {"meson.build"}
    for opt in ("meson_options.txt", "meson.options"):
        if os.path.exists(os.path.join(REPO_ROOT, opt)):
            files.add(opt)
    missing = sorted(n for n in entered | files if not os.path.exists(os.path.join(SUB, n)))
    assert not missing, "add symlinks in bindings/python/subprojects/vrc for: %s" % missing


def test_every_module_is_installed():
    """Every module and page file under vrc/ (vrc.view's static page too)."""
    build = open(os.path.join(PKG_ROOT, "meson.build")).read()
    kinds = (".py", ".html", ".js", ".css")
    listed = {f for f in re.findall(r"'vrc/([\w./]+)'", build) if f.endswith(kinds)}
    top = os.path.join(PKG_ROOT, "vrc")
    present = set()
    for folder, dirs, files in os.walk(top):
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        for f in files:
            if f.endswith(kinds):
                present.add(os.path.relpath(os.path.join(folder, f), top).replace(os.sep, "/"))
    assert listed == present


def test_wheel_is_tagged_py3_none_platform():
    """meson-python tags a wheel py3-none-<platform> when nothing lands in
    platlib: the Python sources go to purelib and libvrc to libdir (bundled
    as .vrc.mesonpy.libs), which vrc/_lib.py searches."""
    build = re.sub(r"#.*", "", open(os.path.join(PKG_ROOT, "meson.build")).read())
    assert "pure : false" not in build
    assert "install_dir : get_option('libdir')" in build
    lib = open(os.path.join(PKG_ROOT, "vrc", "_lib.py")).read()
    assert ".vrc.mesonpy.libs" in lib
