#!/usr/bin/env python3
"""Load test of the dashboard (run by hand, not by CI): N protocol-level tabs move
sliders continuously; reports exceptions, per-client update latency and memory growth.

    python scripts/load_dashboard.py [--clients 8] [--seconds 60] [--json]

Each client is a `tests.support.probe.ProbeClient` speaking viser's websocket protocol like a
browser tab; the clients run in a child process (as browsers would), the server here. Latency is server-side, per client: its GUI event received -> its update
flushed (the session's own timings). Memory is the server process's resident set.
"""

from __future__ import annotations

import argparse
import json
import logging
import multiprocessing
import os
import random
import sys
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
from notchtube.app.dashboard import start
from notchtube.solvers.design import Design

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))  # the checkout: tests.support
from tests.support.probe import ProbeClient

SLIDERS = {
    "Bending tension (N)": (0.2, 4.0, 0.05),
    "Gripper tension (N)": (0.0, 3.0, 0.05),
    "Friction coefficient": (0.05, 0.4, 0.01),
}


class ErrorCounter(logging.Handler):
    """Counts log records at ERROR and above (the server's exceptions)."""

    def __init__(self) -> None:
        super().__init__(logging.ERROR)
        self.count = 0
        self.first: str | None = None

    def emit(self, record: logging.LogRecord) -> None:
        self.count += 1
        if self.first is None:
            self.first = record.getMessage()


def rss_mb() -> float:
    """Resident set size of this process, MB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024.0
    return float("nan")


def mover(probe: ProbeClient, stop: threading.Event, seed: int, period_s: float) -> int:
    """Move random sliders to random values until `stop`; the number of events sent."""
    rng = random.Random(seed)
    sent = 0
    labels = list(SLIDERS)
    while not stop.is_set():
        label = rng.choice(labels)
        lo, hi, step = SLIDERS[label]
        value = round(lo + step * rng.randrange(int((hi - lo) / step) + 1), 4)
        probe.set_value(label, value)
        sent += 1
        stop.wait(period_s * rng.uniform(0.5, 1.5))
    return sent


def clients_main(
    url: str, clients: int, seconds: float, period_s: float, ready: Any, go: Any, result: Any
) -> None:
    """Child process: connect `clients` probe tabs, wait for `go`, move sliders, report."""
    probes = [ProbeClient(url) for _ in range(clients)]
    for probe in probes:
        probe.wait_for(lambda p: all(label in p.labels for label in SLIDERS), 60)
    ready.set()
    go.wait()
    stop = threading.Event()
    sent = [0] * clients

    def body(i: int) -> None:
        sent[i] = mover(probes[i], stop, seed=i, period_s=period_s)

    threads = [threading.Thread(target=body, args=(i,), daemon=True) for i in range(clients)]
    for thread in threads:
        thread.start()
    time.sleep(seconds)
    stop.set()
    for thread in threads:
        thread.join()
    time.sleep(0.5)
    for probe in probes:
        probe.close()
    result.put(sent)


def run(clients: int, seconds: float, period_s: float) -> dict[str, Any]:
    """Start a dashboard, load it with `clients` moving tabs (in a separate process, like
    browsers) for `seconds`, and report."""
    counter = ErrorCounter()
    logging.getLogger().addHandler(counter)
    board = start(Design.default().with_values({"notches.count": 20}))
    context = multiprocessing.get_context("spawn")
    ready, go, result = context.Event(), context.Event(), context.Queue()
    child = context.Process(
        target=clients_main, args=(board.url, clients, seconds, period_s, ready, go, result)
    )
    child.start()
    known: set[int] = set()
    sessions = []
    for _ in range(clients):
        session = board.wait_for_session(known, timeout=120)
        known.add(session.client.client_id)
        sessions.append(session)
    for session in sessions:
        session.wait_idle(60)
    ready.wait(120)
    time.sleep(1.0)
    memory_start = rss_mb()
    cpu_start = os.times()
    marks = [len(s.timings) for s in sessions]
    started = time.perf_counter()
    go.set()
    sent = result.get(timeout=seconds + 120)
    child.join(30)
    for session in sessions:
        session.wait_idle(30)
    elapsed = time.perf_counter() - started
    cpu = os.times()
    cpu_s = (cpu.user - cpu_start.user) + (cpu.system - cpu_start.system)
    memory_end = rss_mb()
    per_client = []
    for i, session in enumerate(sessions):
        own = list(session.timings)[marks[i] :]
        latencies = np.array([t.latency_ms for t in own])
        newest = np.array([t.newest_ms for t in own])
        compute = np.array([t.compute_ms for t in own])
        per_client.append(
            {
                "events_sent": sent[i],
                "updates": len(latencies),
                "median_ms": float(np.median(latencies)) if len(latencies) else None,
                "newest_event_p95_ms": float(np.percentile(newest, 95)) if len(newest) else None,
                "compute_median_ms": float(np.median(compute)) if len(compute) else None,
                "p95_ms": float(np.percentile(latencies, 95)) if len(latencies) else None,
                "errors": session.errors,
            }
        )
    board.stop()
    logging.getLogger().removeHandler(counter)
    p95 = [c["p95_ms"] for c in per_client if c["p95_ms"] is not None]
    return {
        "clients": clients,
        "seconds": round(elapsed, 1),
        "exceptions_logged": counter.count,
        "first_exception": counter.first,
        "session_errors": sum(c["errors"] for c in per_client),
        "worst_client_p95_ms": max(p95) if p95 else None,
        "updates_per_s": round(sum(c["updates"] for c in per_client) / elapsed, 1),
        "server_cpu_cores": round(cpu_s / elapsed, 2),
        "memory_start_mb": round(memory_start, 1),
        "memory_end_mb": round(memory_end, 1),
        "memory_growth_mb": round(memory_end - memory_start, 1),
        "per_client": per_client,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--clients", type=int, default=8)
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--period", type=float, default=0.05, help="s between a tab's events")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args()
    logging.basicConfig(level=logging.WARNING)
    report = run(args.clients, args.seconds, args.period)
    if args.json:
        sys.stdout.write(json.dumps(report) + "\n")
    else:
        for key, value in report.items():
            if key != "per_client":
                sys.stdout.write(f"{key:22s} {value}\n")
        for i, row in enumerate(report["per_client"]):
            sys.stdout.write(f"client {i}: {row}\n")
    ok = (
        report["exceptions_logged"] == 0
        and report["session_errors"] == 0
        and (report["worst_client_p95_ms"] or 0.0) <= 200.0
        and report["memory_growth_mb"] < 50.0
    )
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
