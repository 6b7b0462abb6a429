"""RoboCupGameControlData (GameController -> robots, UDP 3838) and
RoboCupGameControlReturnData versions 3 and 4 (robot -> GameController, UDP 3939), written with
`struct` from the published header layouts (facts only, no code taken over). The per-version
names and the header sources are in `naokit.net.gc_versions`.

| version | league / years          | TeamInfo                                                        | players | RobotInfo                        | bytes | return |
| ------- | ----------------------- | --------------------------------------------------------------- | ------- | -------------------------------- | ----- | ------ |
| 12, 13  | SPL 2019, 2020/21       | teamNumber, teamColour, score, penaltyShot, singleShots(u16)    | 6       | penalty, secsTillUnpenalised     | 54    | v3     |
| 14      | SPL 2022                | ... as 12 + messageBudget(u16)                                  | 7       | penalty, secsTillUnpenalised     | 62    | v4     |
| 15 - 18 | SPL GameController 3    | teamNumber, fieldPlayerColour, goalkeeperColour, goalkeeper,    | 20      | penalty, secsTillUnpenalised     | 118   | v4     |
|         | (2023 - 2025)           | score, penaltyShot, singleShots(u16), messageBudget(u16)        |         |                                  |       |        |
| 19      | HSL GameController 2026 | as 15 - 18                                                      | 20      | penalty, secsTillUnpenalised,    | 198   | v4     |
|         |                         |                                                                 |         | warnings, cautions               |       |        |

The packet header is `"RGme"`, version (u8), packetNumber, playersPerTeam, then for SPL
(12 - 18) competitionPhase, competitionType and for HSL 19 competitionType, stopped; then
gamePhase, state, setPlay, firstHalf, kickingTeam (u8 each), secsRemaining and
secondaryTime (i16 each): always 18 bytes. The byte layouts of 15 - 18 are identical (checked
in the GameController3 header history); only constants changed.

Return data v3 (8 bytes, answered to GameControllers 12 and 13): "RGrt", version 3, team,
player, message (0 = ALIVE). Return data v4 (32 bytes, 14 - 19): "RGrt", version 4, playerNum,
teamNum, fallen (u8: 0 can play, 1 fallen, 255 = unknown - the header's default), pose[3]
(x, y [mm], theta [rad]), ballAge [s] (-1 = never seen), ball[2] (relative [mm]), all float32.
`return_for(version, ...)` answers in the version the heard GameController understands.
GameController3's status-message parser rejects fallen > 1, so a robot that knows whether it
lies should always send 0 or 1 (naokit's behaviour does).

Every malformed packet raises `PacketError` (an `InputError`) with a one-line reason; a
receiver counts and ignores them.
"""

from __future__ import annotations

import math
import struct
from dataclasses import asdict, dataclass, field
from typing import Any

from naokit.errors import InputError
from naokit.net import gc_versions as gcv

GAMECONTROLLER_DATA_PORT = 3838
GAMECONTROLLER_RETURN_PORT = 3939
HEADER = b"RGme"
RETURN_HEADER = b"RGrt"
RETURN_VERSION = 4  # the return version of GameControllers 14-19 (12 and 13: 3)
KICKING_TEAM_NONE = gcv.KICKING_TEAM_NONE
FALLEN_UNKNOWN = 255

_HEADER_FMT = "<4sBBBBBBBBBBhh"  # 18 bytes


@dataclass(frozen=True)
class Layout:
    """Byte layout of one RoboCupGameControlData version."""

    version: int
    league: str  # "SPL" or "HSL"
    team_fmt: str  # struct format of TeamInfo without the players
    team_fields: tuple[str, ...]
    max_players: int
    robot_fields: tuple[str, ...]

    @property
    def return_version(self) -> int:
        return gcv.RETURN_VERSION_FOR[self.version]

    @property
    def states(self) -> tuple[str, ...]:
        return gcv.states(self.version)

    @property
    def robot_fmt(self) -> str:
        return "<" + "B" * len(self.robot_fields)

    @property
    def team_size(self) -> int:
        return struct.calcsize(self.team_fmt) + self.max_players * struct.calcsize(self.robot_fmt)

    @property
    def size(self) -> int:
        return struct.calcsize(_HEADER_FMT) + 2 * self.team_size


_T12 = ("team_number", "team_colour", "score", "penalty_shot", "single_shots")
_T14 = _T12 + ("message_budget",)
_T15 = ("team_number", "field_player_colour", "goalkeeper_colour", "goalkeeper", "score",
        "penalty_shot", "single_shots", "message_budget")
_R2 = ("penalty", "secs_till_unpenalised")
_R4 = ("penalty", "secs_till_unpenalised", "warnings", "cautions")

LAYOUTS: dict[int, Layout] = {
    12: Layout(12, "SPL", "<BBBBH", _T12, 6, _R2),
    13: Layout(13, "SPL", "<BBBBH", _T12, 6, _R2),
    14: Layout(14, "SPL", "<BBBBHH", _T14, 7, _R2),
    **{v: Layout(v, "SPL", "<BBBBBBHH", _T15, 20, _R2) for v in (15, 16, 17, 18)},
    19: Layout(19, "HSL", "<BBBBBBHH", _T15, 20, _R4),
}
SUPPORTED_VERSIONS = tuple(sorted(LAYOUTS))


def _versions_of_size(size: int) -> list[int]:
    return [v for v, lay in LAYOUTS.items() if lay.size == size]


class PacketError(InputError):
    """A packet is malformed, truncated, of an unknown version or not for this team."""


@dataclass
class PlayerInfo:
    penalty: int
    secs_till_unpenalised: int
    warnings: int | None = None  # HSL 19 only
    cautions: int | None = None  # HSL 19 only
    penalty_name: str = ""


@dataclass
class TeamInfo:
    team_number: int
    score: int
    penalty_shot: int
    single_shots: int
    message_budget: int | None  # None before version 14
    players: list[PlayerInfo]
    team_colour: int | None = None  # versions 12-14
    field_player_colour: int | None = None  # versions 15-19
    goalkeeper_colour: int | None = None
    goalkeeper: int | None = None


@dataclass
class GameControlData:
    version: int
    packet_number: int
    players_per_team: int
    competition_phase: int | None  # SPL only
    competition_type: int
    stopped: int | None  # HSL 19 only
    game_phase: int
    state: int
    set_play: int
    first_half: int
    kicking_team: int
    secs_remaining: int
    secondary_time: int
    teams: list[TeamInfo] = field(default_factory=list)

    def name(self, kind: str) -> str | None:
        """The name of enumerated field `kind` ("state", "game_phase", "set_play",
        "competition_type", "competition_phase") as this packet's version's header defines it."""
        return gcv.name(self.version, kind, getattr(self, kind))

    @property
    def state_name(self) -> str:
        """Name of `state` in this version: 5 is "setup" in v17, "standby" in v18, undefined
        ("unknown(5)") in every other version."""
        return self.name("state")

    @property
    def game_phase_name(self) -> str:
        return self.name("game_phase")

    @property
    def set_play_name(self) -> str:
        return self.name("set_play")

    @property
    def is_stopped(self) -> bool:
        """HSL 19 `stopped`: play is stopped (emergency stop) - robots freeze."""
        return bool(self.stopped)

    def team(self, team_number: int) -> TeamInfo:
        """The block of `team_number` (the two blocks swap sides at half-time, so look up by
        number, never by index). Raises `PacketError` for a foreign packet."""
        for t in self.teams:
            if t.team_number == team_number:
                return t
        numbers = [t.team_number for t in self.teams]
        raise PacketError(f"packet is for teams {numbers}, not for team {team_number}")

    def to_dict(self) -> dict[str, Any]:
        """Every field; enumerated fields carry the version's header name (`"state": "setup"`
        for v17 state 5) and their number as `<field>_code`; a field the version lacks is null."""
        d = asdict(self)
        for kind in _ENUM_FIELDS:
            d[f"{kind}_code"] = d[kind]
            d[kind] = self.name(kind)
        d["state_name"] = self.state_name
        d["game_phase_name"] = self.game_phase_name
        d["kicking_team_name"] = "none" if self.kicking_team == KICKING_TEAM_NONE and self.version >= 18 else None
        for t in d["teams"]:
            for key in ("team_colour", "field_player_colour", "goalkeeper_colour"):
                t[f"{key}_name"] = None if t[key] is None else gcv.TEAM_COLOURS.get(t[key], f"unknown({t[key]})")
            for pl in t["players"]:
                pl["penalty_code"] = pl["penalty"]
                pl["penalty"] = pl["penalty_name"]
        layout = LAYOUTS[self.version]
        d["size"] = layout.size
        d["league"] = layout.league
        d["return_version"] = layout.return_version
        return d


_ENUM_FIELDS = ("state", "game_phase", "set_play", "competition_type", "competition_phase")


def _checked_header(data, header: bytes, what: str) -> bytes:
    """`data` as bytes, with its 4-byte header and the version byte after it present."""
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise PacketError(f"expected bytes, got {type(data).__name__}")
    data = bytes(data)
    if len(data) < 5:
        raise PacketError(f"{what} too short ({len(data)} bytes) to hold header and version")
    if data[:4] != header:
        raise PacketError(f"bad {what} header {data[:4]!r}, expected {header!r}")
    return data


def decode(data: bytes) -> GameControlData:
    """Decode one RoboCupGameControlData packet of any supported version (12-19), dispatching on
    the version byte; the header and the exact length are checked."""
    data = _checked_header(data, HEADER, "packet")
    version = data[4]
    layout = LAYOUTS.get(version)
    if layout is None:
        raise PacketError(f"unsupported version {version} (supported: {SUPPORTED_VERSIONS[0]}-{SUPPORTED_VERSIONS[-1]})")
    if len(data) != layout.size:
        other = [v for v in _versions_of_size(len(data)) if v != version]
        hint = f" (that is the length of version {'/'.join(map(str, other))})" if other else ""
        kind = "truncated" if len(data) < layout.size else "oversized"
        raise PacketError(f"{kind}: version {version} packet must be {layout.size} bytes, got {len(data)}{hint}")
    (_, _, packet_number, players_per_team, a, b, game_phase, state, set_play, first_half,
     kicking_team, secs_remaining, secondary_time) = struct.unpack_from(_HEADER_FMT, data, 0)
    if layout.league == "SPL":
        competition_phase, competition_type, stopped = a, b, None
    else:
        competition_phase, competition_type, stopped = None, a, b
    teams = []
    offset = struct.calcsize(_HEADER_FMT)
    robot_size = struct.calcsize(layout.robot_fmt)
    for _ in range(2):
        values = dict(zip(layout.team_fields, struct.unpack_from(layout.team_fmt, data, offset), strict=True))
        offset += struct.calcsize(layout.team_fmt)
        players = []
        for _p in range(layout.max_players):
            r = dict(zip(layout.robot_fields, struct.unpack_from(layout.robot_fmt, data, offset), strict=True))
            offset += robot_size
            r["penalty_name"] = gcv.name(version, "penalty", r["penalty"])
            players.append(PlayerInfo(**r))
        teams.append(TeamInfo(
            team_number=values["team_number"], score=values["score"],
            penalty_shot=values["penalty_shot"], single_shots=values["single_shots"],
            message_budget=values.get("message_budget"), players=players,
            team_colour=values.get("team_colour"),
            field_player_colour=values.get("field_player_colour"),
            goalkeeper_colour=values.get("goalkeeper_colour"), goalkeeper=values.get("goalkeeper")))
    assert offset == layout.size
    return GameControlData(version, packet_number, players_per_team, competition_phase,
                           competition_type, stopped, game_phase, state, set_play, first_half,
                           kicking_team, secs_remaining, secondary_time, teams)


def encode(msg: GameControlData) -> bytes:
    """Encode a `GameControlData` (used by the GameController stand-in of the demo and tests)."""
    layout = LAYOUTS.get(msg.version)
    if layout is None:
        raise PacketError(f"unsupported version {msg.version}")
    if len(msg.teams) != 2:
        raise PacketError(f"a packet holds exactly 2 teams, got {len(msg.teams)}")
    if layout.league == "SPL":
        a, b = msg.competition_phase or 0, msg.competition_type
    else:
        a, b = msg.competition_type, msg.stopped or 0
    try:
        out = [struct.pack(_HEADER_FMT, HEADER, msg.version, msg.packet_number, msg.players_per_team,
                           a, b, msg.game_phase, msg.state, msg.set_play, msg.first_half,
                           msg.kicking_team, msg.secs_remaining, msg.secondary_time)]
        for t in msg.teams:
            if len(t.players) > layout.max_players:
                raise PacketError(f"version {msg.version} holds at most {layout.max_players} players per team")
            values = {"team_number": t.team_number, "team_colour": t.team_colour or 0,
                      "field_player_colour": t.field_player_colour or 0,
                      "goalkeeper_colour": t.goalkeeper_colour or 0, "goalkeeper": t.goalkeeper or 0,
                      "score": t.score, "penalty_shot": t.penalty_shot,
                      "single_shots": t.single_shots, "message_budget": t.message_budget or 0}
            out.append(struct.pack(layout.team_fmt, *[values[f] for f in layout.team_fields]))
            players = list(t.players) + [PlayerInfo(0, 0)] * (layout.max_players - len(t.players))
            for p in players:
                pv = {"penalty": p.penalty, "secs_till_unpenalised": p.secs_till_unpenalised,
                      "warnings": p.warnings or 0, "cautions": p.cautions or 0}
                out.append(struct.pack(layout.robot_fmt, *[pv[f] for f in layout.robot_fields]))
    except struct.error as exc:
        raise PacketError(f"field out of range: {exc}") from None
    return b"".join(out)


def make_packet(version: int, team_numbers: tuple[int, int], state: int = 0, packet_number: int = 0,
                players_per_team: int = 5, secs_remaining: int = 600, message_budget: int = 1200,
                first_half: int = 1, kicking_team: int | None = None,
                penalties: dict[tuple[int, int], tuple[int, int]] | None = None,
                game_phase: int = 0, set_play: int = 0, stopped: bool = False) -> GameControlData:
    """A plausible packet for the GameController stand-in. `penalties` maps (team_number,
    player_number) -> (penalty, secs_till_unpenalised); `stopped` exists only in version 19."""
    layout = LAYOUTS.get(version)
    if layout is None:
        raise PacketError(f"unsupported version {version}")
    if stopped and layout.league != "HSL":
        raise PacketError(f"version {version} has no 'stopped' field (HSL 19 only)")
    penalties = penalties or {}
    teams = []
    for i, num in enumerate(team_numbers):
        players = []
        for p in range(1, layout.max_players + 1):
            pen, secs = penalties.get((num, p), (0, 0))
            hsl = layout.league == "HSL"
            players.append(PlayerInfo(pen, secs, 0 if hsl else None, 0 if hsl else None))
        v15 = version >= 15
        teams.append(TeamInfo(team_number=num, score=0, penalty_shot=0, single_shots=0,
                              message_budget=message_budget if version >= 14 else None,
                              players=players, team_colour=None if v15 else i,
                              field_player_colour=i if v15 else None,
                              goalkeeper_colour=(i + 2) if v15 else None,
                              goalkeeper=1 if v15 else None))
    return GameControlData(version, packet_number % 256, players_per_team,
                           0 if layout.league == "SPL" else None, 0,
                           int(stopped) if layout.league == "HSL" else None, game_phase, state, set_play, first_half,
                           team_numbers[0] if kicking_team is None else kicking_team,
                           secs_remaining, 0, teams)


@dataclass
class ReturnData:
    """RoboCupGameControlReturnData. SI units here; mm on the wire. `fallen`: True, False, or
    None = unknown (255 on the wire, the header's default). Version 3 carries only team and
    player (and the message ALIVE); pose, ball and fallen exist from version 4 on."""

    player_num: int
    team_num: int
    fallen: bool | None
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)  # x, y [m], theta [rad], field frame
    ball_age: float = -1.0  # [s], -1 = never seen
    ball: tuple[float, float] = (0.0, 0.0)  # ball relative to the robot [m]
    version: int = RETURN_VERSION


_RETURN_FMT = "<4sBBBB6f"  # v4, 32 bytes
RETURN_SIZE = struct.calcsize(_RETURN_FMT)
_RETURN3_FMT = "<4sBBBB"  # v3, 8 bytes: header, version, team, player, message
RETURN3_SIZE = struct.calcsize(_RETURN3_FMT)
RETURN_MSG_ALIVE = 0
RETURN_SIZES = {3: RETURN3_SIZE, 4: RETURN_SIZE}


def return_version_for(gc_version: int) -> int:
    """The return-data version a GameController sending `gc_version` understands."""
    if gc_version not in gcv.RETURN_VERSION_FOR:
        raise PacketError(f"unsupported GameController version {gc_version}")
    return gcv.RETURN_VERSION_FOR[gc_version]


def encode_return(r: ReturnData, version: int | None = None) -> bytes:
    """Encode return data in `version` (default: `r.version`); 3 -> 8 bytes, 4 -> 32 bytes."""
    version = r.version if version is None else version
    try:
        if version == 3:
            return struct.pack(_RETURN3_FMT, RETURN_HEADER, 3, r.team_num, r.player_num, RETURN_MSG_ALIVE)
        if version != 4:
            raise PacketError(f"unsupported return version {version} (supported: 3, 4)")
        vals = [r.pose[0] * 1000.0, r.pose[1] * 1000.0, r.pose[2], r.ball_age, r.ball[0] * 1000.0, r.ball[1] * 1000.0]
        if not all(math.isfinite(v) for v in vals):
            raise PacketError("return data: pose, ball age and ball must be finite")
        fallen = FALLEN_UNKNOWN if r.fallen is None else (1 if r.fallen else 0)
        return struct.pack(_RETURN_FMT, RETURN_HEADER, 4, r.player_num, r.team_num, fallen, *vals)
    except struct.error as exc:
        raise PacketError(f"return data field out of range: {exc}") from None


def decode_return(data: bytes) -> ReturnData:
    """Decode return data of version 3 or 4 (dispatching on the version byte; exact length)."""
    data = _checked_header(data, RETURN_HEADER, "return packet")
    ver = data[4]
    if ver not in RETURN_SIZES:
        raise PacketError(f"unsupported return version {ver} (supported: 3, 4)")
    if len(data) != RETURN_SIZES[ver]:
        raise PacketError(f"return packet v{ver} must be {RETURN_SIZES[ver]} bytes, got {len(data)}")
    if ver == 3:
        _, _, team, player, message = struct.unpack(_RETURN3_FMT, data)
        if message != RETURN_MSG_ALIVE:
            raise PacketError(f"return v3 message must be {RETURN_MSG_ALIVE} (ALIVE), got {message}")
        return ReturnData(player, team, None, version=3)
    _, _, player, team, fallen, x, y, th, age, bx, by = struct.unpack(_RETURN_FMT, data)
    if fallen not in (0, 1, FALLEN_UNKNOWN):
        raise PacketError(f"return v4 fallen must be 0, 1 or 255 (unknown), got {fallen}")
    return ReturnData(player, team, None if fallen == FALLEN_UNKNOWN else bool(fallen),
                      (x / 1000.0, y / 1000.0, th), age, (bx / 1000.0, by / 1000.0), version=4)


def return_for(gc_version: int, r: ReturnData) -> bytes:
    """Return data encoded in the version the GameController heard (`gc_version`) understands."""
    return encode_return(r, return_version_for(gc_version))
