"""The local web server of vrc.view (aiohttp).

aiohttp, because one well-kept library serves both the static page and the
WebSocket from one asyncio loop, without a separate ASGI server (Starlette
needs uvicorn and a WebSocket library beside it); Debian packages it too
(python3-aiohttp).

Every request, HTTP or WebSocket, must carry the random ``token`` of the
printed URL as a query parameter; anything else gets 403. The server binds
127.0.0.1 and a random free port unless told otherwise.

WebSocket compression (permessage-deflate, aiohttp's default) is off: the
frames are PNG already, and deflating each again cost more than it saved
(a 512^2 frame of 190 KB took 10.2 to 10.6 ms from the server's send to
the page's handler, 2.9 to 3.5 ms without: tests/bench/view_latency.py,
two runs of each in turn).
"""

import asyncio
import hmac
import json
import os
import secrets
import struct

from aiohttp import WSMsgType, web

from .controller import Controller

STATIC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "static")
_STATIC_FILES = {"index.html": "text/html", "view.js": "text/javascript", "view.css": "text/css"}
MAX_MESSAGE = 32 << 20  # a dropped TF file travels as base64 in one message
# aiohttp 3.9+ warns of str keys of an app (NotAppKeyWarning); 3.8 has no AppKey
CONTROLLERS = web.AppKey("controllers", set) if hasattr(web, "AppKey") else "controllers"


def pack_frame(meta, png):
    """One binary WebSocket message: a 4-byte big-endian length, the
    meta JSON, the PNG bytes."""
    head = json.dumps(meta).encode("utf-8")
    return struct.pack(">I", len(head)) + head + png


def make_app(session, token):
    @web.middleware
    async def require_token(request, handler):
        given = request.query.get("token", "")
        if not hmac.compare_digest(given.encode(), token.encode()):
            raise web.HTTPForbidden(text="vrc view: this URL needs the token the server printed\n")
        return await handler(request)

    async def index(request):
        return web.FileResponse(os.path.join(STATIC, "index.html"), headers={"Cache-Control": "no-store"})

    async def static(request):
        name = request.match_info["name"]
        if name not in _STATIC_FILES:
            raise web.HTTPNotFound()
        with open(os.path.join(STATIC, name), "rb") as f:
            body = f.read()
        return web.Response(body=body, content_type=_STATIC_FILES[name], headers={"Cache-Control": "no-store"})

    async def websocket(request):
        ws = web.WebSocketResponse(max_msg_size=MAX_MESSAGE, compress=False)
        await ws.prepare(request)
        loop = asyncio.get_running_loop()

        def send_soon(coro_fn, *args):
            def go():
                if not ws.closed:
                    asyncio.ensure_future(coro_fn(*args))
            loop.call_soon_threadsafe(go)

        ctl = Controller(session,
                         emit_json=lambda m: send_soon(ws.send_str, json.dumps(m)),
                         emit_frame=lambda meta, png: send_soon(ws.send_bytes, pack_frame(meta, png)))
        request.app[CONTROLLERS].add(ctl)
        try:
            async for msg in ws:
                if msg.type == WSMsgType.TEXT:
                    try:
                        data = json.loads(msg.data)
                    except (ValueError, RecursionError):  # deep nesting: RecursionError
                        await ws.send_str(json.dumps({"type": "error", "message": "not JSON"}))
                        continue
                    if isinstance(data, dict):
                        ctl.handle(data)
                elif msg.type == WSMsgType.ERROR:
                    break
        finally:
            ctl.close()
            request.app[CONTROLLERS].discard(ctl)
        return ws

    app = web.Application(middlewares=[require_token], client_max_size=MAX_MESSAGE)
    app[CONTROLLERS] = set()
    app.router.add_get("/", index)
    app.router.add_get("/static/{name}", static)
    app.router.add_get("/ws", websocket)
    return app


async def start(session, host="127.0.0.1", port=0, token=None):
    """Start serving; returns (runner, url). Stop with `await runner.cleanup()`."""
    token = token or secrets.token_urlsafe(18)
    runner = web.AppRunner(make_app(session, token), access_log=None)
    await runner.setup()
    site = web.TCPSite(runner, host, port)
    await site.start()
    bound = runner.addresses[0]
    shown = "[%s]" % bound[0] if ":" in bound[0] else bound[0]
    return runner, "http://%s:%d/?token=%s" % (shown, bound[1], token)


def serve(session, host="127.0.0.1", port=0, open_browser=False, token=None, on_url=None):
    """Run the server until interrupted; prints (or hands on_url) the URL."""
    async def main():
        runner, url = await start(session, host, port, token)
        if on_url:
            on_url(url)
        else:
            print("vrc view: open %s" % url, flush=True)
        if open_browser:
            import webbrowser
            webbrowser.open(url)
        try:
            await asyncio.Event().wait()
        finally:
            await runner.cleanup()

    try:
        asyncio.run(main())
    except KeyboardInterrupt:
        pass
