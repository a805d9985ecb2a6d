"""The Jupyter example is a valid notebook whose code cells compile (it is
not executed here: it needs ipywidgets and a front end)."""

import json
import os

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
                   "vrc.Cache.build(", "composite: %.2f ms"):
        assert needle in allsrc, needle
