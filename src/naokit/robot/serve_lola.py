"""`naokit sim serve-lola` in its own process, for benchmarks that drive the simulated robot over
LoLA from outside (`benchmarks/lola_*.py`): free loopback ports, start, wait, stop.

    with ServeLola(["--inject", "3", "--once"], truth=True) as srv:
        srv.wait_truth()                         # the truth endpoint answers: the server is up
        url = f"lola+tcp://127.0.0.1:{srv.port}"

The robot port itself is never probed (a `--once` server would take the probe for its one
client); a caller without `--truth` retries its own connection instead.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import time


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def naokit_command(*args: str) -> list[str]:
    """`naokit ARGS` as a command line of this interpreter."""
    return [sys.executable, "-m", "naokit", *args]


class ServeLola:
    """The server process on free loopback ports (`port`, `truth_port` with truth=True)."""

    def __init__(self, args: list[str], truth: bool = False, stderr=subprocess.DEVNULL):
        self.port = free_port()
        self.truth_port = free_port() if truth else None
        cmd = ["sim", "serve-lola", "--tcp", f"127.0.0.1:{self.port}"]
        if truth:
            cmd += ["--truth", f"127.0.0.1:{self.truth_port}"]
        self.proc = subprocess.Popen(naokit_command(*cmd, *args), stdout=subprocess.DEVNULL, stderr=stderr,
                                     text=True)

    def wait_truth(self, timeout: float = 120.0) -> None:
        """Block until the truth endpoint accepts a connection (RuntimeError after `timeout` s)."""
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            try:
                socket.create_connection(("127.0.0.1", self.truth_port), timeout=1.0).close()
                return
            except OSError:
                time.sleep(0.5)
        raise RuntimeError(f"serve-lola did not come up on port {self.truth_port}")

    def close(self, timeout: float = 30.0) -> None:
        """Let a `--once` server end by itself; terminate it after `timeout` s."""
        try:
            self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.terminate()

    def __enter__(self) -> ServeLola:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
