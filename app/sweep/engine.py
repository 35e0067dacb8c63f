"""Run a sweep on dask.distributed: points -> keyed tasks -> rows, resumable.

Flow: the spec's points are built and validated on the client (an invalid design is a row
with its error, never sent to the cluster); each point gets a ``point_id``, a content hash
of its design (name excluded) and the task settings; points already in the output file are
skipped; the rest go to the cluster in chunks of a few points per dask task (a bounded
number in flight), and every finished chunk's rows are recorded and flushed atomically
every `flush_seconds`.

Worker death: dask reschedules the tasks of a lost worker (up to the scheduler's
``distributed.scheduler.allowed-failures``, default 3). A chunk that still kills its
workers (`KilledWorker`) is split into single points, and a single point that does is
recorded with that error. Rows are deduplicated by ``point_id``, so every point is in the
output exactly once.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import math
import os
import socket
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from notchtube.app.sweep.sampling import spec_points
from notchtube.app.sweep.spec import SweepSpec
from notchtube.app.sweep.store import ResultStore
from notchtube.app.sweep.tasks import Task
from notchtube.solvers.design import Design, DesignError

log = logging.getLogger(__name__)

TARGET_TASK_SECONDS = 0.25
"""s, aimed-at wall time of one dask task when chunking cheap points."""
IN_FLIGHT_PER_WORKER = 4
"""Dask tasks kept submitted per worker."""
MAX_ERROR_CHARS = 500
"""characters, the longest error message recorded."""


class SweepAborted(RuntimeError):
    """The cluster failed (not a point): rows so far are flushed; a rerun resumes."""


@dataclass(frozen=True)
class Point:
    """One point of a sweep."""

    index: int
    """Position in the spec's point order (0-based)."""
    point_id: str
    """Content hash of the design and the task settings (16 hex digits)."""
    values: dict[str, Any]
    """The swept design keys' values."""
    design: Design | None
    """The validated design (None: invalid, see `error`)."""
    error: str = ""


@dataclass
class SweepProgress:
    """State of a running sweep, passed to the progress callback (raise from the callback
    to stop the sweep: rows so far are flushed)."""

    total: int
    """Points of the spec (distinct point_ids)."""
    done: int = 0
    """Points with a row (skipped ones included)."""
    skipped: int = 0
    """Points already in the output file when the sweep started."""
    failed: int = 0
    """Rows of this run with an error."""
    evaluated: int = 0
    """Points evaluated by this run."""
    elapsed_s: float = 0.0
    """s since the sweep started."""
    workers: int = 0
    dashboard: str | None = None
    """The dask dashboard link (None before the cluster is up or with no cluster)."""
    finished: bool = False


@dataclass(frozen=True)
class SweepSummary:
    """Outcome of `run_sweep`."""

    out: str
    total: int
    """Distinct points of the spec."""
    duplicates: int
    """Spec points that were the same as an earlier one (rounded whole numbers...)."""
    skipped: int
    """Points already in the output file."""
    evaluated: int
    """Points evaluated now (invalid designs included)."""
    failed: int
    """Rows of this run with an error."""
    rows: int
    """Rows in the output file (rows of other specs in it included)."""
    elapsed_s: float
    """s, wall time of the sweep."""
    evaluate_s: float
    """s, wall time from the first submitted task to the last result."""
    points_per_s: float
    """Points evaluated per second of `evaluate_s` (0 when none were)."""
    workers: int
    dashboard: str | None = None
    errors: dict[str, int] = field(default_factory=dict)
    """The most common error messages of this run and their counts (up to 5)."""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields."""
        return dict(vars(self))


def _canonical(data: Any) -> str:
    return json.dumps(data, sort_keys=True, separators=(",", ":"), default=str)


def point_key(task: str, settings: Mapping[str, Any], design: Mapping[str, Any]) -> str:
    """16 hex digits of SHA-256 over the task, its settings and the design dict (name
    excluded: renaming a design does not invalidate its results)."""
    body = {k: v for k, v in design.items() if k != "name"}
    text = _canonical({"task": task, "settings": dict(settings), "design": body})
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def one_line(exc: BaseException) -> str:
    """An exception as one line (DesignError: ``key: message``; else ``Type: message``)."""
    text = str(exc) if isinstance(exc, DesignError) else f"{type(exc).__name__}: {exc}"
    text = " ".join(text.split())
    return text if len(text) <= MAX_ERROR_CHARS else text[: MAX_ERROR_CHARS - 3] + "..."


def build_points(spec: SweepSpec) -> tuple[list[Point], int]:
    """The distinct points of a spec (validated designs) and the number of duplicates."""
    base_dict = spec.base.to_dict()
    points: list[Point] = []
    seen: set[str] = set()
    duplicates = 0
    for index, values in enumerate(spec_points(spec)):
        try:
            design: Design | None = spec.base.with_values(values)
            error = ""
            assert design is not None
            key = point_key(spec.task.name, spec.settings, design.to_dict())
        except DesignError as exc:
            design, error = None, one_line(exc)
            key = point_key(
                spec.task.name, spec.settings, {"base": base_dict, "invalid values": values}
            )
        if key in seen:
            duplicates += 1
            continue
        seen.add(key)
        points.append(Point(index, key, values, design, error))
    return points, duplicates


def _input_value(value: Any) -> Any:
    return json.dumps(value) if isinstance(value, (list, tuple, dict)) else value


def _row(point: Point, task: str, result: Mapping[str, Any]) -> dict[str, Any]:
    row: dict[str, Any] = {"point_id": point.point_id, "index": point.index, "task": task}
    row.update({k: _input_value(v) for k, v in point.values.items()})
    row.update(result)
    return row


def evaluate_chunk(
    task: Task, settings: Mapping[str, Any], items: Sequence[tuple[str, Design]]
) -> list[dict[str, Any]]:
    """Run on a worker: evaluate each (point_id, design); never raises for a point (its
    error is recorded). Returns {point_id, error, elapsed_s, worker, out.*} per point."""
    worker = f"{socket.gethostname()}:{os.getpid()}"
    out = []
    for point_id, design in items:
        start = time.perf_counter()
        try:
            result = task.evaluate(design, settings)
            error = ""
        except Exception as exc:
            result, error = {}, one_line(exc)
        elapsed = time.perf_counter() - start
        out.append(
            {"point_id": point_id, "error": error, "elapsed_s": elapsed, "worker": worker, **result}
        )
    return out


def default_workers() -> int:
    """Cores available to this process."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def open_client(
    scheduler: str | None = None,
    workers: int | None = None,
    *,
    dashboard_address: str | None = ":8787",
) -> Iterator[Any]:
    """A dask Client: of the cluster at `scheduler` (tcp://HOST:PORT), else of a new
    LocalCluster of `workers` processes (default: the cores), one thread each. Closed on
    exit."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise SweepAborted(
                f"--scheduler: cannot connect to {scheduler}: {one_line(exc)}"
            ) from None
        with client:
            yield client
        return
    cluster = LocalCluster(
        n_workers=workers or default_workers(),
        threads_per_worker=1,
        processes=True,
        dashboard_address=dashboard_address,
        silence_logs=logging.ERROR,
    )
    try:
        with Client(cluster) as client:
            yield client
    finally:
        cluster.close()


def chunk_size(task: Task, pending: int, workers: int, requested: int = 0) -> int:
    """Points per dask task: `requested` when > 0, else enough cheap points to fill about
    `TARGET_TASK_SECONDS`, but no fewer than `IN_FLIGHT_PER_WORKER` tasks per worker."""
    if requested > 0:
        return requested
    by_cost = max(1, round(TARGET_TASK_SECONDS / max(task.seconds_per_point, 1e-6)))
    spread = max(1, math.ceil(pending / max(1, workers * IN_FLIGHT_PER_WORKER)))
    return max(1, min(by_cost, spread))


def run_sweep(
    spec: SweepSpec,
    out: str | os.PathLike[str],
    *,
    client: Any = None,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: Callable[[SweepProgress], None] | None = None,
    flush_seconds: float = 2.0,
    retry_errors: bool = False,
    dashboard_address: str | None = ":8787",
) -> SweepSummary:
    """Evaluate every point of `spec` not yet in `out`, writing rows as they come.

    `client`: an existing dask Client (else one is opened: `open_client(scheduler,
    workers)`; no cluster starts when every point is already done). `retry_errors`:
    evaluate again the points whose row has an error. `flush_seconds` (s): the longest
    time between two rewrites of `out`.
    """
    start = time.perf_counter()
    points, duplicates = build_points(spec)
    store = ResultStore(out, first=[a.key for a in spec.axes])
    ids = {p.point_id for p in points}
    if retry_errors:
        store.forget([k for k, r in store.rows.items() if k in ids and r.get("error")])
    skipped = sum(1 for p in points if p.point_id in store)
    state = SweepProgress(total=len(points), done=skipped, skipped=skipped)
    errors: dict[str, int] = {}
    last_flush = time.perf_counter()

    def record(row: dict[str, Any]) -> None:
        nonlocal last_flush
        if not store.add(row):
            return
        state.done += 1
        state.evaluated += 1
        if row.get("error"):
            state.failed += 1
            errors[row["error"]] = errors.get(row["error"], 0) + 1
        if time.perf_counter() - last_flush >= flush_seconds:
            store.flush()
            last_flush = time.perf_counter()

    def tick() -> None:
        state.elapsed_s = time.perf_counter() - start
        if progress is not None:
            progress(state)

    todo: list[Point] = []
    for point in points:
        if point.point_id in store:
            continue
        if point.design is None:
            record(_row(point, spec.task.name, {"error": point.error, "elapsed_s": 0.0}))
        else:
            todo.append(point)
    evaluate_s = 0.0
    try:
        tick()
        if todo:
            with contextlib.ExitStack() as stack:
                if client is None:
                    client = stack.enter_context(
                        open_client(scheduler, workers, dashboard_address=dashboard_address)
                    )
                state.dashboard = _dashboard(client)
                state.workers = len(client.scheduler_info().get("workers", {}))
                tick()
                begin = time.perf_counter()
                _evaluate(client, spec, todo, record, tick, state.workers)
                evaluate_s = time.perf_counter() - begin
        state.finished = True
        tick()
    finally:
        if store.dirty or not store.path.exists():
            store.flush()
    top = dict(sorted(errors.items(), key=lambda kv: -kv[1])[:5])
    evaluated = state.evaluated
    return SweepSummary(
        out=str(out),
        total=len(points),
        duplicates=duplicates,
        skipped=skipped,
        evaluated=evaluated,
        failed=state.failed,
        rows=len(store),
        elapsed_s=time.perf_counter() - start,
        evaluate_s=evaluate_s,
        points_per_s=len(todo) / evaluate_s if evaluate_s > 0 else 0.0,
        workers=state.workers,
        dashboard=state.dashboard,
        errors=top,
    )


def _dashboard(client: Any) -> str | None:
    with contextlib.suppress(Exception):
        link = client.dashboard_link
        return str(link) if link else None
    return None


def _evaluate(
    client: Any,
    spec: SweepSpec,
    todo: list[Point],
    record: Callable[[dict[str, Any]], None],
    tick: Callable[[], None],
    workers: int,
) -> None:
    """Submit `todo` in chunks (bounded in flight) and record every row."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    task, settings = spec.task, spec.settings
    size = chunk_size(task, len(todo), workers, spec.chunk)
    queue: list[list[Point]] = [todo[i : i + size] for i in range(0, len(todo), size)]
    queue.reverse()  # pop() from the end keeps the spec order
    window = max(2, IN_FLIGHT_PER_WORKER * max(1, workers))
    token = hashlib.sha256(f"{time.time_ns()}:{os.getpid()}".encode()).hexdigest()[:8]
    chunks: dict[str, list[Point]] = {}
    pending = as_completed()

    def submit(chunk: list[Point]) -> None:
        items = [(p.point_id, p.design) for p in chunk]
        key = f"sweep-{task.name}-{token}-{chunk[0].point_id}-{len(chunk)}"
        future = client.submit(
            evaluate_chunk, task, settings, items, key=key, pure=False, retries=2
        )
        chunks[future.key] = chunk
        pending.add(future)

    def refill() -> None:
        while queue and pending.count() < window:
            submit(queue.pop())

    try:
        refill()
        for future in pending:
            chunk = chunks.pop(future.key)
            if future.status == "finished":
                by_id = {p.point_id: p for p in chunk}
                for result in future.result():
                    record(_row(by_id[result["point_id"]], task.name, result))
            else:
                exc = future.exception()
                if isinstance(exc, KilledWorker) and len(chunk) > 1:
                    log.warning("%d points killed their workers: retrying one by one", len(chunk))
                    queue.extend([p] for p in reversed(chunk))
                elif isinstance(exc, KilledWorker):
                    error = (
                        "KilledWorker: the worker died every time it ran this point "
                        "(out of memory or a crash)"
                    )
                    record(_row(chunk[0], task.name, {"error": error, "elapsed_s": None}))
                elif _infrastructure(exc):
                    raise SweepAborted(f"sweep: the cluster failed: {one_line(exc)}") from exc
                else:
                    error = one_line(exc) if exc is not None else "the task was lost"
                    for point in chunk:
                        record(_row(point, task.name, {"error": error, "elapsed_s": None}))
            future.release()
            tick()
            refill()
    finally:
        leftover = list(getattr(pending, "futures", ()))
        if leftover:
            with contextlib.suppress(Exception):
                client.cancel(leftover)


def _infrastructure(exc: BaseException | None) -> bool:
    """An error of the cluster or the connection, not of the point."""
    import asyncio
    import concurrent.futures

    from distributed.comm.core import CommClosedError

    return isinstance(
        exc,
        (
            CommClosedError,
            OSError,
            asyncio.CancelledError,
            concurrent.futures.CancelledError,
            asyncio.TimeoutError,
        ),
    )
