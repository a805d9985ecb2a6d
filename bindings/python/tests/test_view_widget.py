"""vrc.view.Editor, the Jupyter widget: the same page script and protocol as
the server, frames sent as comm buffers (no files). Exercised without a
kernel by calling its message handler and catching what it sends."""

import io
import time

import numpy as np
import pytest

import vrc

pytest.importorskip("anywidget", reason="anywidget is not installed")
PIL = pytest.importorskip("PIL.Image")


def test_editor_widget_speaks_the_protocol(monkeypatch):
    from vrc.view import Editor
    ed = Editor(vrc.Volume.phantom("shepp_logan", 32), size=48)
    sent = []
    monkeypatch.setattr(ed, "send", lambda content, buffers=None: sent.append((content, buffers)))
    assert "export default" in str(ed._esm) and "createEditor" in str(ed._esm)  # the page script
    ed._on_msg(ed, {"type": "hello"}, [])
    init = sent[-1][0]
    assert init["type"] == "init" and init["size"] == 48
    ed._on_msg(ed, {"type": "update", "id": 3, "tf": init["tf"], "view": init["view"]}, [])
    t0 = time.time()
    while not any(c.get("type") == "frame" for c, _ in sent) and time.time() - t0 < 30:
        time.sleep(0.02)
    meta, buffers = next((c, b) for c, b in sent if c.get("type") == "frame")
    assert meta["id"] == 3
    img = np.asarray(PIL.open(io.BytesIO(buffers[0])))
    assert img.shape == (48, 48, 4) and img[..., 3].max() > 0
    assert isinstance(ed.tf, vrc.TransferFunction)
    ed.close()
