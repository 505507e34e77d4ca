"""A server that answers every HTTP/1.1 request with the same canned bytes, at once: the
floor of a client and loopback, timed beside the real server. Run as a script; it prints
its URL as ``sketchpose serve`` does. Argument: the body's size in bytes."""

from __future__ import annotations

import asyncio
import socket
import sys


def main() -> None:
    body = b"0" * int(sys.argv[1])
    head = b"HTTP/1.1 200 OK\r\ncontent-type: application/json\r\ncontent-length: %d\r\n\r\n" % len(body)
    answer = head + body

    async def handle(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            while True:
                request = await reader.readuntil(b"\r\n\r\n")
                for line in request.split(b"\r\n"):
                    if line.lower().startswith(b"content-length:"):
                        await reader.readexactly(int(line.split(b":")[1]))
                writer.write(answer)
        except asyncio.IncompleteReadError:  # the client closed the connection
            writer.close()

    async def serve() -> None:
        sock = socket.socket()
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.bind(("127.0.0.1", 0))
        print(f"canned: serving on http://127.0.0.1:{sock.getsockname()[1]}/", flush=True)
        server = await asyncio.start_server(handle, sock=sock)
        await server.serve_forever()

    asyncio.run(serve())


if __name__ == "__main__":
    main()
