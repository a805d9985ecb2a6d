"""vrc.view.Editor: the editor page as a Jupyter widget (anywidget).

The widget loads the page's own script (static/view.js) and speaks the
same protocol as the web server, over the widget's comm instead of a
WebSocket: JSON messages both ways, frames as a message with the PNG in a
binary buffer. Nothing is written to disk."""

import os

import anywidget

from .controller import Controller
from .session import Session

_STATIC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "static")


class Editor(anywidget.AnyWidget):
    """``Editor(volume, size=384, ...)``: the TF editor of a vrc.Volume
    (keyword arguments as vrc.view.Session), or ``Editor(session=s)``."""

    _esm = os.path.join(_STATIC, "view.js")
    _css = os.path.join(_STATIC, "view.css")

    def __init__(self, volume=None, *, session=None, size=384, **session_args):
        super().__init__()
        if session is None:
            session = Session(volume, size=size, **session_args)
        self.session = session
        self.controller = Controller(session, emit_json=self._send_json, emit_frame=self._send_frame)
        self.on_msg(self._on_msg)

    @property
    def tf(self):
        """The current TF as a vrc.TransferFunction."""
        return self.session.tf_from_state(self.session.tf)

    def _send_json(self, msg):
        self.send(msg)

    def _send_frame(self, meta, png):
        self.send(meta, buffers=[png])

    def _on_msg(self, _widget, content, _buffers):
        if isinstance(content, dict):
            self.controller.handle(content)

    def close(self):
        self.controller.close()
        super().close()
