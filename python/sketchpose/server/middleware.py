"""What wraps every exchange, outside FastAPI: the body size cap, the security headers, and
the end of a defect's exchange."""

from __future__ import annotations

from starlette.types import ASGIApp, Message, Receive, Scope, Send

from .errors import ApiError, error_response

__all__ = ["CONTENT_SECURITY_POLICY", "Guard"]

# blob: for connect-src: the page reads an uploaded GLB's embedded textures through blob
# URLs of its own making (three.js's loader fetches them).
CONTENT_SECURITY_POLICY = (
    "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
    "connect-src 'self' blob:; font-src 'self'; object-src 'none'; base-uri 'none'; "
    "form-action 'self'; frame-ancestors 'none'"
)
_SECURITY_HEADERS = [
    (b"content-security-policy", CONTENT_SECURITY_POLICY.encode()),
    (b"x-content-type-options", b"nosniff"),
    (b"referrer-policy", b"no-referrer"),
]


class Guard:
    """ASGI middleware: caps the request body (by Content-Length and while streaming), adds
    the security headers to every response, errors and 500s included, and keeps a defect
    that Starlette re-raises after answering from reaching uvicorn (which would log it a
    second time, without the request id)."""

    def __init__(self, app: ASGIApp, max_bytes: int) -> None:
        self.app, self.max_bytes = app, max_bytes

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        started = False

        async def send_with_headers(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
                message = {**message, "headers": [*message.get("headers", []), *_SECURITY_HEADERS]}
            await send(message)

        problem = f"the body is larger than the {self.max_bytes / 2**20:g} MiB limit"
        length = dict(scope.get("headers", [])).get(b"content-length")
        if length is not None and length.isdigit() and int(length) > self.max_bytes:
            too_large = error_response(413, "PayloadTooLarge", f"request: {problem}", field="request")
            await too_large(scope, receive, send_with_headers)
            return

        seen = 0

        async def counting_receive() -> Message:
            nonlocal seen
            received = await receive()
            if received["type"] == "http.request":
                seen += len(received.get("body", b""))
                if seen > self.max_bytes:
                    raise ApiError(413, "PayloadTooLarge", "request", problem)
            return received

        try:
            await self.app(scope, counting_receive, send_with_headers)
        except Exception:
            if not started:
                raise
            # errors._internal answered it and logged it with its request id.
