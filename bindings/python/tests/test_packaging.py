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
    build = open(os.path.join(PKG_ROOT, "meson.build")).read()
    listed = set(re.findall(r"'vrc/([\w.]+\.py)'", build))
    present = {f for f in os.listdir(os.path.join(PKG_ROOT, "vrc")) if f.endswith(".py")}
    assert listed == present
