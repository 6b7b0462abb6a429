"""The camera-regions page of `naokit ui` in real headless Chromium (playwright), against the
simulated camera behind a real localhost HTTP server."""

import argparse
import urllib.request

import pytest

from naokit.ui.server import App, serve_in_thread
from naokit.vision.settings import web
from naokit.vision.settings.regions import RegionSet

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
        "--disable-component-update", "--no-first-run"]


@pytest.fixture
def server(tmp_path):
    parser = argparse.ArgumentParser()
    web.add_arguments(parser)
    args = parser.parse_args(["--camera-regions", str(tmp_path / "regions.json"), "--camera-seed", "3"])
    app = App()
    web.install(app, args)
    srv, base = serve_in_thread(app)
    yield base, tmp_path / "regions.json"
    srv.shutdown()
    srv.server_close()




def test_api_rejects_bad_regions(server, post_json):
    base, path = server
    status, body = post_json(base, "/camera/api/regions", {"regions": [{"color": "red", "x": 300, "y": 0, "w": 50, "h": 5}]})
    assert status == 400 and "outside the 320x240 image" in body["error"]
    assert not path.exists()
    with urllib.request.urlopen(base + "/camera/image.png") as r:
        assert r.headers["Content-Type"] == "image/png" and r.read()[:4] == b"\x89PNG"


def test_drag_undo_send_in_chromium(server):
    base, path = server
    sync_api = pytest.importorskip("playwright.sync_api")
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 1000, "height": 800})
            page.goto(base + "/camera")
            page.wait_for_function("document.getElementById('view').width === 640")
            box = page.locator("#view").bounding_box()

            def drag(x0, y0, x1, y1):  # image pixels; the canvas shows the image at 2x
                page.mouse.move(box["x"] + 2 * x0 + 1, box["y"] + 2 * y0 + 1)
                page.mouse.down()
                page.mouse.move(box["x"] + 2 * x1 + 1, box["y"] + 2 * y1 + 1, steps=4)
                page.mouse.up()

            page.click("#colour-orange")
            drag(40, 30, 70, 50)
            page.click("#colour-green")
            drag(150, 60, 160, 80)
            drag(200, 100, 230, 120)
            page.click("#undo")
            assert page.locator("#list li").count() == 2
            # the overlay draws the orange rectangle's border over the image
            rgba = page.evaluate("Array.from(document.getElementById('view').getContext('2d')"
                                 ".getImageData(2*40+1, 2*40, 1, 1).data)")
            assert rgba[:3] == [255, 140, 0]
            page.click("#send")
            page.wait_for_function("document.getElementById('status').textContent.startsWith('saved')")
        finally:
            browser.close()
    rs = RegionSet.load(path)
    assert [(r.color, r.rect) for r in rs.regions] == [("orange", (40, 30, 30, 20)), ("green", (150, 60, 10, 20))]
