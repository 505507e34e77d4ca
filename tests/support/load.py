"""Concurrent pose requests against a running server: the load benchmark and its small
twin in the unit suite."""

from __future__ import annotations

import asyncio
import concurrent.futures
import ssl
import time

import httpx


async def _post_all(url: str, body: bytes, clients: int, requests: int) -> tuple[list[float], list[str]]:
    latencies: list[float] = []
    failures: list[str] = []
    todo = iter(range(requests))  # shared: each client takes the next request
    tls = ssl.create_default_context()  # unused on http://, but each client would load one

    async def one_client() -> None:
        # A pool of its own for each client: httpcore's pool scans all its connections for
        # every request, and one pool of 50 costs more CPU than the server does.
        async with httpx.AsyncClient(base_url=url, timeout=60.0, verify=tls) as client:
            for _ in todo:
                t0 = time.perf_counter()
                r = await client.post("/api/pose", content=body, headers={"content-type": "application/json"})
                latencies.append(time.perf_counter() - t0)
                if r.status_code != 200 or len(r.json()["solutions"]) == 0:
                    failures.append(f"{r.status_code}: {r.text[:200]}")

    await asyncio.wait_for(asyncio.gather(*(one_client() for _ in range(clients))), timeout=600)
    return latencies, failures


def post_concurrently(url: str, body: bytes, clients: int, requests: int) -> tuple[list[float], list[str]]:
    """Each request's latency (s) and a line for each answer that is not a 200 with a pose."""
    # In a thread of its own: a test run that drove a browser (playwright's sync API) leaves
    # an event loop running in this one, where asyncio.run refuses to start.
    with concurrent.futures.ThreadPoolExecutor(1) as pool:
        return pool.submit(asyncio.run, _post_all(url, body, clients, requests)).result()


def percentile(values: list[float], q: float) -> float:
    """The value at fraction ``q`` of the sorted values (nearest rank, no interpolation)."""
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]
