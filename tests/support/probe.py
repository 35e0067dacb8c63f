"""A minimal viser-protocol websocket client: connects like a browser tab, tracks GUI
labels, values and markdown, and moves inputs. For server tests and the load script.

Speaks only the GUI subset of the protocol; renders nothing and must not be used as a
user-facing client.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from typing import Any

import msgspec
import viser
import websockets.sync.client
import zstandard
from websockets.exceptions import ConnectionClosed


def decode_frame(frame: bytes) -> list[dict[str, Any]]:
    """The messages of one server->client websocket frame (binary arrays left out).

    Layout (viser infra): 8-byte decompressed size, 8-byte compressed size, zstd msgpack.
    """
    size = int.from_bytes(frame[0:8], "little")
    compressed = int.from_bytes(frame[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(
        frame[16 : 16 + compressed], max_output_size=size
    )
    return list(msgspec.msgpack.decode(inner)["messages"])


class ProbeClient:
    """One connected pseudo-tab. `labels` maps GUI labels to uuids as they arrive."""

    def __init__(self, url: str, timeout: float = 10.0) -> None:
        ws_url = url.replace("http://", "ws://").replace("https://", "wss://")
        self._ws = websockets.sync.client.connect(
            ws_url,
            subprotocols=[f"viser-v{viser.__version__}"],
            max_size=None,
            open_timeout=timeout,
        )
        self._cond = threading.Condition()
        self.labels: dict[str, str] = {}
        """GUI label -> component uuid."""
        self.values: dict[str, Any] = {}
        """uuid -> last value seen (inputs)."""
        self.markdown: dict[str, str] = {}
        """uuid -> markdown content."""
        self.downloads: dict[str, bytes] = {}
        """filename -> content of completed file downloads."""
        self._transfers: dict[str, dict[str, Any]] = {}
        self.received = 0
        """Frames received."""
        self.frames: deque[tuple[float, tuple[str, ...], frozenset[str]]] = deque(maxlen=500)
        """Recent frames: (perf_counter when received, message types, uuids of updated
        GUI elements)."""
        self.closed = False
        self._reader = threading.Thread(target=self._read, name="probe-reader", daemon=True)
        self._reader.start()
        # viser registers a client on its first camera report, as a browser sends it.
        self._send(
            {
                "type": "ViewerCameraMessage",
                "wxyz": (1.0, 0.0, 0.0, 0.0),
                "position": (0.0, -50.0, 10.0),
                "fov": 1.0,
                "near": 0.01,
                "far": 1000.0,
                "image_height": 720,
                "image_width": 1280,
                "look_at": (0.0, 0.0, 10.0),
                "up_direction": (0.0, 0.0, 1.0),
            }
        )

    def _read(self) -> None:
        try:
            for frame in self._ws:
                if isinstance(frame, bytes):
                    self._absorb(decode_frame(frame))
        except ConnectionClosed:
            pass
        finally:
            with self._cond:
                self.closed = True
                self._cond.notify_all()

    def _absorb(self, messages: list[dict[str, Any]]) -> None:
        with self._cond:
            self.received += 1
            self.frames.append(
                (
                    time.perf_counter(),
                    tuple(str(m.get("type", "")) for m in messages),
                    frozenset(
                        str(m["uuid"])
                        for m in messages
                        if m.get("type") == "GuiUpdateMessage" and "uuid" in m
                    ),
                )
            )
            for msg in messages:
                kind = msg.get("type", "")
                uuid = msg.get("uuid")
                if kind.startswith("FileTransfer"):
                    self._absorb_transfer(kind, msg)
                elif kind == "GuiUpdateMessage" and uuid is not None:
                    updates = msg.get("updates", {})
                    if "value" in updates:
                        self.values[uuid] = updates["value"]
                    if "_markdown" in updates:
                        self.markdown[uuid] = updates["_markdown"]
                elif kind.startswith("Gui") and uuid is not None and "props" in msg:
                    props = msg["props"]
                    if "label" in props:
                        self.labels[props["label"]] = uuid
                    if "value" in msg:
                        self.values[uuid] = msg["value"]
                    if "_markdown" in props:
                        self.markdown[uuid] = props["_markdown"]
            self._cond.notify_all()

    def _absorb_transfer(self, kind: str, msg: dict[str, Any]) -> None:
        uuid = msg["transfer_uuid"]
        if kind == "FileTransferStartDownload":
            self._transfers[uuid] = {
                "name": msg["filename"],
                "count": msg["part_count"],
                "parts": {},
            }
            if msg["part_count"] == 0:
                self.downloads[msg["filename"]] = b""
        elif kind == "FileTransferPart" and uuid in self._transfers:
            transfer = self._transfers[uuid]
            transfer["parts"][msg["part_index"]] = bytes(msg["content"])
            if len(transfer["parts"]) == transfer["count"]:
                parts = transfer["parts"]
                self.downloads[transfer["name"]] = b"".join(parts[i] for i in sorted(parts))
                del self._transfers[uuid]

    def wait_for(self, predicate: Callable[[ProbeClient], bool], timeout: float = 10.0) -> bool:
        """Block until `predicate(self)` holds (checked on every frame); False on timeout."""
        with self._cond:
            return self._cond.wait_for(lambda: predicate(self) or self.closed, timeout) and (
                predicate(self)
            )

    def markdown_containing(self, text: str) -> str | None:
        """The first markdown element whose content contains `text`."""
        with self._cond:
            return next((m for m in self.markdown.values() if text in m), None)

    def set_value(self, label: str, value: Any) -> float:
        """Move the input with `label` like a browser would; returns the send time."""
        if not self.wait_for(lambda p: label in p.labels):
            raise KeyError(f"no GUI input labelled {label!r}")
        uuid = self.labels[label]
        sent = time.perf_counter()
        self._send({"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"value": value}})
        return sent

    def _send(self, payload: dict[str, Any]) -> None:
        self._ws.send(msgspec.msgpack.encode(payload))

    def close(self) -> None:
        """Disconnect."""
        self._ws.close()
        self._reader.join(timeout=5.0)
