"""vrc.view: an interactive transfer-function editor for a volume.

- ``python -m vrc.view VOLUME`` (or ``vrc-view VOLUME``): a local web page
  served by aiohttp on 127.0.0.1 (see :mod:`vrc.view.server`);
- ``vrc.view.Editor(volume)``: the same page as a Jupyter widget
  (anywidget), no files written.

Both run the same :class:`Session` (volume, caches, the one place a TF
becomes a PNG frame) through the same :class:`Controller` (the message
protocol and the latest-wins slot), and the same page script
(static/view.js).
"""

from .session import Session, load_volume
from .controller import Controller, LatestSlot

__all__ = ["Session", "load_volume", "Controller", "LatestSlot", "Editor"]


def __getattr__(name):
    if name == "Editor":  # needs anywidget; imported on first use
        from .widget import Editor
        return Editor
    raise AttributeError(name)
