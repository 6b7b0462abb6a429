"""The day's pipeline (naokit.day.pipeline): typed artefacts passed between stages, atomic
files in DIR, resume at the first unfinished stage, --only, failures, foreign folders, Ctrl-C.

The stages here are small arithmetic stages (the pipeline is the component under test; the real
stages run in tests/day/test_day_sim.py)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import pytest

from naokit.day.pipeline import Artefact, DayFolder, Stage, StageOutput, check_stage_names, run_day
from naokit.errors import InputError
from naokit.fileio import atomic_write_json, read_json


@dataclass
class Number(Artefact):
    """A float artefact; `Square` is the same format under another kind and file."""

    KIND = "number"
    FILE = "number.json"
    value: float

    def save(self, path: Path) -> None:
        atomic_write_json(path, {"value": self.value})

    @classmethod
    def load(cls, path: Path):
        return cls(read_json(path)["value"])


class Square(Number):
    KIND = "square"
    FILE = "square.json"


class Ctx:
    def __init__(self, start=3.0, fail=None, interrupt=None):
        self.start, self.fail, self.interrupt, self.calls = start, fail, interrupt, []


def make_number(ctx, inputs):
    ctx.calls.append("number")
    return StageOutput([Number(ctx.start)], f"number {ctx.start}", {"value": ctx.start})


def make_square(ctx, inputs):
    ctx.calls.append("square")
    if ctx.fail == "square":
        raise InputError("the square stage was told to fail")
    if ctx.interrupt == "square":
        raise KeyboardInterrupt
    v = inputs[Number].value
    return StageOutput([Square(v * v)], f"square {v * v}", {"square": v * v})


def report(ctx, inputs):
    ctx.calls.append("report")
    return StageOutput([], f"{inputs[Number].value} squared is {inputs[Square].value}", {})


STAGES = (Stage("number", "a number", (), (Number,), make_number),
          Stage("square", "its square", (Number,), (Square,), make_square),
          Stage("report", "says so", (Number, Square), (), report))
ID = {"robot": "sim", "robot_seed": 1}


def day(tmp_path, ctx, only=None):
    folder = DayFolder(tmp_path / "day")
    folder.claim(ID)
    return run_day(STAGES, folder, ctx, only)


def test_stages_pass_artefacts_and_write_them_atomically(tmp_path):
    ctx = Ctx(3.0)
    recs = day(tmp_path, ctx)
    assert [r.status for r in recs] == ["ok", "ok", "ok"]
    assert recs[2].summary == "3.0 squared is 9.0"
    assert read_json(tmp_path / "day" / "square.json") == {"value": 9.0}
    assert read_json(tmp_path / "day" / "stages" / "square.json")["status"] == "ok"
    assert not list((tmp_path / "day").rglob("*.tmp"))


def test_second_run_resumes_and_skips_finished_stages(tmp_path):
    day(tmp_path, Ctx())
    ctx = Ctx()
    recs = day(tmp_path, ctx)
    assert ctx.calls == [] and all(r.status == "skipped" for r in recs)


def test_failing_stage_stops_the_day_keeps_finished_and_resumes_there(tmp_path):
    ctx = Ctx(fail="square")
    recs = day(tmp_path, ctx)
    assert [r.status for r in recs] == ["ok", "failed", "not run"]
    assert "told to fail" in recs[1].error
    rec = read_json(tmp_path / "day" / "stages" / "square.json")
    assert rec["status"] == "failed" and "told to fail" in rec["error"]
    ctx2 = Ctx()
    recs = day(tmp_path, ctx2)
    assert ctx2.calls == ["square", "report"]  # the finished stage is not repeated
    assert recs[0].status == "skipped" and recs[1].status == "ok"


def test_only_reruns_one_stage_from_the_artefacts_in_dir_and_later_stages_become_stale(tmp_path):
    day(tmp_path, Ctx(3.0))
    (tmp_path / "day" / "number.json").write_text(json.dumps({"value": 4.0}))  # an edited input
    ctx = Ctx()
    day(tmp_path, ctx, only=["square"])
    assert ctx.calls == ["square"]
    assert read_json(tmp_path / "day" / "square.json") == {"value": 16.0}
    ctx = Ctx()
    recs = day(tmp_path, ctx)
    # number.json changed after `number` ran -> number reruns (writing 3 again), square's input
    # changed since it ran -> square reruns; report's inputs are back to what it saw: kept
    assert ctx.calls == ["number", "square"]
    assert read_json(tmp_path / "day" / "square.json") == {"value": 9.0}
    assert [r.status for r in recs] == ["ok", "ok", "skipped"]


def test_only_needs_the_inputs_in_dir(tmp_path):
    with pytest.raises(InputError, match="run the day without --only"):
        day(tmp_path, Ctx(), only=["square"])


def test_only_validation():
    with pytest.raises(InputError, match="at least one stage"):
        check_stage_names(STAGES, [])
    with pytest.raises(InputError, match="unknown stage 'sqare'"):
        check_stage_names(STAGES, ["sqare"])
    assert check_stage_names(STAGES, None) is None


def test_half_written_or_foreign_stage_record_is_rerun(tmp_path):
    day(tmp_path, Ctx())
    (tmp_path / "day" / "stages" / "square.json").write_text('{"format": "naokit-day-stage/1", "na')
    ctx = Ctx()
    day(tmp_path, ctx)
    # square is redone; it writes the same square.json, so `report` (same inputs) stays finished
    assert ctx.calls == ["square"]


def test_folder_of_another_robot_or_seed_is_refused_with_the_reason(tmp_path):
    day(tmp_path, Ctx())
    with pytest.raises(InputError, match=r"robot_seed 1 \(this run: 2\)"):
        DayFolder(tmp_path / "day").claim({"robot": "sim", "robot_seed": 2})
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not a naokit day folder"):
        DayFolder(other).claim(ID)
    (tmp_path / "file").write_text("x")
    with pytest.raises(InputError, match="not a folder"):
        DayFolder(tmp_path / "file").claim(ID)


def test_ctrl_c_keeps_finished_stages_and_the_next_run_resumes(tmp_path):
    with pytest.raises(KeyboardInterrupt):
        day(tmp_path, Ctx(interrupt="square"))
    assert read_json(tmp_path / "day" / "stages" / "number.json")["status"] == "ok"
    assert not (tmp_path / "day" / "stages" / "square.json").exists()
    ctx = Ctx()
    day(tmp_path, ctx)
    assert ctx.calls == ["square", "report"]
