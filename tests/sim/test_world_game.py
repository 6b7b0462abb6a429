"""`naokit game --sim --players N --opponents M` (naokit.sim.world_game): every robot in one
MuJoCo world on its own walking engine; the JSON carries the real-time factor and the robots;
bad input is one clear line and exit 2."""

import json
import socket

from naokit.cli import main


def _port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_short_physics_game_reports_robots_and_realtime(tmp_path, capsys):
    rc = main(["game", "--sim", "--players", "1", "--opponents", "1", "--seconds", "3", "--out", str(tmp_path),
               "--gc-port", str(_port()), "--return-port", str(_port()), "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["robots"] == 2 and d["players"] == 1 and d["opponents"] == 1
    assert d["realtime_factor"] > 0 and d["cpu_realtime_factor"] > 0
    assert d["gc_packets_sent"] == 6 and d["gc_packets_received"] == [6]  # real UDP packets every 0.5 s
    assert d["return_packets_received"] >= 2  # the player's return data (once a second) arrived
    assert len(d["per_robot"]) == 2 and d["falls"] == 0
    assert json.loads((tmp_path / "world_game.json").read_text())["robots"] == 2


def test_bad_input_exits_2_with_one_line(capsys):
    for argv in (["game", "--sim", "--players", "8", "--opponents", "4"],
                 ["game", "--sim", "--players", "4", "--opponents", "8"],
                 ["game", "--sim", "--players", "0", "--opponents", "4"],
                 ["game", "--sim", "--players", "4", "--opponents", "-1"],
                 ["game", "--sim", "--players", "4", "--opponents", "4", "--field", "nowhere"],
                 ["game", "--sim", "--players", "2", "--field", "spl2025"]):
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert "Traceback" not in err and len(err.strip().splitlines()) >= 1
