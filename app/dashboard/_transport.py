"""Send a group of GUI updates to one browser tab as its own websocket frame.

viser's client applies a frame that holds only GUI messages the moment it arrives, but a
frame that also touches the 3D scene waits for the next WebGL frame, and with software
WebGL one frame takes 100–250 ms. The live loop therefore sends the readouts first, and
before it queues the scene it makes sure viser's sender has taken the readouts into a
frame of their own.

The check reads the per-connection consumption cursor of viser's message buffer
(`AsyncMessageBuffer.generator_cursors`, viser 1.1); without it (another viser
version) `wait_until_sent` logs one warning and returns at once, and the readouts may
share the scene's frame. pyproject.toml pins viser to the tested minor version.
"""

from __future__ import annotations

import logging
import time
from typing import Any

import viser

LOG = logging.getLogger(__name__)
_warned = False

SEPARATE_TIMEOUT_S = 0.02
"""Longest wait for viser's sender to take the flushed messages, s."""


def _buffer(client: viser.ClientHandle) -> Any | None:
    """The client's outgoing message buffer, or None when viser does not expose it."""
    connection = getattr(client, "_websock_connection", None)
    state = getattr(connection, "_state", None)
    buffer = getattr(state, "message_buffer", None)
    if buffer is None or not isinstance(getattr(buffer, "generator_cursors", None), dict):
        global _warned
        if not _warned and connection is not None:
            _warned = True
            LOG.warning(
                "viser %s hides its per-connection send cursor (tested with 1.1): readouts "
                "may wait for the scene's WebGL frame",
                getattr(viser, "__version__", "?"),
            )
        return None
    return buffer


def wait_until_sent(client: viser.ClientHandle, timeout_s: float = SEPARATE_TIMEOUT_S) -> bool:
    """Wait until viser's sender has taken everything queued (and flushed) for `client`
    into a frame, so that messages queued after this call go out in a later frame.

    Returns True when it did within `timeout_s`, False when it did not, the client is
    gone, or the viser version hides its buffer.
    """
    buffer = _buffer(client)
    if buffer is None:
        return False
    last = buffer.message_counter - 1
    deadline = time.perf_counter() + timeout_s
    while True:
        cursor = buffer.generator_cursors.get(client.client_id)
        if cursor is None:  # disconnected: nothing will be sent
            return False
        if cursor >= last:
            return True
        if time.perf_counter() >= deadline:
            return False
        time.sleep(0.0005)
