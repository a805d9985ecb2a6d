"""The editor's message protocol, shared by the web server and the Jupyter
widget, and the latest-wins slot that keeps updates from queueing.

Messages from the page (JSON objects, "type" says which):

- ``hello``: answered with ``init`` (histogram, presets, TF, view, ...);
- ``update`` {id, tf?, tf_phase?, view? (with "phase": "drag" | "end"),
  light?}: merged into the current state and put into the slot; the worker
  renders the newest state only, so edits made while a frame is being made
  replace each other there instead of queueing (``dropped`` counts them).
  A view in the drag phase renders the coarse, lazily shaded cache
  (quality "coarse"); ``tf_phase`` "drag" (a control point being dragged;
  "end", the default, on release and for any other edit) the full cache's
  every k-th ray (quality "grid", Session.render); anything else the full
  cache. A full build reports ``progress`` and is cancelled when a newer
  update arrives;
- ``preset`` {name}, ``load_tf`` {name, data (base64)}: answered with
  ``tf`` {tf} (the page then sends an update);
- ``save_tf`` {format, tf}: answered with ``file`` {name, mime, text};
- ``drawn`` {id, draw_ms, total_ms}: the page's timing of a frame, the last
  1000 kept in ``timings``.

Frames go out through ``emit_frame(meta, png)``, meta {type: "frame", id,
quality, width, height, build_ms, composite_ms, encode_ms, server_ms,
dropped}; other replies through ``emit_json``. Errors become ``error``
{message}.
"""

import threading
import time

import vrc


def _number(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError("update: %s must be a number, not %r" % (what, value))
    return value


def _checked_update(msg):
    """The parts of an update that replace the state, checked first: a view
    or light of the wrong shape kept there would fail every later frame."""
    out = {"id": _number(msg.get("id", 0), "id")}
    if out["id"] != out["id"] or abs(out["id"]) > 2 ** 53:
        raise ValueError("update: id %r is not an integer" % (out["id"],))
    out["id"] = int(out["id"])
    if "tf" in msg:  # the Session reads it (and refuses it: the next tf replaces it)
        out["tf"] = msg["tf"]
    if "view" in msg:
        view = msg["view"]
        if not isinstance(view, dict) or "azimuth" not in view or "elevation" not in view:
            raise TypeError("update: view must be an object with azimuth and elevation, not %r" % (view,))
        for k in ("azimuth", "elevation", "zoom", "roll"):
            if k in view:
                _number(view[k], "view " + k)
        out["view"] = view
    if "light" in msg:
        light = msg["light"]
        if light is not None and (not isinstance(light, list) or len(light) != 2):
            raise TypeError("update: light must be [azimuth, elevation] or null, not %r" % (light,))
        for v in light or ():
            _number(v, "light")
        out["light"] = light
    return out


class LatestSlot:
    """Holds at most one pending item: put() replaces what is there."""

    def __init__(self):
        self._cond = threading.Condition()
        self._item = None
        self._closed = False
        self.dropped = 0

    def put(self, item):
        with self._cond:
            if self._item is not None:
                self.dropped += 1
            self._item = item
            self._cond.notify()

    def pending(self):
        with self._cond:
            return self._item is not None

    def take(self):
        """The newest item, waiting for one; None once closed."""
        with self._cond:
            while self._item is None and not self._closed:
                self._cond.wait()
            item, self._item = self._item, None
            return item

    def close(self):
        with self._cond:
            self._closed = True
            self._cond.notify_all()


class Controller:
    """Runs one page's messages against a Session. emit_json(dict) and
    emit_frame(meta, png) may be called from the worker thread."""

    def __init__(self, session, emit_json, emit_frame):
        self.session = session
        self.emit_json = emit_json
        self.emit_frame = emit_frame
        self.state = {"tf": session.tf, "view": dict(session.view, phase="end"),
                      "light": session.default_light(), "id": 0}
        self.slot = LatestSlot()
        self.timings = []
        self._worker = threading.Thread(target=self._run, name="vrc-view-render", daemon=True)
        self._worker.start()

    def close(self):
        self.slot.close()

    def handle(self, msg):
        """One message from the page."""
        try:
            kind = msg.get("type")
            if kind == "hello":
                self.emit_json(self.session.init_message())
            elif kind == "update":
                self.state.update(_checked_update(msg))
                # each update says whether it is a TF drag's: a release or any
                # other edit without it gets a full frame
                self.state["tf_phase"] = "drag" if msg.get("tf_phase") == "drag" else "end"
                self.state["received"] = time.perf_counter()
                self.slot.put(dict(self.state))
            elif kind == "preset":
                self.emit_json({"type": "tf", "tf": self.session.preset_state(str(msg["name"])),
                                "name": str(msg["name"])})
            elif kind == "load_tf":
                self.emit_json({"type": "tf", "tf": self.session.state_from_file(msg.get("name"), msg["data"]),
                                "name": msg.get("name")})
            elif kind == "save_tf":
                self.emit_json(self.session.save_tf(msg["tf"], str(msg.get("format", "vrc"))))
            elif kind == "drawn":
                # the timing's numbers alone: a message may carry up to
                # MAX_MESSAGE bytes of anything else, 1000 times over
                self.timings.append({k: float(msg[k]) if isinstance(msg.get(k), (int, float)) else None
                                     for k in ("id", "draw_ms", "total_ms")})
                del self.timings[:-1000]  # the recent ones; a long session must not grow
            else:
                raise ValueError("unknown message type %r" % (kind,))
        except Exception as e:  # noqa: BLE001 - any message gets an answer, and the page's connection stays
            self.emit_json({"type": "error", "message": "%s: %s" % (type(e).__name__, e),
                            "request": msg.get("type") if isinstance(msg, dict) else None})

    def _run(self):
        while True:
            state = self.slot.take()
            if state is None:
                return
            self._render(state)

    def _render(self, state):
        view = state["view"]
        if view.get("phase") == "drag":
            quality = "coarse"
        elif state.get("tf_phase") == "drag":
            quality = "grid"
        else:
            quality = "full"
        last = [0.0]

        def progress(fraction):
            if fraction - last[0] >= 0.02 or fraction >= 1.0:
                last[0] = fraction
                self.emit_json({"type": "progress", "id": state["id"], "fraction": fraction})
            return self.slot.pending()  # a newer update cancels the build

        try:
            png, meta = self.session.render(state["tf"], view, state.get("light"), quality, progress)
        except vrc.Cancelled:
            self.emit_json({"type": "cancelled", "id": state["id"]})
            return
        except Exception as e:  # noqa: BLE001 - the worker serves the page's next update too
            self.emit_json({"type": "error", "message": "%s: %s" % (type(e).__name__, e), "id": state["id"]})
            return
        meta.update(type="frame", id=state["id"], dropped=self.slot.dropped,
                    server_ms=(time.perf_counter() - state["received"]) * 1e3)
        self.emit_frame(meta, png)
