"""Share-link tokens (app/dashboard/_share.py): exact round trips, compactness, and
untrusted tokens (tampered, truncated, oversized, zip bombs, other versions, invalid
design values) refused with one-line messages."""

from __future__ import annotations

import base64
import json
import time
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from notchtube.app.dashboard._share import (
    MAX_JSON_BYTES,
    MAX_TOKEN_CHARS,
    decode,
    encode,
    is_share_path,
    token_from_path,
)
from notchtube.solvers.design import Design, DesignError, preset_names

OPTIONS = {"unloading": True, "colour_mode": "strain", "show_ghost": False, "show_cables": True}


def pack(payload: bytes, version: str = "1") -> str:
    """A token around raw bytes (what a forger can make)."""
    return f"{version}." + base64.urlsafe_b64encode(zlib.compress(payload)).rstrip(b"=").decode()


def pack_extra(payload: bytes) -> str:
    """A token whose zlib stream is followed by extra bytes."""
    data = zlib.compress(payload) + b"junk"
    return "1." + base64.urlsafe_b64encode(data).rstrip(b"=").decode()


def refused(token: object) -> str:
    """The one-line message a refused token gives."""
    with pytest.raises(DesignError) as info:
        decode(token)
    message = str(info.value)
    assert "\n" not in message and len(message) < 300
    return message


@pytest.mark.parametrize("name", preset_names())
def test_every_preset_round_trips_exactly_with_its_options(name: str) -> None:
    design = Design.preset(name)
    shared = decode(encode(design, OPTIONS))
    assert shared.design == design and shared.options == OPTIONS
    assert len(encode(design, OPTIONS)) < 160  # a preset is only its name and options


def test_a_graded_design_round_trips_bit_for_bit_and_stays_compact(d1: Design) -> None:
    depths = list(np.linspace(1.2, 1.39, 40))
    spacings = [0.5 + 0.3 * np.sin(i) ** 2 for i in range(39)]
    design = d1.with_values(
        {
            "notches.count": 40,
            "notches.width": 0.1,
            "notches.depth": depths,
            "notches.spacing": spacings,
            "name": "Wrist — graded «40»",
        }
    )
    token = encode(design, {})
    back = decode(token).design
    assert back == design and back.notches.depths == tuple(depths)  # exact floats
    assert len(token) < 1000


@settings(max_examples=60, deadline=None)
@given(
    friction=st.floats(0.0, 2.0),
    tension=st.floats(0.0, 8.0),
    count=st.integers(4, 14),
    name=st.text("abcxyzÄß -_.'\"<>&", max_size=40),
)
def test_round_trip_of_edited_designs(
    friction: float, tension: float, count: int, name: str
) -> None:
    design = Design.default().with_values(
        {
            "cables.friction": friction,
            "cables.bending_tension": tension,
            "notches.count": count,
            "name": name.strip() or "x",
        }
    )
    assert decode(encode(design, {"colour_mode": "sections"})).design == design


def test_unknown_options_are_not_written() -> None:
    token = encode(Design.default(), {**OPTIONS, "camera": 3})
    assert decode(token).options == OPTIONS


def test_malformed_tokens_name_the_problem_and_the_limit() -> None:
    good = encode(Design.default(), {})
    assert "is not text" in refused(None)
    assert "limit is 6000" in refused("1." + "A" * MAX_TOKEN_CHARS)
    assert "expected 1.<data>" in refused("garbage")
    assert "version '2' is not supported" in refused("2." + good[2:])
    assert "not base64url" in refused("1.abc$def")
    assert "not base64url" in refused("1.A")  # a length base64 cannot have
    assert "not zlib-compressed" in refused("1." + base64.urlsafe_b64encode(b"hello!").decode())
    assert "cut short" in refused(good[:-6])
    assert "not valid JSON" in refused(pack(b"{not json"))
    assert "must hold a table" in refused(pack(b"[1, 2]"))
    assert "unknown field 'x'" in refused(pack(b'{"x": 1}'))
    assert "preset 'nope'" in refused(pack(b'{"p": "nope"}'))
    assert "preset 3" in refused(pack(b'{"p": 3}'))
    assert "design values must be a table" in refused(pack(b'{"d": [1]}'))
    assert "unknown view option 'camera'" in refused(pack(b'{"v": {"camera": 1}}'))
    assert "colour_mode = 'red'" in refused(pack(b'{"v": {"colour_mode": "red"}}'))
    assert "unloading = 1 is not one of" in refused(pack(b'{"v": {"unloading": 1}}'))
    assert "extra data" in refused(pack_extra(b'{"p": "default"}'))


def test_invalid_design_values_in_a_link_name_the_design_key() -> None:
    with pytest.raises(DesignError) as info:
        decode(pack(b'{"p": "default", "d": {"notches.count": 0}}'))
    assert info.value.key == "notches.count" and "1" in str(info.value)
    with pytest.raises(DesignError) as info:
        decode(pack(b'{"d": {"tube.colour": "red"}}'))
    assert info.value.key == "tube.colour" and "unknown key" in str(info.value)
    with pytest.raises(DesignError) as info:
        decode(pack(b'{"d": {"__class__.mro": 1}}'))
    assert "unknown table" in str(info.value)
    with pytest.raises(DesignError):
        decode(pack(b'{"d": {"tube.outer_diameter": {"a": [1, {"b": 2}]}}}'))


def test_a_zip_bomb_is_refused_quickly_without_inflating_it() -> None:
    bomb = b'{"p": "default", "d": {"name": "' + b" " * (4 * 1024 * 1024) + b'"}}'
    token = pack(bomb)
    assert len(token) < MAX_TOKEN_CHARS  # 4 MB squeezed into a link (deflate: at most ~1000:1)
    started = time.perf_counter()
    assert f"more than the limit of {MAX_JSON_BYTES} bytes" in refused(token)
    assert time.perf_counter() - started < 0.5


def test_deep_nesting_and_huge_integers_are_refused() -> None:
    assert "nesting" in refused(pack(b'{"d": ' + b"[" * 200 + b"]" * 200 + b"}"))
    assert "digits" in refused(pack(b'{"d": {"notches.count": 1' + b"0" * 5000 + b"}}"))


@settings(max_examples=300, deadline=None)
@given(data=st.data())
def test_any_edit_of_a_token_is_refused_or_opens_a_valid_design(data: st.DataObject) -> None:
    """Flip characters anywhere: decode raises only DesignError (never a crash), and
    whatever it accepts is a validated design."""
    token = encode(Design.preset("unilateral-wrist").with_values({"notches.count": 9}), OPTIONS)
    chars = list(token)
    for _ in range(data.draw(st.integers(1, 3))):
        at = data.draw(st.integers(0, len(chars) - 1))
        chars[at] = data.draw(st.sampled_from("AZaz09-_.=+/%"))
    try:
        shared = decode("".join(chars))
    except DesignError as exc:
        assert "\n" not in str(exc)
    else:
        assert isinstance(shared.design, Design)


def test_paths_of_share_links() -> None:
    assert token_from_path("/d/1.abc") == "1.abc"
    assert token_from_path("/d/1.abc?websocket=ws://x/d/1.old") == "1.abc"
    assert token_from_path("/") is None and token_from_path("/d/") is None
    assert token_from_path("/d/a/b") is None and token_from_path("/index.html") is None
    assert is_share_path("/d/x") and not is_share_path("/dx")


def test_the_payload_is_the_preset_and_the_differences(d1: Design) -> None:
    token = encode(d1.with_values({"cables.friction": 0.3}), {"unloading": False})
    raw = zlib.decompress(base64.urlsafe_b64decode(token[2:] + "=" * (-len(token[2:]) % 4)))
    assert json.loads(raw) == {
        "p": "default",
        "d": {"cables.friction": 0.3},
        "v": {"unloading": False},
    }
