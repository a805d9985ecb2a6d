"""The binding's trimmed declarations agree with the real headers and the
library: struct layouts (checked by compiling a C program against
include/vrc), and the function list against lib/vrc.map."""

import os
import re
import shutil
import subprocess

import pytest

import vrc
from vrc import _cdef, _lib
from conftest import REPO_ROOT

INCLUDE = os.path.join(REPO_ROOT, "include")
MAP = os.path.join(REPO_ROOT, "lib", "vrc.map")


def _declared_functions():
    text = _cdef.CORE + "".join(_cdef.OPTIONAL)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return set(re.findall(r"\b(vrc_\w+)\s*\(", text)) - {"vrc_progress_cb"}


def _map_symbols():
    text = re.sub(r"/\*.*?\*/", "", open(MAP).read(), flags=re.S)
    return set(re.findall(r"^\s*(vrc_\w+)\s*;", text, flags=re.M))


def test_struct_layouts_match_headers(tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
    if cc is None:
        pytest.skip("no C compiler to check the struct layouts with")
    if not os.path.isdir(os.path.join(INCLUDE, "vrc")):
        pytest.skip("headers not found at %s (installed package?)" % INCLUDE)
    headers = sorted({h for h in _cdef.STRUCTS.values()
                      if os.path.exists(os.path.join(INCLUDE, h))})
    lines = ["#include <stdio.h>", "#include <stddef.h>"]
    lines += ['#include "%s"' % h for h in headers]
    lines.append("int main(void) {")
    expected = []
    for name, header in sorted(_cdef.STRUCTS.items()):
        if header not in headers:
            continue
        t = _lib.ffi.typeof(name)
        lines.append('printf("%%s %%zu\\n", "%s", sizeof(%s));' % (name, name))
        expected.append("%s %d" % (name, _lib.ffi.sizeof(t)))
        for field, _ in t.fields:
            lines.append('printf("%%s.%%s %%zu\\n", "%s", "%s", offsetof(%s, %s));'
                         % (name, field, name, field))
            expected.append("%s.%s %d" % (name, field, _lib.ffi.offsetof(t, field)))
    lines.append("return 0; }")
    src = tmp_path / "layout.c"
    src.write_text("\n".join(lines))
    exe = tmp_path / "layout"
    subprocess.run([cc, "-std=c99", "-I", INCLUDE, "-I", os.path.join(INCLUDE, "vrc"),
                    str(src), "-o", str(exe)], check=True)
    got = subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout.split("\n")
    assert [g for g in got if g] == expected
    assert len(expected) > 40


def test_declared_functions_are_exported():
    if not os.path.exists(MAP):
        pytest.skip("lib/vrc.map not found (installed package?)")
    declared = _declared_functions()
    exported = _map_symbols()
    assert declared - exported == set(), "declared in _cdef.py but not in lib/vrc.map"
    assert exported - declared == set(), "in lib/vrc.map but not bound in vrc/_cdef.py"


def test_core_functions_resolve():
    core = set(re.findall(r"\b(vrc_\w+)\s*\(", _cdef.CORE)) - {"vrc_progress_cb"}
    missing = [f for f in sorted(core) if not vrc.has_function(f)]
    assert not missing
    assert not vrc.has_function("vrc_no_such_function")


def test_versions():
    assert isinstance(vrc.library_version, tuple) and len(vrc.library_version) == 3
    assert vrc.library_version_string() == "%d.%d.%d" % vrc.library_version
    assert os.path.exists(vrc.library_path) or not os.path.isabs(vrc.library_path)
