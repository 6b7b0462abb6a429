"""LoLA adapter overhead and the adapter + walking engine share of the 12 ms cycle (targets: adapter <= 1 ms p99 per cycle on loopback; adapter + walking engine <= 20 % of the cycle).

Set-up: `naokit sim serve-lola --tcp 127.0.0.1:P` in its own process (12 ms wall-time pacing, as
LoLA), the client `naokit.robot.lola.LolaRobot` over TCP loopback in this process.
Phases: `stand` (the adapter alone: read every packet, answer with a full Position/Stiffness
command) and `walk` (the walking engine at 150 mm/s on the same port).
Measured as CPU time (time.thread_time, per thread) - the machine is shared by several agents
and loaded, so wall-clock latencies would measure the load, not the code:
  * adapter per cycle = socket read + decode of the packet (reader thread) + encode + send of
    the command (controller thread);
  * engine per cycle = `WalkingEngine.cycle()` (its own thread_time measurement).
Cycle rate and jitter (wall clock, packet arrivals) are reported as observed under that load.

    nice .venv/bin/python benchmarks/lola_overhead.py [--seconds 20] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

from naokit.robot.serve_lola import ServeLola

CYCLE_MS = 12.0


def stats_ms(v) -> dict:
    v = np.asarray(v, dtype=float)
    return {"median": round(float(np.median(v)), 4), "p99": round(float(np.percentile(v, 99)), 4),
            "mean": round(float(np.mean(v)), 4), "n": int(v.size)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seconds", type=float, default=20.0, help="seconds per phase (default: 20)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    from naokit.robot.connect import open_robot
    from naokit.walk.engine import WalkingEngine

    srv = ServeLola(["--once"])
    port = srv.port
    t_end = time.monotonic() + 120
    while True:
        try:
            # the machine is loaded (load average ~20 on 2 cores): the 10-missed-deadline safe stop is
            # disabled here so the CPU cost can be measured; missed deadlines are counted and reported
            robot = open_robot(f"lola+tcp://127.0.0.1:{port}?timeout_ms=5000", max_missed=10**9)
            break
        except Exception:
            if time.monotonic() > t_end:
                raise
            time.sleep(0.5)
    phases = {}
    try:
        n = int(round(a.seconds / robot.dt))
        engine = WalkingEngine(robot)  # built before the robot is commanded (its set-up takes > 10 cycles)
        # stand: the adapter alone
        q = robot.joint_angles()
        robot.command(q, np.ones(26))
        robot.decode_s.clear()
        robot.encode_send_s.clear()
        robot.arrivals.clear()
        for _ in range(n):
            robot.step(1)
        phases["stand"] = {"read_decode": list(robot.decode_s), "encode_send": list(robot.encode_send_s),
                           "arrivals": list(robot.arrivals), "engine": None}
        # walk: the walking engine on the same port
        engine.start()
        engine.set_speed(0.15, 0.0, 0.0)
        engine.compute_times.clear()
        robot.decode_s.clear()
        robot.encode_send_s.clear()
        robot.arrivals.clear()
        fell = False
        for _ in range(n):
            if engine.cycle().fallen:
                fell = True
                break
            robot.step()
        phases["walk"] = {"read_decode": list(robot.decode_s), "encode_send": list(robot.encode_send_s),
                          "arrivals": list(robot.arrivals), "engine": list(engine.compute_times), "fell": fell}
        missed = robot.missed_total
    finally:
        robot.close()
        srv.close()
    rows = []
    out = {}
    for name, ph in phases.items():
        k = min(len(ph["read_decode"]), len(ph["encode_send"]))
        adapter = (np.asarray(ph["read_decode"][:k]) + np.asarray(ph["encode_send"][:k])) * 1000.0
        d = {"adapter_ms": stats_ms(adapter), "read_decode_ms": stats_ms(np.asarray(ph["read_decode"]) * 1000),
             "encode_send_ms": stats_ms(np.asarray(ph["encode_send"]) * 1000),
             "cycle_wall_ms": stats_ms(np.diff(ph["arrivals"]) * 1000)}
        if ph["engine"]:
            eng = np.asarray(ph["engine"]) * 1000.0
            m = min(k, eng.size)
            total = adapter[:m] + eng[:m]
            d["engine_ms"] = stats_ms(eng)
            d["adapter_plus_engine_ms"] = stats_ms(total)
            d["share_of_cycle_mean_pct"] = round(100 * float(np.mean(total)) / CYCLE_MS, 2)
            d["share_of_cycle_p99_pct"] = round(100 * float(np.percentile(total, 99)) / CYCLE_MS, 2)
            d["fell"] = ph.get("fell", False)
        out[name] = d
        rows.append([name, d["adapter_ms"]["median"], d["adapter_ms"]["p99"],
                     d.get("engine_ms", {}).get("median", "-"), d.get("engine_ms", {}).get("p99", "-"),
                     d.get("share_of_cycle_mean_pct", "-"), d.get("share_of_cycle_p99_pct", "-"),
                     d["cycle_wall_ms"]["median"], d["cycle_wall_ms"]["p99"]])
    walk = out["walk"]
    result = {
        "name": "lola_overhead",
        "command": f"nice .venv/bin/python benchmarks/lola_overhead.py --seconds {a.seconds:g} --json",
        "seeds": [0], "scene_set": "serve-lola field, V6, perfect robot, TCP loopback, 12 ms pacing",
        "targets": {"adapter_p99_ms": "<= 1", "adapter_plus_engine_share_pct": "<= 20"},
        "adapter_p99_ms": out["stand"]["adapter_ms"]["p99"],
        "target_adapter_met": out["stand"]["adapter_ms"]["p99"] <= 1.0 and walk["adapter_ms"]["p99"] <= 1.0,
        "target_share_met_mean": walk["share_of_cycle_mean_pct"] <= 20.0,
        "target_share_met_p99": walk["share_of_cycle_p99_pct"] <= 20.0,
        "missed_deadlines": int(missed), "phases": out,
        "note": "CPU time (thread_time) per cycle; machine shared by several agents and loaded - wall-clock "
                "cycle figures show that load",
        "tables": [{"name": "overhead", "title": "LoLA adapter and walking engine per 12 ms cycle, CPU time [ms] "
                    "(TCP loopback, serve-lola in its own process; loaded machine)",
                    "columns": ["phase", "adapter median", "adapter p99", "engine median", "engine p99",
                                "adapter+engine mean [% of cycle]", "adapter+engine p99 [% of cycle]",
                                "cycle wall median", "cycle wall p99"],
                    "rows": rows}],
    }
    if a.json:
        print(json.dumps(result, indent=2))
    else:
        for r in rows:
            print(r)
    return 0


if __name__ == "__main__":
    os.environ.setdefault("MUJOCO_GL", "egl")
    raise SystemExit(main())
