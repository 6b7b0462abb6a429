"""UDP endpoints (the UDP adapter behind the `Datagram` port, `naokit.net.port`) and the
receivers of GameController data, return data and team messages, which take any `Datagram`. Non-blocking; every received datagram is decoded and malformed ones are
counted and ignored, so a bad packet never reaches (or crashes) the behaviour.

Tests and the demo use 127.0.0.1; on a robot, bind to "" (all interfaces) and send team
messages to the broadcast address of the robot network.
"""

from __future__ import annotations

import socket
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from naokit.errors import DeviceError, network_error
from naokit.net import gamecontrol, teammsg
from naokit.net.port import Datagram


def free_udp_port(host: str = "127.0.0.1") -> int:
    """A UDP port on `host` that was free a moment ago (for loopback games and tests side by side)."""
    ep = UdpEndpoint(host, 0)
    port = ep.port
    ep.close()
    return port


class UdpEndpoint:
    """A bound, non-blocking UDP socket: the UDP adapter of the `Datagram` port."""

    def __init__(self, host: str = "127.0.0.1", port: int = 0, broadcast: bool = False, reuse: bool = True):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        if reuse:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        if broadcast:
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
        try:
            self.sock.bind((host, port))
        except (OSError, OverflowError) as exc:
            self.sock.close()
            raise network_error(exc, host, port, "UDP") from None
        self.sock.setblocking(False)

    @property
    def port(self) -> int:
        return self.sock.getsockname()[1]

    def send(self, data: bytes, addr: tuple[str, int]) -> None:
        try:
            self.sock.sendto(data, addr)
        except OSError as exc:
            raise DeviceError(f"cannot send UDP to {addr[0]}:{addr[1]}: {exc.strerror or exc}") from None

    def recv_all(self, max_size: int = 2048) -> list[tuple[bytes, tuple[str, int]]]:
        out = []
        while True:
            try:
                data, addr = self.sock.recvfrom(max_size)
            except (BlockingIOError, InterruptedError):
                return out
            except OSError:  # e.g. ICMP port unreachable reported on the socket
                return out
            out.append((data, addr))

    def close(self) -> None:
        self.sock.close()  # idempotent

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


@dataclass
class ReceiveStats:
    accepted: int = 0
    rejected: Counter = field(default_factory=Counter)  # reason class -> count

    @property
    def rejected_total(self) -> int:
        return sum(self.rejected.values())


def _reason_class(msg: str) -> str:
    if msg.startswith(("truncated", "oversized")) or "too short" in msg or "must be" in msg and "bytes" in msg:
        return "length"
    for key in ("header", "version", "bytes", "teams", "magic", "player"):
        if key in msg:
            return {"bytes": "length", "teams": "foreign_team"}.get(key, key)
    return "other"


class GameControllerReceiver:
    """Receives RoboCupGameControlData, keeps the latest packet for `team_number` and the
    GameController's address (where the return data goes). The return data is answered in
    the version the heard GameController understands (v3 to 12/13, v4 to 14-19)."""

    def __init__(self, team_number: int, host: str = "127.0.0.1", port: int = gamecontrol.GAMECONTROLLER_DATA_PORT,
                 endpoint: Datagram | None = None):
        self.team_number = team_number
        self.endpoint = endpoint if endpoint is not None else UdpEndpoint(host, port, broadcast=True)
        self.stats = ReceiveStats()
        self.last: gamecontrol.GameControlData | None = None
        self.gc_address: str | None = None

    def poll(self) -> list[gamecontrol.GameControlData]:
        got = []
        for data, addr in self.endpoint.recv_all():
            try:
                pkt = gamecontrol.decode(data)
                pkt.team(self.team_number)
            except gamecontrol.PacketError as exc:
                self.stats.rejected[_reason_class(str(exc))] += 1
                continue
            self.stats.accepted += 1
            self.last = pkt
            self.gc_address = addr[0]
            got.append(pkt)
        return got

    def send_return(self, data: gamecontrol.ReturnData, port: int = gamecontrol.GAMECONTROLLER_RETURN_PORT) -> bool:
        """Send return data to the GameController's address (False while none is known)."""
        if self.gc_address is None or self.last is None:
            return False
        self.endpoint.send(gamecontrol.return_for(self.last.version, data), (self.gc_address, port))
        return True

    def close(self) -> None:
        self.endpoint.close()


class TeamChannel:
    """Team messages on port 10000 + team. `send` goes to every address in `dests`: on a robot
    that is the broadcast address of the robot network; in the simulation every robot binds
    its own loopback address 127.0.0.N and `dests` lists the team mates' addresses (a unicast
    fan-out standing in for broadcast, since loopback has no broadcast)."""

    def __init__(self, team_number: int, host: str = "127.0.0.1", dests: list[str] | None = None,
                 payload_limit: int = teammsg.SPL_PAYLOAD_LIMIT, port: int | None = None,
                 drop: Callable[[teammsg.TeamMessage], bool] | None = None, endpoint: Datagram | None = None):
        self.team_number = team_number
        self.port = teammsg.team_port(team_number) if port is None else port
        dests = list(dests) if dests is not None else ["127.0.0.1"]
        self.endpoint = endpoint if endpoint is not None else UdpEndpoint(
            host, self.port, broadcast=any(d.endswith(".255") for d in dests))
        self.dests = dests
        self.payload_limit = payload_limit
        self.stats = ReceiveStats()
        self.sent = 0
        self.drop = drop  # test hook: simulate a lost message on the receiving side

    def send(self, msg: teammsg.TeamMessage) -> None:
        data = teammsg.encode(msg, self.payload_limit)
        for d in self.dests:
            self.endpoint.send(data, (d, self.port))
        self.sent += 1

    def poll(self, own_player: int | None = None) -> list[teammsg.TeamMessage]:
        out = []
        for data, _addr in self.endpoint.recv_all():
            try:
                m = teammsg.decode(data)
            except gamecontrol.PacketError as exc:
                self.stats.rejected[_reason_class(str(exc))] += 1
                continue
            if m.team != self.team_number:
                self.stats.rejected["foreign_team"] += 1
                continue
            if own_player is not None and m.player == own_player:
                continue  # own echo
            if self.drop is not None and self.drop(m):
                self.stats.rejected["dropped"] += 1
                continue
            self.stats.accepted += 1
            out.append(m)
        return out

    def close(self) -> None:
        self.endpoint.close()


def describe(pkt: gamecontrol.GameControlData) -> dict[str, Any]:
    return pkt.to_dict()
