"""The Jupyter example is a valid notebook whose code cells compile, and its
code cells run (without a front end: the widgets are made, not shown) when
ipywidgets and anywidget are installed. It writes no files."""

import json
import os

import pytest

import vrc

from conftest import PKG_ROOT

NOTEBOOK = os.path.join(PKG_ROOT, "examples", "tf_editor.ipynb")


def test_notebook_is_valid_and_compiles():
    with open(NOTEBOOK, encoding="utf-8") as f:
        nb = json.load(f)
    assert nb["nbformat"] == 4
    assert nb["metadata"]["kernelspec"]["language"] == "python"
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert len(code) >= 3
    for i, cell in enumerate(code):
        assert cell["outputs"] == [] and cell["execution_count"] is None
        src = "".join(cell["source"])
        compile(src, "%s[code cell %d]" % (NOTEBOOK, i), "exec")
    allsrc = "\n".join("".join(c["source"]) for c in code)
    # The parts the example promises: sliders that re-composite and a time.
    for needle in ("ipywidgets", "FloatSlider", ".observe(", "cache.composite(",
                   "vrc.Cache.build(", "composite: %.2f ms", "vrc.view.Editor(", "encode_png("):
        assert needle in allsrc, needle
    # frames are encoded in memory: no temporary files any more
    for banned in ("tempfile", "write_png", "open("):
        assert banned not in allsrc, banned


def test_notebook_cells_run(tmp_path, monkeypatch):
    pytest.importorskip("ipywidgets")
    pytest.importorskip("anywidget")
    with open(NOTEBOOK, encoding="utf-8") as f:
        nb = json.load(f)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("VRC_DATA_DIR", str(tmp_path))  # no CT head: the phantom, quickly
    env = {"__name__": "__notebook__"}
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            exec(compile("".join(cell["source"]), NOTEBOOK, "exec"), env)
    assert env["view"].value[:8] == b"\x89PNG\r\n\x1a\n"
    assert isinstance(env["editor"].tf, vrc.TransferFunction)
    env["editor"].close()
    assert os.listdir(tmp_path) == []
