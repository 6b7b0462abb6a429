"""Fixtures shared by the test folders: a free local TCP port and a JSON POST client."""

from __future__ import annotations

import json
import urllib.error
import urllib.request

import pytest

from naokit.robot.serve_lola import free_port


@pytest.fixture
def unused_tcp_port() -> int:
    """A local TCP port nothing listens on (bound once to pick it, then released)."""
    return free_port()


def _post_json(base: str, path: str, obj) -> tuple[int, dict]:
    req = urllib.request.Request(base + path, data=json.dumps(obj).encode(), method="POST",
                                 headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read())


@pytest.fixture
def post_json():
    """post_json(base_url, path, obj) -> (HTTP status, decoded JSON body), errors included."""
    return _post_json
