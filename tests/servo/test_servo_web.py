"""The servo page of `naokit ui` in real headless Chromium (playwright), against the simulated
servo behind a real localhost HTTP server."""

import argparse
import json
import urllib.request

import pytest

from naokit.servo import web
from naokit.ui.server import App, serve_in_thread

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--no-first-run"]


@pytest.fixture
def server():
    parser = argparse.ArgumentParser()
    web.add_arguments(parser)
    args = parser.parse_args(["--servo-bus", "sim://?seed=2"])
    app = App()
    web.install(app, args)
    srv, base = serve_in_thread(app)
    yield base
    srv.shutdown()
    srv.server_close()




def test_api_rejects_bad_input(server, post_json):
    assert post_json(server, "/servo/api/pid", {"p": "0x1ffff", "i": 0, "d": 0})[0] == 400
    status, body = post_json(server, "/servo/api/position", {"deg": "abc"})
    assert status == 400 and "deg" in body["error"]
    status, body = post_json(server, "/servo/api/position", {"deg": 170})
    assert status == 200 and "clamped" in body["warning"]


def test_page_controls_the_servo_in_chromium(server):
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page()
            page.goto(server + "/servo")
            page.wait_for_function("document.getElementById('status').textContent.startsWith('connected')")
            # PID fields -> firmware registers
            page.fill("#p", "0x0600")
            page.fill("#i", "0x0000")
            page.fill("#d", "0x1800")
            page.click("#setpid")
            page.wait_for_function("document.getElementById('status').textContent.includes('D=0x1800')")
            page.click("#enable")
            page.wait_for_function("document.getElementById('pwm').textContent === 'PWM on'")
            # slider to 40 deg (fires 'change' like a user releasing it)
            page.eval_on_selector("#slider", "e => { e.value = 40; e.dispatchEvent(new Event('change')); }")
            page.wait_for_function("document.getElementById('status').textContent.startsWith('commanded 40')")
            # the simulated lever moves in (page-driven) real time; live plot collects samples
            page.wait_for_function(
                "servoSamples.length > 5 && Math.abs(servoSamples[servoSamples.length-1].pos - 40) < 4",
                timeout=15000)
            page.click("#read")
            page.wait_for_function("document.getElementById('readout').textContent.includes('deg')")
            readout = float(page.text_content("#readout").split()[0])
            assert abs(readout - 40) < 4
            duties = page.evaluate("servoSamples.map(s => s.duty)")
            assert max(duties) > 0.05  # the weight needs positive duty at +40 deg
            # the canvas got drawn (not blank)
            painted = page.evaluate(
                "(() => { const c = document.getElementById('plot'); const d = c.getContext('2d')"
                ".getImageData(0, 0, c.width, c.height).data; let n = 0;"
                " for (let k = 3; k < d.length; k += 4) if (d[k]) n++; return n; })()")
            assert painted > 500
            page.click("#disable")
            page.wait_for_function("document.getElementById('pwm').textContent === 'PWM off'")
        finally:
            browser.close()
    with urllib.request.urlopen(server + "/servo/api/state") as r:
        st = json.loads(r.read())
    assert st["pid"] == {"p": 0x0600, "i": 0, "d": 0x1800, "deadband": 1} and not st["pwm_enabled"]
