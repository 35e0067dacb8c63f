"""Security review of the dashboard: hostile text, foreign origins, forged GUI values,
runaway background tasks, stale verdicts, unrecoverable loads and malformed frames
(a real viser server on port 0 and probe tabs; fixtures in conftest.py)."""

from __future__ import annotations

import html
import http.client
import json
import logging
import threading
import time

import msgspec
import pytest
import viser
import websockets.sync.client
from notchtube.app.dashboard import FEA_LOCK, OriginPolicy, normalise_origins, start
from notchtube.app.dashboard._tools import FEA_REFINEMENT_LABEL
from notchtube.app.dashboard.text import EXCERPT_CHARS, quoted, safe
from notchtube.solvers.design import Design, DesignError
from websockets.exceptions import InvalidStatus

from tests.support.probe import ProbeClient
from tests.support.tabs import Tab

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")

IFRAME = "<iframe srcdoc=\"<script>parent.document.title='X'</script>\"></iframe>"
HOSTILE = (IFRAME, "<style>body{display:none}</style>", '<meta http-equiv="refresh" content="0">')


def _load_paper_optimum(tab: Tab) -> None:
    """A design whose check passes: the optimised preset on the paper's model (the
    FEA-corrected model does not validate its 0.1 mm notches on 0.2 mm rings)."""
    paper = Design.preset("paper-optimised").with_values({"model.correction": "none"})
    tab.session.upload_design("optimised-paper.json", json.dumps(paper.to_dict()).encode())
    assert tab.session.wait_idle(60)


def _raw(handle: object) -> str:
    return handle.content  # type: ignore[attr-defined]


def _assert_inert(markdown: str) -> None:
    """No HTML tag and no markdown link/image can come out of `markdown`."""
    assert "<" not in markdown and ">" not in markdown, markdown
    assert "](" not in markdown and "[" not in markdown, markdown


def _click(probe: ProbeClient, label: str) -> None:
    probe.set_value(label, True)  # a button press is a value update, as the browser sends


# -- 1. escaping -------------------------------------------------------------------------
def test_escaping_helper_is_inert_short_and_sendable() -> None:
    for text in (*HOSTILE, "[x](javascript:alert(1)) ![i](http://e/x.png) | a | `c` *b*"):
        out = safe(text)
        _assert_inert(out)
        assert text.startswith(html.unescape(out).removesuffix("…"))  # shown literally
    long = quoted("A" * 10_000)
    assert len(html.unescape(long)) <= EXCERPT_CHARS + 3 and long.endswith("…”")
    message = safe("name: " + "x" * 5000 + " is too long; the limit is 80 characters")
    assert message.startswith("name: ") and message.endswith("the limit is 80 characters")
    assert len(message) < 200
    assert "\ud800" not in safe("a\ud800b") and "\n" not in safe("a\nb")
    safe("a\ud800b").encode("utf-8")  # sendable


def test_hostile_design_names_and_values_are_shown_escaped(tab: Tab) -> None:
    status = tab.session.panels.status
    for name in HOSTILE:
        tab.session.upload_design("ok.json", json.dumps({"name": name}).encode())
        assert tab.session.wait_idle(30)
        assert tab.session.design.name == name  # accepted: it is only text
        _assert_inert(_raw(status))
        assert name[:EXCERPT_CHARS] in html.unescape(_raw(status))
    # A rejected design: its error echoes the bad value, escaped and short.
    bad = {"name": IFRAME, "tube": {"outer_diameter": IFRAME * 20}}
    tab.session.upload_design(f"{IFRAME}.json", json.dumps(bad).encode())
    assert tab.session.wait_idle(30)
    text = _raw(status)
    _assert_inert(text)
    assert "tube.outer_diameter" in html.unescape(text) and "Kept the last good design" in text
    assert len(text) < 1200
    assert "Error:" in text and "DesignError" not in text and "ValueError" not in text
    assert tab.probe.wait_for(lambda p: p.markdown_containing("Kept the last good") is not None)
    assert all("<iframe" not in m for m in tab.probe.markdown.values())


def test_lone_surrogate_in_a_name_does_not_kill_the_tab(tab: Tab) -> None:
    tab.session.upload_design("s.json", b'{"name": "bad \\ud800 name", "notches": {"count": 7}}')
    assert tab.session.wait_idle(30)
    tab.session.download_design(False)  # the name cannot be written as UTF-8
    tab.set("cables.bending_tension", 1.3)
    assert tab.probe.wait_for(lambda p: "F_b 1.30 N" in (p.markdown_containing("Bending") or ""))
    assert not tab.probe.closed
    assert "\ud800" not in _raw(tab.session.panels.status)


def test_calibration_csv_cells_and_file_names_are_escaped(tab: Tab) -> None:
    tools = tab.session.tools
    tools.calibrate(f"{IFRAME}.csv", f"tension_n,total_deg\n0.5,{IFRAME}\n".encode())
    assert tools.tasks.join(30)
    text = _raw(tools.calibrate_text)
    _assert_inert(text)
    assert "Nothing was fitted" in text


# -- 2. origins ----------------------------------------------------------------------------
def _handshake(port: int, **kwargs: object) -> int:
    """HTTP status of a websocket handshake (101 when it opened)."""
    try:
        ws = websockets.sync.client.connect(
            f"ws://127.0.0.1:{port}",
            subprotocols=[f"viser-v{viser.__version__}"],
            open_timeout=5,
            **kwargs,  # type: ignore[arg-type]
        )
    except InvalidStatus as exc:
        return exc.response.status_code
    ws.close()
    return 101


def test_websocket_refuses_foreign_origins_and_hosts(dashboard) -> None:
    port = dashboard.port
    assert _handshake(port, origin="http://evil.example") == 403
    assert _handshake(port, origin=f"http://evil.example:{port}") == 403
    assert _handshake(port, origin="http://127.0.0.1:1") == 403  # another local site
    assert _handshake(port, origin="null") == 403
    for own in (f"http://127.0.0.1:{port}", f"http://localhost:{port}", f"http://[::1]:{port}"):
        assert _handshake(port, origin=own) == 101
    assert _handshake(port) == 101  # no Origin: not a browser page (ProbeClient)
    # DNS rebinding: a foreign name for this address is refused, page and socket alike.
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
    conn.putrequest("GET", "/", skip_host=True)
    conn.putheader("Host", f"evil.example:{port}")
    conn.endheaders()
    assert conn.getresponse().status == 403
    conn.close()


def test_allow_origin_admits_a_deliberate_remote_origin() -> None:
    board = start(Design.default(), port=0, allowed_origins=["https://proxy.example"])
    try:
        assert _handshake(board.port, origin="https://proxy.example") == 101
        assert _handshake(board.port, origin="https://other.example") == 403
    finally:
        board.stop()
    with pytest.raises(DesignError, match="--allow-origin"):
        normalise_origins(["proxy.example/path"])


def test_wildcard_bind_accepts_ip_hosts_of_the_same_origin_only() -> None:
    policy = OriginPolicy("0.0.0.0")

    def refusal(host: str, origin: str | None) -> str | None:
        headers = {"Host": [host], "Origin": [] if origin is None else [origin]}

        class Headers:
            def get_all(self, name: str) -> list[str]:
                return headers[name]

        return policy.refusal(Headers(), 8080)

    assert refusal("192.168.1.5:8080", "http://192.168.1.5:8080") is None
    assert refusal("192.168.1.5:8080", "http://192.168.1.9:8080") is not None
    assert refusal("rebound.example:8080", "http://rebound.example:8080") is not None
    assert refusal("192.168.1.5:9090", None) is not None  # not the port it arrived at


# -- 3. forged dropdown values ---------------------------------------------------------------
def test_forged_preset_path_is_refused(tab: Tab) -> None:
    before = tab.session.design
    tab.probe.set_value("Preset", "../../../../tmp/evil")
    _click(tab.probe, "Load preset")
    assert tab.probe.wait_for(
        lambda p: (
            "is not one of the choices" in html.unescape(p.markdown_containing("Preset") or "")
        )
    )
    assert tab.session.wait_idle(30)
    assert tab.session.design == before
    tab.session.load_preset("../default")
    assert "not one of the choices" in tab.status and tab.session.design == before


def test_forged_dropdown_values_are_refused(tab: Tab) -> None:
    tools = tab.session.tools
    tab.probe.set_value(FEA_REFINEMENT_LABEL, "3")
    assert tab.probe.wait_for(lambda p: tools.fea_refinement.value == "3")
    _click(tab.probe, "Run FEA")
    assert tab.probe.wait_for(lambda p: "Refinement" in _raw(tools.fea_text))
    assert "not one of the choices" in _raw(tools.fea_text) and tools.fea.running is None
    tools.fea_refinement.value = "1"
    # A view option and a design dropdown: the live view keeps the last good design.
    tab.probe.set_value("Colour by", "<b>x</b>")
    assert tab.probe.wait_for(
        lambda p: "Colour by" in html.unescape(tab.session.panels.status.content)
    )
    _assert_inert(_raw(tab.session.panels.status))
    tab.session.panels.colour_mode.value = "utilisation"
    tab.probe.set_value("Pattern", "spiral")
    assert tab.probe.wait_for(lambda p: "notches.pattern" in tab.status)
    assert tab.session.design.notches.pattern == "bilateral"


def test_a_client_cannot_rewrite_the_offered_options(tab: Tab) -> None:
    uuid = tab.probe.labels["Preset"]
    tab.probe._send(
        {"type": "GuiUpdateMessage", "uuid": uuid, "updates": {"options": ["x"], "value": "x"}}
    )
    tab.probe.set_value("Bending tension (N)", 1.4)  # processed after the forged frame
    assert tab.probe.wait_for(lambda p: "F_b 1.40 N" in (p.markdown_containing("Bending") or ""))
    assert "x" not in tab.session.panels.preset.options
    assert tab.session.panels.preset.value != "x"


# -- 4. background tasks --------------------------------------------------------------------
def _endless_fea(stopped: threading.Event):
    def verify(design: object, notches: int, refinement: int, progress) -> object:
        try:
            for _ in range(2000):
                progress(0.5, "stage")
                time.sleep(0.01)
        except BaseException:
            stopped.set()
            raise
        raise AssertionError("the FEA was never stopped")

    return verify


def test_closing_the_tab_cancels_its_fea(dashboard, monkeypatch) -> None:
    import notchtube.solvers.fea as fea_pkg

    stopped = threading.Event()
    monkeypatch.setattr(fea_pkg, "verify", _endless_fea(stopped))
    other = Tab(dashboard)
    tools = other.session.tools
    tools.verify_fea()
    assert tools.fea.running == "FEA"
    other.probe.close()
    assert stopped.wait(5.0)
    assert tools.fea.join(5.0) and not FEA_LOCK.locked()
    assert not tools.fea.start("FEA", lambda task: None)  # a closed tab starts nothing


def test_fea_time_limit_stops_it_with_a_message(tab: Tab, monkeypatch) -> None:
    import notchtube.solvers.fea as fea_pkg

    stopped = threading.Event()
    monkeypatch.setattr(fea_pkg, "verify", _endless_fea(stopped))
    tools = tab.session.tools
    monkeypatch.setattr(tools.fea, "time_limit_s", 0.3)
    tools.verify_fea()
    assert stopped.wait(5.0) and tools.fea.join(5.0)
    assert "time limit of 0.3 s" in _raw(tools.fea_text) and "Stopped" in _raw(tools.fea_text)
    assert not FEA_LOCK.locked() and not tools.fea_button.disabled


def test_calibration_time_limit_discards_a_late_result(tab: Tab, monkeypatch) -> None:
    import notchtube.solvers.calibrate as calibrate_mod

    real = calibrate_mod.calibrate

    def slow(*args: object, **kwargs: object) -> object:
        time.sleep(1.0)
        return real(*args, **kwargs)

    monkeypatch.setattr(calibrate_mod, "calibrate", slow)
    tools = tab.session.tools
    monkeypatch.setattr(tools.tasks, "time_limit_s", 0.3)
    csv = b"tension_n,total_deg\n0.5,10\n1.0,20\n1.5,30\n"
    tools.calibrate("m.csv", csv)
    time.sleep(0.6)
    assert "time limit of 0.3 s" in _raw(tools.calibrate_text)  # shown while it still runs
    assert tools.tasks.join(10)
    assert "time limit" in _raw(tools.calibrate_text) and tools.apply_calibration.disabled
    assert "calibrated" not in tools._results


# -- 5. stale verdicts ----------------------------------------------------------------------
def test_failed_analysis_clears_the_previous_verdict(tab: Tab, monkeypatch) -> None:
    """The review's case: the gripper report rejects a jaw geometry validation accepted
    (validation now rejects max_jaw_angle 20 itself, so the report is made to raise)."""
    import notchtube.app.dashboard._session as session_mod

    _load_paper_optimum(tab)
    assert "PASS" in _raw(tab.session.panels.check_text)
    real = session_mod.gripper_readout

    def report(design: Design) -> str:
        if design.name == "D1 reference segment":
            raise DesignError("gripper.max_jaw_angle", "20 deg is below the 25.9 deg needed")
        return real(design)

    monkeypatch.setattr(session_mod, "gripper_readout", report)
    d1 = Design.preset("default").to_dict()
    tab.session.upload_design("d1.json", json.dumps(d1).encode())
    assert tab.session.wait_idle(60)
    assert tab.session.design.name == "D1 reference segment"
    check = _raw(tab.session.panels.check_text)
    assert "PASS" not in check and "FAIL" in check  # the check of D1 itself (142 %)
    gripper = html.unescape(_raw(tab.session.panels.gripper_report))
    assert "not available for this design" in gripper and "max_jaw_angle" in gripper


def test_check_that_raises_replaces_the_verdict_with_the_reason(tab: Tab, monkeypatch) -> None:
    import notchtube.app.dashboard._session as session_mod

    _load_paper_optimum(tab)
    assert "PASS" in _raw(tab.session.panels.check_text)
    real = session_mod.stress_check

    def check(design: Design) -> object:
        if design.notches.count == 7:
            raise DesignError("notches.count", "7 is not checkable (injected)")
        return real(design)

    monkeypatch.setattr(session_mod, "stress_check", check)
    tab.set("notches.count", 7)
    text = _raw(tab.session.panels.check_text)
    assert "PASS" not in text and "injected" in text and "not available" in text


# -- 6. a failed first update of a loaded design -----------------------------------------------
def test_failed_load_keeps_the_last_good_design_and_recovers(tab: Tab, monkeypatch) -> None:
    import notchtube.app.dashboard._session as session_mod

    real = session_mod.solve

    def solve(design: Design, *args: object, **kwargs: object) -> object:
        if design.notches.count == 7:
            raise RuntimeError("cannot solve seven")
        return real(design, *args, **kwargs)

    monkeypatch.setattr(session_mod, "solve", solve)
    good = tab.session.design
    tab.session.upload_design("seven.json", b'{"notches": {"count": 7}}')
    assert tab.session.wait_idle(30)
    assert "Could not load" in tab.status and "cannot solve seven" in tab.status
    assert "RuntimeError" not in tab.status
    assert tab.session.design == good
    assert tab.session.panels.controls["notches.count"].handle.value == good.notches.count
    tab.set("cables.bending_tension", 1.7)
    assert tab.session.state.bending_tension == 1.7 and "Error" not in tab.status


# -- 7. malformed frames ----------------------------------------------------------------------
def test_malformed_frames_are_one_log_line_and_the_tab_carries_on(
    dashboard, tab: Tab, caplog
) -> None:
    other = Tab(dashboard)
    try:
        uuid = tab.probe.labels["Bending tension (N)"]
        frames = [
            b"\xff\x00garbage",
            msgspec.msgpack.encode({"type": "NoSuchMessage"}),
            msgspec.msgpack.encode([1, 2, 3]),
            msgspec.msgpack.encode({"type": "ViewerCameraMessage", "wxyz": "x"}),
            msgspec.msgpack.encode({"type": "GuiUpdateMessage", "uuid": uuid, "updates": [1]}),
        ]
        with caplog.at_level(logging.WARNING, logger="notchtube.app.dashboard._guard"):
            for frame in frames:
                tab.probe._ws.send(frame)
            tab.probe._ws.send("text frame")
            tab.probe.set_value("Bending tension (N)", 1.6)
            assert tab.probe.wait_for(
                lambda p: "F_b 1.60 N" in (p.markdown_containing("Bending") or "")
            )
        dropped = [r for r in caplog.records if "malformed websocket frame" in r.getMessage()]
        assert len(dropped) == len(frames) + 1
        assert all(r.exc_info is None for r in dropped)
        assert not tab.probe.closed and tab.session.client.client_id in dashboard.sessions
        other.probe.set_value("Bending tension (N)", 1.2)
        assert other.probe.wait_for(
            lambda p: "F_b 1.20 N" in (p.markdown_containing("Bending") or "")
        )
    finally:
        other.probe.close()
