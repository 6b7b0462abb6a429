"""End to end: `naokit.sim.lola_server` (MuJoCo NAO over LoLA) <-> `naokit.robot.lola`
(the Robot port), over a Unix socket, and through the stdlib relay over TCP. Error paths that
need a misbehaving LoLA (changing body id, wrong packet size, silence) use a scripted peer
written here: a broken real robot cannot exist on this machine."""

import socket
import threading
import time

import numpy as np
import pytest

from naokit.errors import DeviceError, SafetyStop
from naokit.robot import lola_protocol as lp
from naokit.robot.connect import open_robot, parse_robot_url
from naokit.robot.lola_relay import STIFFNESS_ZERO, Relay, msgpack_object_end
from naokit.robot.port import JOINT_INDEX
from naokit.sim.lola_server import LolaSimServer, make_server_robot


@pytest.fixture
def served(tmp_path):
    started = []

    def start(inject="4", fixture="field", pace=False, body="v6"):
        robot, seed = make_server_robot(inject, fixture, body=body)
        path = str(tmp_path / f"robocup{len(started)}")
        srv = LolaSimServer(robot, ("unix", path), pace=pace, seed=seed, log=lambda m: None)
        th = threading.Thread(target=srv.serve, daemon=True)
        th.start()
        started.append((srv, th))
        return srv, path

    yield start
    for srv, th in started:
        srv.stop()
        th.join(5)


def test_port_over_lola_reads_gravity_and_follows_commands(served):
    srv, path = served()
    with open_robot(f"lola:{path}", safe_posture="hold", timeout_s=3.0) as r:
        assert r.dt == pytest.approx(0.012)
        assert r.body_id.startswith("SIMNAOV6") and len(r.body_id) == 20
        r.step(30)  # let the drop onto the floor settle
        # accelerometer sign: LoLA sends -specific force; the port gives +9.81 upward when upright
        assert r.imu().accel[2] == pytest.approx(9.81, abs=0.6)
        assert r.packet().accelerometer[2] == pytest.approx(-9.81, abs=0.6)
        truth_acc = srv.robot.imu().accel
        assert truth_acc[2] > 9.0  # the simulator's own (port) reading agrees in sign
        q = r.joint_angles()
        np.testing.assert_allclose(q, srv.robot.joint_angles(), atol=0.01)  # (the server may be a cycle ahead)
        target = q.copy()
        target[JOINT_INDEX["HeadYaw"]] = 0.3
        r.command(target, np.ones(26))
        r.step(80)
        assert r.joint_angles()[JOINT_INDEX["HeadYaw"]] == pytest.approx(0.3, abs=0.03)
        assert srv.robot.true_joint_angles()[JOINT_INDEX["HeadYaw"]] == pytest.approx(
            0.3 - srv.robot.faults.encoder_offsets[JOINT_INDEX["HeadYaw"]], abs=0.03)
        fsr = r.fsr()
        assert fsr.left.sum() + fsr.right.sum() == pytest.approx(5.36 * 9.81, rel=0.25)  # V6 mass on the feet
        assert r.time() == pytest.approx(r.packets * 0.012, abs=0.05)
    assert 0 < srv.stats.commands <= srv.stats.packets  # lock-step: never more commands than packets


def test_second_client_is_refused_clearly(served):
    srv, path = served()
    with open_robot(f"lola:{path}") as r:
        r.step(2)
        with pytest.raises(DeviceError, match="another client is connected"):
            open_robot(f"lola:{path}")
    assert srv.stats.refused_clients == 1


def test_missing_socket_and_bad_urls(tmp_path, unused_tcp_port):
    with pytest.raises(DeviceError, match="no such socket"):
        open_robot(f"lola:{tmp_path / 'nothing'}")
    for bad in ("lola+tcp://host", "lola+tcp://h:99999", "robot", "lola+tcp://h:x"):
        with pytest.raises(Exception, match="--robot"):
            parse_robot_url(bad)
    with pytest.raises(DeviceError, match="refused"):
        open_robot(f"lola+tcp://127.0.0.1:{unused_tcp_port}")


def _sat_down_not_fallen(srv) -> bool:
    """True for a robot that was resting in its crouch when its stiffness reached 0: torso upright
    within the fall tilt, well above the floor, knees bent. Taken from the server's record of that
    cycle (`ServerStats.relaxed`): the ideal simulated robot has no gear friction, so once limp it
    folds up within ~0.5 s whatever its posture (a real NAO's gears hold the crouch), and the
    wall-clock time between that cycle and the end of the test varies from run to run."""
    rec = srv.stats.relaxed
    assert rec is not None, "the stiffness never reached 0"
    q = rec["joint_angles"]
    return (rec["torso_tilt_rad"] < srv.robot.config.fall_tilt and rec["torso_height_m"] > 0.15
            and min(q[JOINT_INDEX["LKneePitch"]], q[JOINT_INDEX["RKneePitch"]]) > 1.5)


def test_missed_deadlines_trigger_the_safe_stop(served, cpu_headroom):
    srv, path = served()
    r = open_robot(f"lola:{path}", safe_posture="sit", timeout_s=3.0)
    r.step(20)
    r.command(r.joint_angles(), np.ones(26))
    r.step(5)
    time.sleep(0.6)  # the controller "hangs": > 10 cycles without coming back to step()
    with pytest.raises(SafetyStop, match="missed its 12 ms deadline"):
        for _ in range(400):
            r.step(1)
    r.close()
    # the robot was taken to the crouch and its stiffness faded to 0 - it did not fall. The crouch
    # rests with the torso ~0.22 m high, right at the standing robot's fall height (0.20 m,
    # SimRobot.fallen), so "fell" here means what it does for a sitting robot: torso tilted past
    # the fall tilt, or down near the floor (a NAO lying on its front or back has its torso about
    # 0.05-0.08 m high).
    assert float(np.max(srv._stiffness)) == 0.0
    assert _sat_down_not_fallen(srv)
    # the crouch is the upright one (sit_posture: torso over the hips), not a backward lean
    assert srv.stats.relaxed["torso_tilt_rad"] < np.radians(12.0)


def test_close_sits_down_before_stiffness_off(served):
    srv, path = served()
    with open_robot(f"lola:{path}", safe_posture="sit", timeout_s=3.0) as r:
        r.command(r.joint_angles(), np.ones(26))
        r.step(10)
    assert float(np.max(srv._stiffness)) == 0.0
    assert _sat_down_not_fallen(srv)


def _scripted_lola(path, packets, hold_s=0.0):
    """A misbehaving LoLA peer sending the given byte strings, one per 12 ms."""
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    srv.bind(path)
    srv.listen(1)

    def run():
        conn, _ = srv.accept()
        try:
            for data in packets:
                conn.sendall(data)
                time.sleep(0.012)
            time.sleep(hold_s)
        except OSError:
            pass
        conn.close()
        srv.close()

    th = threading.Thread(target=run, daemon=True)
    th.start()
    return th


def _packet(body="P0000074A05S93D00047"):
    return lp.encode_sensor(lp.SensorPacket(robot_config=(body, "6.0.0", "P0000073A05S92P00039", "6.0.0")))


def test_body_id_change_is_an_error(tmp_path):
    path = str(tmp_path / "robocup")
    _scripted_lola(path, [_packet()] * 5 + [_packet("P0000074A05S93D00099")] * 5, hold_s=1.0)
    r = open_robot(f"lola:{path}")
    with pytest.raises(DeviceError, match="body id changed"):
        r.step(20)
    r.close()


def test_wrong_size_and_silent_peer_are_clear_errors(tmp_path, cpu_headroom):
    path = str(tmp_path / "a")
    _scripted_lola(path, [_packet(), _packet() + b"\x00\x00\x00\x00", _packet()], hold_s=1.0)
    r = open_robot(f"lola:{path}")
    with pytest.raises(DeviceError, match="sensor packet"):
        r.step(5)
    r.close()
    path = str(tmp_path / "b")
    _scripted_lola(path, [_packet()] * 3, hold_s=2.0)
    r = open_robot(f"lola:{path}", timeout_s=0.3)
    with pytest.raises(DeviceError, match="stopped sending"):
        r.step(50)
    r.close()


def test_relay_end_to_end_and_watchdog(served):
    """sim serve-lola on a Unix socket <- relay (stdlib only) <- TCP client adapter."""
    srv, path = served(pace=True)
    relay = Relay(path, "127.0.0.1", 0, silence_cycles=12, log=lambda m: None)
    relay.connect_lola()
    th = threading.Thread(target=relay.run, daemon=True)
    th.start()
    try:
        r = open_robot(f"lola+tcp://127.0.0.1:{relay.port}", safe_posture="hold", timeout_s=3.0)
        assert r.body_id == srv.robot_config[0]
        r.step(10)
        assert relay.stats["forwarded_commands"] == 0 and relay.stats["stiffness_zero"] == 0  # read-only: untouched
        q = r.joint_angles()
        q[JOINT_INDEX["HeadPitch"]] = 0.2
        r.command(q, np.full(26, 0.9))
        r.step(60)
        assert r.joint_angles()[JOINT_INDEX["HeadPitch"]] == pytest.approx(0.2, abs=0.04)
        assert relay.stats["forwarded_commands"] >= 50
        assert float(np.min(srv._stiffness)) == pytest.approx(0.9, abs=1e-6)
        with pytest.raises(DeviceError, match="another client"):
            open_robot(f"lola+tcp://127.0.0.1:{relay.port}")
        r._close_socket()  # the link dies without a goodbye: the relay answers stiffness 0 itself
        t_end = time.monotonic() + 3.0
        while relay.stats["stiffness_zero"] < 5 and time.monotonic() < t_end:
            time.sleep(0.02)
        assert relay.stats["stiffness_zero"] >= 5
        while float(np.max(srv._stiffness)) != 0.0 and time.monotonic() < t_end + 3.0:
            time.sleep(0.02)  # the server applies it at its next cycle
        assert float(np.max(srv._stiffness)) == 0.0
    finally:
        relay.close()


def test_relay_msgpack_framing_is_exact():
    data = lp.encode_full_command()
    assert msgpack_object_end(data) == len(data) == 786
    assert msgpack_object_end(data[:-1]) is None
    assert msgpack_object_end(STIFFNESS_ZERO) == len(STIFFNESS_ZERO)
    assert set(lp.decode_command(STIFFNESS_ZERO)) == {"Stiffness"}
    assert msgpack_object_end(_packet()) == 896
    with pytest.raises(ValueError):
        msgpack_object_end(b"\xc1")
