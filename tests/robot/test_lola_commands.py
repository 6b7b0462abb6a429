"""`--robot lola...` on the walking commands and the leg calibration: the unchanged algorithms
through the Robot port over LoLA against the simulator served by serve-lola."""

import json
import threading

import pytest

from naokit.cli import main
from naokit.sim.lola_server import LolaSimServer, make_server_robot


def _serve(tmp_path, fixture="field", inject="3", truth_port=None):
    robot, seed = make_server_robot(inject, fixture)
    path = str(tmp_path / "robocup")
    truth = ("tcp", "127.0.0.1", truth_port) if truth_port is not None else None
    srv = LolaSimServer(robot, ("unix", path), pace=False, seed=seed, log=lambda m: None, truth=truth)
    th = threading.Thread(target=srv.serve, daemon=True)
    th.start()
    return srv, th, path


def test_walking_engine_runs_at_the_ports_12_ms_cycle(tmp_path):
    from naokit.robot.connect import open_robot
    from naokit.walk.engine import WalkingEngine

    srv, th, path = _serve(tmp_path)
    try:
        with open_robot(f"lola:{path}", timeout_s=2.0) as robot:
            engine = WalkingEngine(robot)
            assert engine.dt == pytest.approx(0.012)
            engine.start(transition_s=0.3, settle_s=0.1)
            assert engine.gait.dt == pytest.approx(0.012)
            engine.set_speed(0.1, 0.0, 0.0)
            for _ in range(60):
                assert not engine.cycle().fallen
                robot.step()
            assert robot.cycle_stats()["packets"] >= 90
    finally:
        srv.stop()
        th.join(5)
    assert not srv.robot.fallen()


@pytest.mark.slow
def test_walk_run_over_lola_runs_the_engine_at_12_ms(tmp_path, capsys):
    srv, th, path = _serve(tmp_path)
    try:
        assert main(["walk", "run", "--robot", f"lola:{path}", "--vx", "150", "--seconds", "2", "--json"]) == 0
    finally:
        srv.stop()
        th.join(5)
    d = json.loads(capsys.readouterr().out)
    assert d["cycle_ms"] == pytest.approx(12.0)  # the walking engine runs at the port's cycle
    assert not d["fell"] and not srv.robot.fallen()
    assert d["odometry_mm_s_deg_s"][0] > 40.0  # it walked forward (odometry, no ground truth)
    assert srv.robot.robot_pose_2d()[0] > -0.98  # and the simulator agrees (started at x = -1)
    assert max(srv._stiffness) == 0.0  # sat down, stiffness off at the end


@pytest.mark.slow
def test_walk_straight_over_lola_with_sim_truth(tmp_path, capsys, unused_tcp_port):
    tport = unused_tcp_port
    srv, th, path = _serve(tmp_path, truth_port=tport)
    try:
        assert main(["walk", "straight", "--robot", f"lola:{path}", "--distance", "250", "--speed", "150",
                     "--sim-truth", f"127.0.0.1:{tport}", "--json"]) == 0
    finally:
        srv.stop()
        th.join(5)
    d = json.loads(capsys.readouterr().out)
    assert "SIMULATOR ONLY" in d["end_point_source"]
    assert 150.0 < d["end_mm"][0] < 450.0 and not d["fell"]
    assert abs(d["deviation_deg"]) < 20.0


def test_walk_straight_on_a_robot_checks_the_end_point_before_walking(tmp_path, capsys):
    rc = main(["walk", "straight", "--robot", f"lola:{tmp_path / 'nothing'}", "--distance", "100", "--end-mm", "nan", "0"])
    err = capsys.readouterr().err  # refused by the option's validator, before connecting
    assert rc == 2 and "--end-mm" in err and "finite" in err and err.count("\n") == 1


@pytest.mark.slow
def test_legs_calibrate_over_lola_matches_injected_offsets(tmp_path, capsys, unused_tcp_port):
    tport = unused_tcp_port
    srv, th, path = _serve(tmp_path, fixture="template_torso", inject="2", truth_port=tport)
    try:
        assert main(["legs", "calibrate", "--robot", f"lola:{path}", "--sim-truth", f"127.0.0.1:{tport}",
                     "--out", str(tmp_path / "cal"), "--json", "--quiet"]) == 0
    finally:
        srv.stop()
        th.join(5)
    d = json.loads(capsys.readouterr().out)
    assert d["rms_error_deg"] < 0.1
