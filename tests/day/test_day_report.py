"""DIR/report.html in real headless Chromium (playwright): self-contained (no network request
at all), shows every stage, a failed stage with its reason, and - after a full simulated day
(slow) - the pictures and the table of the report's figures next to naokit's."""

from __future__ import annotations

import json

import pytest

from naokit.cli import main
from naokit.day.pipeline import DayFolder, run_day
from naokit.day.real_robot import LolaDayRobot
from naokit.day.report import write_report
from naokit.day.stages import STAGES, DayContext

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--no-first-run"]


def _render(path, screenshot):
    sync_api = pytest.importorskip("playwright.sync_api")
    requests = []
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1200, "height": 900})
            page.on("request", lambda r: requests.append(r.url))
            page.goto(path.resolve().as_uri())
            page.wait_for_load_state("load")
            text = page.inner_text("body")
            images = page.eval_on_selector_all("img", "els => els.map(e => [e.naturalWidth, e.src.slice(0, 15)])")
            page.screenshot(path=str(screenshot), full_page=True)
        finally:
            browser.close()
    # the page itself is the only request: images are data URIs, nothing is fetched
    assert [u for u in requests if not u.startswith(("file://", "data:"))] == []
    assert screenshot.stat().st_size > 10_000
    return text, images


def test_report_of_a_failed_day_shows_the_reason_in_chromium(tmp_path):
    # a real robot over LoLA without a camera: the first stage stops with a clear reason
    folder = DayFolder(tmp_path / "day")
    folder.claim({"robot": "lola:test"})
    robot = LolaDayRobot("lola:test")
    recs = run_day(STAGES, folder, DayContext(robot, folder.root))
    assert [r.status for r in recs] == ["failed"] + ["not run"] * (len(STAGES) - 1)
    path = write_report(folder.root, None, 1.0, 0.5)
    text, images = _render(path, tmp_path / "failed.png")
    assert "camera-settings" in text and "failed" in text and "--camera-top DEVICE" in text
    assert "0.0118 deg/mm" in text  # the report's figures table is always there


@pytest.mark.slow
def test_full_simulated_day_report_in_chromium(tmp_path, capsys):
    out = tmp_path / "day"
    assert main(["day", "--robot", "sim", "--robot-seed", "2", "--out", str(out), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["report"] == str(out / "report.html")
    assert [s["status"] for s in d["stages"]] == ["ok"] * 5
    text, images = _render(out / "report.html", tmp_path / "day.png")
    for stage in ("camera-settings", "camera-matrix", "legs", "walk-check", "export"):
        assert stage in text
    assert len(images) >= 7 and all(w > 100 and src.startswith("data:image/") for w, src in images)
    assert "0.0118 deg/mm" in text and "0.0019 deg/mm" in text
