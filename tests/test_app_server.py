"""Server tests of the dashboard: a real viser server on port 0, driven through GUI handles
and a protocol-level probe tab (no browser)."""

from __future__ import annotations

import html
import math

import pytest
from notchtube.app.dashboard import Dashboard
from notchtube.solvers.design import Design

from tests.support.tabs import Tab

pytestmark = pytest.mark.filterwarnings("ignore::DeprecationWarning")


def test_opens_at_the_designs_own_pose_as_the_cli_solves_it(tab: Tab, d1: Design) -> None:
    """Nothing is injected: the tab shows D1 at its file's tensions, the pose `notchtube
    solve` computes, and a downloaded design carries the same tensions."""
    from notchtube.solvers.bending import solve

    state = tab.session.state
    assert state is not None and state.converged
    assert tab.session.design == d1
    assert state.bending_tension == d1.cables.bending_tension
    assert state.bending_angle == pytest.approx(solve(d1).bending_angle, abs=1e-12)
    assert "Bending angle Θ" in tab.results
    assert tab.probe.wait_for(lambda p: p.markdown_containing("Bending angle Θ") is not None)


def test_tension_change_changes_angle_and_results(tab: Tab) -> None:
    tab.set("cables.bending_tension", 1.0)
    low, text_low = tab.session.state.bending_angle, tab.results
    tab.set("cables.bending_tension", 1.5)
    high, text_high = tab.session.state.bending_angle, tab.results
    assert high > low > 0.0
    assert text_low != text_high
    assert f"{math.degrees(high):.2f}°" in text_high
    assert tab.session.timings[-1].kind == "update"  # no remesh for a tension change
    # The browser side (probe) receives the new readout.
    assert tab.probe.wait_for(
        lambda p: f"{math.degrees(high):.2f}°" in (p.markdown_containing("Bending angle") or "")
    )


def test_readouts_leave_in_a_frame_before_the_scene(tab: Tab) -> None:
    """The results text travels in a GUI-only frame ahead of the scene's frame, so the
    browser can show it without waiting for a WebGL frame (app.dashboard._transport)."""
    results = tab.session.panels.results._impl.uuid
    for tension in (1.1, 1.2, 1.3):
        tab.probe.frames.clear()
        tab.set("cables.bending_tension", tension)
        assert tab.probe.wait_for(
            lambda p: any(k.startswith("SceneNode") for f in p.frames for k in f[1])
        )
        frames = list(tab.probe.frames)
        readout = next(i for i, f in enumerate(frames) if results in f[2])
        scene = next(
            i for i, f in enumerate(frames) if any(k.startswith("SceneNode") for k in f[1])
        )
        assert readout < scene
        assert all(kind.startswith("Gui") for kind in frames[readout][1])


def test_probe_slider_event_reaches_the_session(tab: Tab) -> None:
    tab.probe.set_value("Bending tension (N)", 1.25)
    assert tab.probe.wait_for(lambda p: "F_b 1.25 N" in (p.markdown_containing("Bending") or ""))
    assert tab.session.wait_idle()
    assert tab.session.state.bending_tension == 1.25


def test_invalid_value_is_rejected_and_last_good_design_kept(tab: Tab) -> None:
    good_design, good_state = tab.session.design, tab.session.state
    tab.set("tube.inner_diameter", 3.2)  # the tube's OD is 3.0 mm
    assert "tube.inner_diameter" in tab.status
    assert "3.2" in tab.status and "outer_diameter 3" in tab.status
    assert "kept the last good design" in tab.status
    assert tab.session.design == good_design
    assert tab.session.state is good_state
    assert tab.probe.wait_for(
        lambda p: any("tube.inner_diameter" in html.unescape(m) for m in p.markdown.values())
    )
    tab.set("tube.inner_diameter", 2.6)  # a valid value works again and clears the message
    assert tab.session.design.tube.inner_diameter == 2.6
    assert "Error" not in tab.status


def test_drag_of_twenty_events_last_value_wins(tab: Tab) -> None:
    values = [round(0.5 + 0.05 * i, 2) for i in range(20)]
    for value in values:
        tab.probe.set_value("Bending tension (N)", value)
    last = f"F_b {values[-1]:.2f} N"
    assert tab.probe.wait_for(lambda p: last in (p.markdown_containing("Bending") or ""))
    assert tab.session.wait_idle()
    assert tab.session.state.bending_tension == values[-1]


def test_notch_count_change_rebuilds(tab: Tab) -> None:
    assert tab.session.scene.notch_nodes == 12
    tab.set("notches.count", 20)
    state = tab.session.state
    assert len(state.angles) == 20 and tab.session.design.notches.count == 20
    assert tab.session.timings[-1].kind == "geometry"
    assert tab.session.scene.notch_nodes == 20
    assert "of 20" in tab.results
    tab.set("cables.bending_tension", 1.0)  # tension only: same mesh, no rebuild
    assert tab.session.timings[-1].kind == "update"
    assert tab.session.scene.notch_nodes == 20


def test_tabs_hold_their_own_designs(dashboard: Dashboard) -> None:
    first, second = Tab(dashboard), Tab(dashboard)
    try:
        first.set("cables.bending_tension", 0.5)
        second.set("cables.bending_tension", 1.5)
        second.set("notches.count", 8)
        assert first.session.design.cables.bending_tension == 0.5
        assert first.session.design.notches.count == 12
        assert second.session.design.notches.count == 8
        assert first.session.panels.controls["notches.count"].handle.value == 12
    finally:
        first.probe.close()
        second.probe.close()


def test_exception_in_an_update_is_shown_and_the_next_change_works(
    tab: Tab, monkeypatch: pytest.MonkeyPatch
) -> None:
    import notchtube.app.dashboard._session as session_mod

    real = session_mod.solve
    calls = {"n": 0}

    def flaky(*args: object, **kwargs: object) -> object:
        calls["n"] += 1
        if calls["n"] == 1:
            raise RuntimeError("injected failure")
        return real(*args, **kwargs)

    monkeypatch.setattr(session_mod, "solve", flaky)
    good = tab.session.design
    tab.set("cables.bending_tension", 0.75)
    assert "Update failed" in tab.status and "injected failure" in tab.status
    assert tab.session.design == good and tab.session.errors == 1
    tab.set("cables.bending_tension", 0.8)
    assert tab.session.design.cables.bending_tension == 0.8
    assert "Error" not in tab.status


def test_preset_and_design_upload(tab: Tab) -> None:
    tab.session.load_preset("unilateral-wrist")
    assert tab.session.wait_idle()
    wrist = Design.preset("unilateral-wrist")
    assert tab.session.design.notches.pattern == wrist.notches.pattern
    assert tab.session.panels.controls["notches.count"].handle.value == wrist.notches.count
    assert "Loaded preset" in tab.status

    before = tab.session.design
    tab.session.upload_design("bad.toml", b"[tube]\nouter_diameter = -1.0\n")
    assert tab.session.wait_idle()
    assert "tube.outer_diameter" in tab.status and "-1" in tab.status
    assert tab.session.design == before

    tab.session.upload_design("huge.toml", b"#" * (1 << 20 + 1))
    assert "limited to 1 MB" in tab.status

    tab.session.upload_design("ok.json", b'{"notches": {"count": 7}}')
    assert tab.session.wait_idle()
    assert tab.session.design.notches.count == 7
    assert tab.session.panels.controls["notches.count"].handle.value == 7


def test_design_download_round_trips(tab: Tab) -> None:
    from notchtube.solvers.design import parse_design_text

    tab.set("notches.count", 9)
    tab.session.download_design(False)
    name = "D1-reference-segment.toml"
    assert tab.probe.wait_for(lambda p: name in p.downloads)
    data = parse_design_text(tab.probe.downloads[name], json_format=False)
    assert Design.from_dict(data) == tab.session.design


def _download(tab: Tab, fmt: str) -> bytes:
    tab.session.export(fmt)
    assert tab.session.tools.tasks.join(60)
    name = (
        f"D1-reference-segment-{fmt}.zip"
        if fmt in ("dxf", "svg")
        else f"D1-reference-segment.{fmt}"
    )
    assert tab.probe.wait_for(lambda p: name in p.downloads, 30), (
        tab.session.panels.files_status.content
    )
    return tab.probe.downloads[name]


def test_exports_are_valid_files(tab: Tab) -> None:
    import io
    import xml.etree.ElementTree as ElementTree
    import zipfile

    import ezdxf
    import trimesh
    from notchtube.geometry import tube_mesh

    expected = tube_mesh(tab.session.design)
    stl = trimesh.load(io.BytesIO(_download(tab, "stl")), file_type="stl")
    assert stl.is_watertight
    assert stl.volume == pytest.approx(expected.volume_mm3, rel=1e-6)
    glb = trimesh.load(io.BytesIO(_download(tab, "glb")), file_type="glb", force="mesh")
    assert glb.is_watertight
    with zipfile.ZipFile(io.BytesIO(_download(tab, "3mf"))) as archive:
        assert "3D/3dmodel.model" in archive.namelist()
    # DXF and SVG come zipped with the JSON sidecar, as `notchtube export` writes them.
    with zipfile.ZipFile(io.BytesIO(_download(tab, "dxf"))) as archive:
        assert archive.namelist() == ["D1-reference-segment.dxf", "D1-reference-segment.json"]
        doc = ezdxf.read(io.StringIO(archive.read("D1-reference-segment.dxf").decode()))
    assert len(doc.modelspace()) > 0
    with zipfile.ZipFile(io.BytesIO(_download(tab, "svg"))) as archive:
        assert archive.namelist() == ["D1-reference-segment.svg", "D1-reference-segment.json"]
        assert ElementTree.fromstring(archive.read("D1-reference-segment.svg")).tag.endswith("svg")


def test_compensate_and_calibrate_tools(tab: Tab) -> None:
    tools = tab.session.tools
    tools.target.value, tools.grip.value = 60.0, 1.0
    tools.compensate()
    assert tools.tasks.join(30)
    assert "Bending tension" in tools.compensate_text.content
    tools._apply("compensated")
    assert tab.session.wait_idle()
    assert math.degrees(tab.session.state.bending_angle) == pytest.approx(60.0, abs=0.01)
    assert tab.session.state.gripper_tension == 1.0

    tools.calibrate("bad.csv", b"tension_n,total_deg\n0.5,abc\n")
    assert tools.tasks.join(30)
    assert (
        "line 2" in tools.calibrate_text.content
        and "Nothing was fitted" in tools.calibrate_text.content
    )
    tools.calibrate("huge.csv", b"0" * (10 * 1024 * 1024 + 1))
    assert "limited to 10 MB" in tools.calibrate_text.content


def test_latest_wins_worker_coalesces_and_survives_errors() -> None:
    import threading
    import time

    from notchtube.app.dashboard._worker import FairLock, LatestWinsWorker, Wake

    seen: list[Wake] = []
    gate = threading.Event()

    def job(wake: Wake) -> None:
        gate.wait(5)
        seen.append(wake)
        if len(seen) == 1:
            raise RuntimeError("first run fails")

    errors: list[BaseException] = []
    worker = LatestWinsWorker(job, name="test-worker", on_error=errors.append)
    worker.wake()
    time.sleep(0.05)  # the first run is blocked in the job
    for _ in range(20):
        worker.wake()
    gate.set()
    assert worker.wait_idle(5)
    assert len(seen) == 2 and seen[1].count == 20  # 20 wake-ups, one run
    assert seen[1].first <= seen[1].last
    assert len(errors) == 1 and worker.runs == 2
    worker.close()

    lock, order = FairLock(), []
    lock.__enter__()
    threads = []
    for i in range(5):
        thread = threading.Thread(
            target=lambda i=i: (lock.__enter__(), order.append(i), lock.__exit__())
        )
        thread.start()
        threads.append(thread)
        time.sleep(0.02)  # queue them in a known order
    lock.__exit__()
    for thread in threads:
        thread.join(5)
    assert order == [0, 1, 2, 3, 4]


def test_locked_worker_serves_wakeups_that_arrive_while_it_waits_for_the_lock() -> None:
    import threading

    from notchtube.app.dashboard._worker import FairLock, LatestWinsWorker

    lock, seen = FairLock(), []
    worker = LatestWinsWorker(seen.append, name="locked", lock=lock)
    lock.__enter__()  # another tab's update holds the CPU
    worker.wake()
    threading.Event().wait(0.05)
    assert not seen  # waiting for its turn
    for _ in range(9):
        worker.wake()  # these arrive while it waits
    lock.__exit__()
    assert worker.wait_idle(5)
    assert [w.count for w in seen] == [10]  # one run served all ten
    worker.close()


def test_activity_gate_counts_active_workers_and_wakes_waiters() -> None:
    import threading
    import time

    from notchtube.app.dashboard._worker import ActivityGate, LatestWinsWorker

    gate, release = ActivityGate(), threading.Event()
    worker = LatestWinsWorker(lambda wake: release.wait(5), name="gated", gate=gate)
    assert gate.active == 0 and gate.wait_quiet(0.01)
    worker.wake()
    worker.wake()  # still one active worker
    assert gate.active == 1
    assert not gate.wait_quiet(0.05)
    started = time.perf_counter()
    threading.Timer(0.1, release.set).start()
    assert gate.wait_quiet(5)
    assert time.perf_counter() - started >= 0.09  # woke when the run ended, not before
    assert gate.active == 0
    worker.close()
    worker.wake()  # a closed worker never counts again
    assert gate.active == 0


def test_colour_modes_change_colours_and_legend(tab: Tab) -> None:
    panels = tab.session.panels
    assert "utilisation" in panels.legend.content  # the default mode, with solvers.stress
    for mode, words in (("strain", "bending strain"), ("sections", "notches alternately")):
        panels.colour_mode.value = mode
        assert tab.session.wait_idle()
        assert words in panels.legend.content
    panels.show_ghost.value = False
    assert tab.session.wait_idle()
    assert tab.session.options_shown().show_ghost is False


def test_review_glb_is_the_bent_coloured_assembly(tab: Tab, tmp_path) -> None:
    import io

    import trimesh
    from notchtube.geometry.export import export_files
    from notchtube.geometry.review import vertex_colours
    from notchtube.geometry.tube import tube_mesh

    tab.set("cables.bending_tension", 1.0)
    assert tab.session.wait_idle()
    state = tab.session.state
    tab.session.export("review")
    assert tab.session.tools.tasks.join(60)
    name = "D1-reference-segment-review.glb"
    assert tab.probe.wait_for(lambda p: name in p.downloads, 30), (
        tab.session.panels.files_status.content
    )
    data = tab.probe.downloads[name]
    path = tmp_path / "cli.glb"
    mode = tab.session.options_shown().colour_mode  # the View folder's (default: governing)
    colours = vertex_colours(tube_mesh(state.design), state, mode)
    export_files(state.design, glb=path, deformed=True, chain=state.chain, colours=colours)
    assert data == path.read_bytes()  # exactly what `notchtube export --deformed --glb` writes
    scene = trimesh.load(io.BytesIO(data), file_type="glb")
    assert {"tube", "body", "moving_jaw"} <= set(scene.geometry)
    assert scene.bounds[1][0] > 2.0e-3  # bent towards +x (the GLB is in metres)


def test_scene_gripper_quaternion_matches_the_tip_frame() -> None:
    """The closed-form y-rotation quaternion of app.dashboard._scene equals SO3.from_matrix."""
    import numpy as np
    import viser
    from notchtube.app.dashboard._scene import _wxyz
    from notchtube.solvers.bending import solve

    for tension in (0.0, 0.7, 3.0):
        frame = solve(Design.default(), tension).chain.tip_frame()
        expected = viser.transforms.SO3.from_matrix(frame[:3, :3]).wxyz
        got = _wxyz(frame)
        assert min(np.abs(got - expected).max(), np.abs(got + expected).max()) < 1e-12
