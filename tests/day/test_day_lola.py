"""`naokit day --robot lola:PATH`: the day's stages on a robot over LoLA - here the MuJoCo
simulator speaking LoLA (`naokit.sim.lola_server.LolaSimServer`, in a thread).

The robot's cameras are V4L2 devices on a real NAO; no such device can exist here, so the test
stands a fake in at that hardware boundary (`naokit.day.real_robot.open_camera`):
`MujocoV4L2StandIn` serves what the served MuJoCo robot's top/bottom camera renders at that
moment (its true, mis-mounted cameras), exposed through the simulated sensor with the settings
last applied - a camera port with the V4L2 camera's interface. For camera-settings the stand-in
is the simulated camera of the tuning test bench (`SimCamera`, the venue's colour scene).
Everything else is real: LoLA packets over a Unix socket, the tuner, the field-line
calibration, the straight walks; the errors are judged against the served robot's injected
faults (independent truth)."""

from __future__ import annotations

import json
import math
import threading

import numpy as np
import pytest

from naokit.cli import main
from naokit.robot.serve_lola import free_port
from naokit.vision.camera import NAO_CONTROLS, Frame, check_settings, controls_by_name, yuv_to_yuyv


class MujocoV4L2StandIn:
    """Fake at the hardware boundary (see the module docstring)."""

    def __init__(self, server, which: str, venue, seed: int, width: int = 320, height: int = 240) -> None:
        self.server, self.robot, self.which, self.venue = server, server.robot, which, venue
        self.rng = np.random.default_rng(seed)
        self.size = (width, height)
        self._controls = controls_by_name(NAO_CONTROLS)
        self._settings = {k: c.default for k, c in self._controls.items()}
        self.captures = 0

    def controls(self):
        return dict(self._controls)

    def settings(self):
        return dict(self._settings)

    def apply(self, settings):
        self._settings.update(check_settings(settings, self._controls, "camera settings"))

    def wait_settled(self):
        pass

    @property
    def now(self):
        return self.robot.time()

    def capture(self) -> Frame:
        from naokit.day.robots import expose_yuv

        self.captures += 1
        rgb = self.robot.render(self.which, *self.size)  # the robot as it stands now
        yuv = expose_yuv(np.ascontiguousarray(rgb[..., ::-1]), self._settings, self.venue, self.rng)
        return Frame(yuv_to_yuyv(yuv), self.robot.time(), dict(self._settings))


def _serve(path, fixture="field", faults=None, seed=3, truth_port=None, pace=False):
    from naokit.robot import lola_protocol as lp
    from naokit.sim import SimConfig, SimRobot
    from naokit.sim.lola_server import LolaSimServer
    from naokit.vision.adapters.sim_shots import standard_pose

    kw = {"pose": standard_pose()} if fixture == "field" else {}
    robot = SimRobot(config=SimConfig(control_dt=lp.CYCLE_S), faults=faults, seed=seed, fixture=fixture, body="v6", **kw)
    truth = ("tcp", "127.0.0.1", truth_port) if truth_port is not None else None
    srv = LolaSimServer(robot, ("unix", str(path)), pace=pace, seed=seed, log=lambda m: None, truth=truth)
    th = threading.Thread(target=srv.serve, daemon=True)
    th.start()
    return srv, th


def test_real_robot_options_are_checked_before_any_work(tmp_path, capsys):
    out = tmp_path / "day"
    assert main(["day", "--camera-top", "/dev/video0", "--out", str(out)]) == 2  # sim: no camera options
    assert "for a real robot" in capsys.readouterr().err
    assert main(["day", "--robot", f"lola:{tmp_path / 's'}", "--end-mm", "1500", "0", "--sim-truth", "127.0.0.1:1",
                 "--out", str(out)]) == 2
    assert "choose one" in capsys.readouterr().err
    assert not out.exists()


def test_camera_settings_on_lola_need_the_regions_page_file(tmp_path, capsys, monkeypatch):
    import naokit.day.real_robot as rr
    from naokit.vision.adapters.sim_camera import SimCamera

    monkeypatch.setattr(rr, "open_camera", lambda dev: SimCamera(rng=np.random.default_rng(1)))
    out = tmp_path / "day"
    rc = main(["day", "--robot", f"lola:{tmp_path / 'robocup'}", "--camera-top", "/dev/video-top", "--out", str(out),
               "--only", "camera-settings"])
    assert rc == 2  # an expected failure: one line, exit 2 (naokit's convention)
    err = capsys.readouterr()
    assert "regions page" in err.out + err.err and "Traceback" not in err.err
    rec = json.loads((out / "stages" / "camera-settings.json").read_text())
    assert rec["status"] == "failed" and "--camera-regions" in rec["error"]
    html = (out / "report.html").read_text()
    assert "failed" in html and "--camera-regions" in html  # the report shows what failed and why


@pytest.mark.slow
def test_camera_settings_and_camera_matrix_on_lola_with_camera_stand_ins(tmp_path, capsys, monkeypatch):
    import naokit.day.real_robot as rr
    from naokit.sim import Faults
    from naokit.vision.adapters.sim_camera import HEIGHT, WIDTH, SimCamera, default_regions
    from naokit.vision.adapters.sim_shots import true_offsets
    from naokit.vision.matrix.lines import equivalent_line_truth
    from naokit.vision.settings.regions import RegionSet
    from naokit.vision.settings.testbench import venue_of

    rng = np.random.default_rng(7)
    cam = {c: tuple(math.radians(v) for v in rng.uniform(-2.5, 2.5, 3)) for c in ("top", "bottom")}
    faults = Faults(Faults.from_seed(7).encoder_offsets, cam, math.radians(0.8), math.radians(-0.6))
    sock = tmp_path / "robocup"
    out = tmp_path / "day"
    regions = RegionSet(WIDTH, HEIGHT)  # what the regions page writes (`naokit ui`, page /camera)
    regions.set_all(default_regions())
    regions.save(tmp_path / "camera_regions.json")
    venue = venue_of(5)
    # the server runs in this process (a thread), so a render holds it up: a longer LoLA timeout
    base = ["day", "--robot", f"lola:{sock}?timeout_ms=5000", "--camera-top", "/dev/video-top", "--camera-bottom", "/dev/video-bottom",
            "--camera-regions", str(tmp_path / "camera_regions.json"), "--out", str(out), "--json"]

    monkeypatch.setattr(rr, "open_camera", lambda dev: SimCamera(venue, rng=np.random.default_rng(2)))
    assert main(base + ["--only", "camera-settings"]) == 0
    d = json.loads(capsys.readouterr().out)
    st = {s["name"]: s for s in d["stages"]}["camera-settings"]
    assert st["status"] == "ok" and st["evaluations"] == 100 and "fraction_of_optimum" not in st

    # paced at LoLA's 12 ms wall-time cycle, as a robot: the control loop keeps answering while the
    # cameras capture (as fast as the client, the simulated robot would stand for many minutes)
    srv, th = _serve(sock, faults=faults, seed=7, pace=True)
    stand_ins = {}

    def open_camera(dev):
        which = "top" if dev.endswith("top") else "bottom"
        stand_ins[which] = MujocoV4L2StandIn(srv, which, venue, seed=len(stand_ins))
        return stand_ins[which]

    monkeypatch.setattr(rr, "open_camera", open_camera)
    try:
        assert main(base + ["--only", "camera-matrix"]) == 0
    finally:
        srv.stop()
        th.join(5)
    d = json.loads(capsys.readouterr().out)
    st = {s["name"]: s for s in d["stages"]}["camera-matrix"]
    assert st["status"] == "ok" and "max_offset_error_deg" not in st  # no truth on a real robot
    assert stand_ins["top"].captures >= 10 and stand_ins["bottom"].captures >= 10
    # the tuned settings were applied to the robot's cameras
    tuned = json.loads((out / "camera_settings.json").read_text())["settings"]
    assert stand_ins["top"].settings()["exposure"] == tuned["exposure"]
    eq = equivalent_line_truth(true_offsets(faults), st["fitted"])
    err = {n: st["estimated_deg"][n] - math.degrees(eq[n]) for n in st["fitted"]}
    assert max(abs(v) for v in err.values()) < 0.6, err  # hidden offsets up to 2.5 deg found over LoLA
    assert st["rms_px_after"] < 0.25 * st["rms_px_before"]


def _day_folder_with_calibration(out, spec, faults):
    """The day folder as an earlier legs stage left it: here the perfect calibration of the robot."""
    from naokit.day.artefacts import JointCalibration
    from naokit.day.pipeline import DayFolder
    from naokit.robot.calibration import JointCalibration as JC

    folder = DayFolder(out)
    folder.claim({"robot": spec})
    JointCalibration(JC(np.array(faults.encoder_offsets))).save(folder.artefact_path(JointCalibration))


@pytest.mark.slow
def test_walk_check_on_lola_with_sim_truth_reports_every_run_and_the_spread(tmp_path, capsys, monkeypatch):
    import naokit.day.stages as stages
    from naokit.sim import Faults

    monkeypatch.setattr(stages, "WALK_DISTANCE_MM", 300.0)  # short walks: the test's time
    monkeypatch.setattr(stages, "WALK_RUNS_REAL", 2)
    sock, out = tmp_path / "robocup", tmp_path / "day"
    faults = Faults.from_seed(3)
    _day_folder_with_calibration(out, f"lola:{sock}", faults)
    tport = free_port()
    srv, th = _serve(sock, faults=faults, seed=3, truth_port=tport)
    try:
        rc = main(["day", "--robot", f"lola:{sock}", "--out", str(out), "--only", "walk-check",
                   "--sim-truth", f"127.0.0.1:{tport}", "--json"])
    finally:
        srv.stop()
        th.join(5)
    assert rc == 0
    st = {s["name"]: s for s in json.loads(capsys.readouterr().out)["stages"]}["walk-check"]
    assert st["runs_per_case"] == 2 and st["falls_before"] == 0 and st["falls_after"] == 0
    assert st["deviation_after_std_deg_per_mm"] is not None
    rep = json.loads((out / "walk_report.json").read_text())
    for case in ("before", "after"):
        runs = rep["cases"][case]["runs"]
        assert len(runs) == 2 and all("SIMULATOR ONLY" in r["end_point_source"] for r in runs)
        assert all(150.0 < r["end_mm"][0] < 600.0 for r in runs)  # walked forward about the distance


@pytest.mark.slow
def test_walk_check_on_lola_uses_the_entered_end_points(tmp_path, capsys, monkeypatch):
    import naokit.day.stages as stages
    from naokit.sim import Faults

    monkeypatch.setattr(stages, "WALK_DISTANCE_MM", 200.0)
    monkeypatch.setattr(stages, "WALK_RUNS_REAL", 1)
    sock, out = tmp_path / "robocup", tmp_path / "day"
    faults = Faults.from_seed(4)
    _day_folder_with_calibration(out, f"lola:{sock}", faults)
    srv, th = _serve(sock, faults=faults, seed=4)
    try:  # before: 20 mm to the left over 200 mm, after: 2 mm to the right
        rc = main(["day", "--robot", f"lola:{sock}", "--out", str(out), "--only", "walk-check",
                   "--end-mm", "200", "20", "--end-mm", "200", "-2", "--json"])
    finally:
        srv.stop()
        th.join(5)
    assert rc == 0
    st = {s["name"]: s for s in json.loads(capsys.readouterr().out)["stages"]}["walk-check"]
    for key, (x, y) in (("deviation_before_deg_per_mm", (200.0, 20.0)), ("deviation_after_deg_per_mm", (200.0, -2.0))):
        assert st[key] == pytest.approx(abs(math.degrees(math.atan2(y, x))) / math.hypot(x, y), rel=1e-3)
