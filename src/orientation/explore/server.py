"""The HTTP server of ``orientation explore``: its own static files and the JSON API, on loopback.

Only the files listed in :data:`STATIC` are served, read once from the package when the
server starts; any other path is a 404, so no request can reach another file. Every
request is checked before it is answered: the Host header must name this server (a page
of another site that resolves its name to 127.0.0.1 gets a 400), a POST must come from
this server's own page if it says where it comes from (Origin), carry JSON
(``Content-Type: application/json``) of a declared length of at most :data:`MAX_BODY`
bytes, and decode to an object. Every error is answered with a 4xx status and a JSON body
``{"error": "..."}`` (422 also names the ``index`` of the number to blame), never a
traceback; the connection is then closed.
"""

from __future__ import annotations

import json
import socket
import sys
import threading
import traceback
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from typing import Any, Callable
from urllib.parse import urlsplit

from .. import __version__
from . import api

__all__ = ["ExploreServer", "STATIC", "MAX_BODY", "HOST"]

HOST = "127.0.0.1"
MAX_BODY = 64 * 1024
"""Largest request body accepted, in bytes (the page's largest request is under 4 KiB)."""

STATIC = {
    "/": "index.html",
    "/index.html": "index.html",
    "/explore.css": "explore.css",
    "/explore.js": "explore.js",
    "/scene.js": "scene.js",
    "/three/three.module.js": "three/three.module.js",
    "/three/three.core.js": "three/three.core.js",
    "/three/LICENSE": "three/LICENSE",
}
"""URL path -> file under the package's ``static`` folder: everything the server serves."""

_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    "": "text/plain; charset=utf-8",
}
_GET_API: dict[str, Callable[[], dict[str, Any]]] = {"/api/info": api.info}
_POST_API: dict[str, Callable[[Any], dict[str, Any]]] = {"/api/convert": api.convert, "/api/interpolate": api.interpolate}
_HEADERS = {
    "X-Content-Type-Options": "nosniff",
    "Referrer-Policy": "no-referrer",
    "Cross-Origin-Resource-Policy": "same-origin",
    "Content-Security-Policy": "default-src 'self'; img-src 'self' data: blob:; frame-ancestors 'none'",
    "Cache-Control": "no-cache",
}


def _load_static() -> dict[str, tuple[bytes, str]]:
    folder = resources.files(__package__) / "static"
    files = {}
    for url, name in STATIC.items():
        suffix = name[name.rfind(".") :] if "." in name.rsplit("/", 1)[-1] else ""
        files[url] = (folder.joinpath(*name.split("/")).read_bytes(), _TYPES[suffix])
    return files


class _Reject(Exception):
    """An HTTP error answered with a JSON message."""

    def __init__(self, status: HTTPStatus, message: str, **extra: Any) -> None:
        super().__init__(message)
        self.status, self.extra = status, extra


class ExploreServer(ThreadingHTTPServer):
    """The explorer's server, bound to 127.0.0.1 (``port`` 0: a free port, see :attr:`url`).

    Serve with ``serve_forever()`` and stop with ``shutdown()`` from another thread, then
    ``server_close()``; also a context manager.
    """

    daemon_threads = True

    def __init__(self, port: int = 0) -> None:
        self.files = _load_static()
        super().__init__((HOST, port), _Handler)
        self.port = self.server_address[1]
        self.hosts = {f"{HOST}:{self.port}", f"localhost:{self.port}"}
        self.origins = {f"http://{h}" for h in self.hosts}

    @property
    def url(self) -> str:
        return f"http://{HOST}:{self.port}/"


class _Handler(BaseHTTPRequestHandler):
    server: ExploreServer
    server_version = f"orientation-explore/{__version__}"
    protocol_version = "HTTP/1.1"
    timeout = 30  # seconds a client may take to send its request
    _rejected = False

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002
        pass  # a local tool: no access log on the terminal

    def __getattr__(self, name: str) -> Any:
        # BaseHTTPRequestHandler answers a method it has no do_X for with 501; any method
        # other than GET, HEAD and POST is one this server does not allow: 405.
        if name.startswith("do_"):
            return self._not_allowed
        raise AttributeError(name)

    def do_GET(self) -> None:
        self._answer(self._get)

    def do_HEAD(self) -> None:
        self._answer(self._get)

    def do_POST(self) -> None:
        self._answer(self._post)

    def _not_allowed(self) -> None:
        self._answer(self._reject_method)

    # -- routing -------------------------------------------------------------------------

    def _path(self) -> str:
        host = self.headers.get("Host", "")
        if host not in self.server.hosts:
            expected = f"{HOST}:{self.server.port}"
            raise _Reject(HTTPStatus.BAD_REQUEST, f"unexpected Host header {host[:100]!r}; expected {expected}")
        return urlsplit(self.path).path

    def _allow(self, path: str) -> str:
        if path in self.server.files or path in _GET_API:
            return "GET, HEAD"
        if path in _POST_API:
            return "POST"
        raise _Reject(HTTPStatus.NOT_FOUND, f"no such file or endpoint: {path[:200]!r}")

    def _reject_method(self) -> None:
        path = self._path()
        allow = self._allow(path)
        raise _Reject(HTTPStatus.METHOD_NOT_ALLOWED, f"{self.command} is not allowed on {path}; use {allow}",
                      headers={"Allow": allow})  # fmt: skip

    def _get(self) -> None:
        path = self._path()
        if path in self.server.files:
            body, kind = self.server.files[path]
            self._send(HTTPStatus.OK, body, kind)
        elif path in _GET_API:
            self._send_json(HTTPStatus.OK, _GET_API[path]())
        else:
            self._reject_method()

    def _post(self) -> None:
        path = self._path()
        if path not in _POST_API:
            self._reject_method()
        origin = self.headers.get("Origin")
        if origin is not None and origin not in self.server.origins:
            raise _Reject(HTTPStatus.FORBIDDEN, f"requests from {origin[:100]!r} are not served; use {self.server.url}")
        self._send_json(HTTPStatus.OK, _POST_API[path](self._json_body()))

    def _json_body(self) -> Any:
        kind = self.headers.get("Content-Type", "")
        if kind.split(";")[0].strip().lower() != "application/json":
            raise _Reject(HTTPStatus.UNSUPPORTED_MEDIA_TYPE, f"expected Content-Type application/json, got {kind!r}")
        if "Transfer-Encoding" in self.headers:
            raise _Reject(HTTPStatus.LENGTH_REQUIRED, "expected a body with Content-Length, got Transfer-Encoding")
        length = self.headers.get("Content-Length")
        if length is None:
            raise _Reject(HTTPStatus.LENGTH_REQUIRED, "expected a Content-Length header")
        if not (length.isascii() and length.isdigit()):
            raise _Reject(HTTPStatus.BAD_REQUEST, f"expected Content-Length to be a byte count, got {length[:40]!r}")
        if int(length) > MAX_BODY:
            raise _Reject(HTTPStatus.REQUEST_ENTITY_TOO_LARGE,
                          f"request body of {int(length)} bytes; at most {MAX_BODY} are accepted")  # fmt: skip
        raw = self.rfile.read(int(length))
        if len(raw) != int(length):
            raise _Reject(HTTPStatus.BAD_REQUEST, f"body ended after {len(raw)} of {int(length)} bytes")
        try:
            return json.loads(raw.decode("utf-8"), parse_constant=_no_constant)
        except UnicodeDecodeError as exc:
            raise _Reject(HTTPStatus.BAD_REQUEST, f"expected a UTF-8 body: {exc}") from None
        except json.JSONDecodeError as exc:
            raise _Reject(HTTPStatus.BAD_REQUEST, f"malformed JSON: {exc}") from None
        except RecursionError:
            raise _Reject(HTTPStatus.BAD_REQUEST, "malformed JSON: nested too deeply") from None

    # -- answering -----------------------------------------------------------------------

    def _answer(self, handler: Callable[[], None]) -> None:
        try:
            handler()
        except _Reject as exc:
            self._error(exc.status, str(exc), **exc.extra)
        except api.BadRequest as exc:
            self._error(HTTPStatus.BAD_REQUEST, str(exc))
        except api.Invalid as exc:
            self._error(HTTPStatus.UNPROCESSABLE_ENTITY, str(exc), body={"index": exc.index})
        except Exception as exc:  # a bug: say so, without a traceback to the page
            traceback.print_exc(file=sys.stderr)
            self._error(HTTPStatus.INTERNAL_SERVER_ERROR, f"internal error: {type(exc).__name__}: {exc}")

    def send_error(self, code: int, message: str | None = None, explain: str | None = None) -> None:
        # Called by the base class for requests it cannot parse (bad request line, headers too
        # long), before it knows the client's HTTP version: answer with a status line anyway.
        if self.request_version == "HTTP/0.9":
            self.request_version = "HTTP/1.0"
        self._error(HTTPStatus(code), message or HTTPStatus(code).phrase)

    def finish(self) -> None:
        super().finish()
        if self.close_connection and self._rejected:
            self._drain()

    def _drain(self) -> None:
        """Read what the client still sends (a refused body) before the socket closes.

        Closing a socket with unread input makes the kernel reset the connection, and the
        client may then lose the answer; so: end our side, and read until the client closes
        (at most 1 MiB, or 1 s).
        """
        try:
            self.connection.shutdown(socket.SHUT_WR)
            self.connection.settimeout(1.0)
            left = 1 << 20
            while left > 0:
                chunk = self.connection.recv(min(left, 1 << 16))
                if not chunk:
                    break
                left -= len(chunk)
        except OSError:
            pass

    def _error(self, status: HTTPStatus, message: str, *, headers: dict[str, str] | None = None,
               body: dict[str, Any] | None = None) -> None:  # fmt: skip
        self.close_connection = True  # the rest of a rejected request may still be in the socket
        self._rejected = True
        self._send_json(status, {"error": message, **(body or {})}, {"Connection": "close", **(headers or {})})

    def _send_json(self, status: HTTPStatus, obj: Any, headers: dict[str, str] | None = None) -> None:
        body = json.dumps(obj, allow_nan=False, separators=(",", ":")).encode()
        self._send(status, body, "application/json", headers)

    def _send(self, status: HTTPStatus, body: bytes, kind: str, headers: dict[str, str] | None = None) -> None:
        self.send_response(status)
        for key, value in {**_HEADERS, "Content-Type": kind, "Content-Length": str(len(body)), **(headers or {})}.items():
            self.send_header(key, value)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)


def _no_constant(name: str) -> Any:
    raise _Reject(HTTPStatus.BAD_REQUEST, f"malformed JSON: {name} is not a JSON number")


def serve(port: int = 0, *, open_browser: bool = True, out: Any = None) -> None:
    """Run the explorer on 127.0.0.1 until Ctrl-C (or SIGTERM): print its address, open a browser.

    Parameters
    ----------
    port : int
        0 picks a free port.
    open_browser : bool
        Open the page in the default browser (in the background, so a text-mode browser
        does not hold the server up).
    out : file, optional
        Where the address is printed (default stdout).
    """
    out = sys.stdout if out is None else out
    with ExploreServer(port) as server:
        try:
            print(f"orientation explore: serving {server.url} on {HOST} only (Ctrl-C to stop)", file=out, flush=True)
            threading.Thread(target=api.warm, daemon=True).start()
            if open_browser:
                import webbrowser

                threading.Thread(target=webbrowser.open, args=(server.url,), daemon=True).start()
            server.serve_forever(poll_interval=0.2)
        except KeyboardInterrupt:
            pass
    print("orientation explore: stopped", file=out, flush=True)
