"""The constants of every RoboCupGameControlData version naokit speaks (12-19), per version, as
the real C headers define them. Names are the header's macro names without their prefix, in
lower case (`STATE_SETUP` -> "setup", `PENALTY_SPL_ILLEGAL_MOTION_IN_INITIAL` ->
"illegal_motion_in_initial", `GAME_PHASE_PENALTY_SHOOT_OUT` -> "penalty_shoot_out").

Sources (facts read from the published headers, no code taken over):

| version | header (repository @ commit)                                                       | league / year |
| ------- | ---------------------------------------------------------------------------------- | ------------- |
| 12      | RoboCup-SPL/GameController include/RoboCupGameControlData.h @ 13a4731              | SPL 2019      |
| 13      | RoboCup-SPL/GameController include/RoboCupGameControlData.h @ 347cd77              | SPL 2020/21   |
| 14      | RoboCup-SPL/GameController include/RoboCupGameControlData.h @ b43e7c6              | SPL 2022      |
| 15      | RoboCup-SPL/GameController3 game_controller_msgs/headers/... @ c04a8b5 (2023)      | SPL 2023      |
| 16      | RoboCup-SPL/GameController3 ... @ 0ae26dd (adds PENALTY 11 ILLEGAL_MOTION_IN_INITIAL) | SPL 2024 (early) |
| 17      | RoboCup-SPL/GameController3 ... @ b22a0e0 (adds STATE_SETUP = 5)                    | SPL 2024 (May) |
| 18      | RoboCup-SPL/GameController3 ... @ 0faa260 / 92718d4 (SETUP -> STANDBY, penalty 11 -> ILLEGAL_MOTION_IN_STANDBY, KICKING_TEAM_NONE) | SPL 2024-2025 |
| 19      | RoboCup-HumanoidSoccerLeague/GameController ... @ cb2593e (2026-03)                 | HSL 2026      |

Where one version number covers two header revisions with different names for the same code
(competition type 1 of v15: DYNAMIC_BALL_HANDLING in 2023, SHARED_AUTONOMY in the 2024
pre-release; of v18: SHARED_AUTONOMY in 2024, MOST_PASSES in 2025), naokit names the code after
the revision that was used at competitions with that version and lists the other in
`COMPETITION_TYPE_ALIASES`.

Byte layout facts (all little-endian, the structs have no padding):
- header (18 bytes): "RGme", version, packetNumber, playersPerTeam, then SPL 12-18:
  competitionPhase, competitionType; HSL 19: competitionType, stopped; then gamePhase, state,
  setPlay, firstHalf, kickingTeam (u8), secsRemaining, secondaryTime (i16);
- TeamInfo 12/13: teamNumber, teamColour, score, penaltyShot (u8), singleShots (u16), 6 players;
  14: + messageBudget (u16), 7 players; 15-19: teamNumber, fieldPlayerColour, goalkeeperColour,
  goalkeeper, score, penaltyShot (u8), singleShots, messageBudget (u16), 20 players;
- RobotInfo 12-18: penalty, secsTillUnpenalised (u8); 19: + warnings, cautions (u8);
- return data: v3 (GameControllers 12, 13): "RGrt", version 3, team, player, message (u8,
  always GAMECONTROLLER_RETURN_MSG_ALIVE = 0), 8 bytes - team BEFORE player; v4 (14-19):
  "RGrt", version 4, playerNum, teamNum, fallen (u8; header default 255), pose[3], ballAge,
  ball[2] (float32), 32 bytes - player before team.
"""

from __future__ import annotations

TEAM_COLOURS = {0: "blue", 1: "red", 2: "yellow", 3: "black", 4: "white", 5: "green",
                6: "orange", 7: "purple", 8: "brown", 9: "gray"}
KICKING_TEAM_NONE = 255  # v18 and v19 headers

_STATES_5 = {0: "initial", 1: "ready", 2: "set", 3: "playing", 4: "finished"}
_PHASES_SPL = {0: "normal", 1: "penaltyshoot", 2: "overtime", 3: "timeout"}
_PHASES_HSL = {0: "normal", 1: "penalty_shoot_out", 2: "extra_time", 3: "timeout"}
_COMP_PHASES_SPL = {0: "roundrobin", 1: "playoff"}
_SET_PLAYS_2019 = {0: "none", 1: "goal_free_kick", 2: "pushing_free_kick", 3: "corner_kick", 4: "kick_in"}
_SET_PLAYS_2020 = {0: "none", 1: "goal_kick", 2: "pushing_free_kick", 3: "corner_kick", 4: "kick_in",
                   5: "penalty_kick"}
_SET_PLAYS_HSL = {0: "none", 1: "direct_free_kick", 2: "indirect_free_kick", 3: "penalty_kick",
                  4: "throw_in", 5: "goal_kick", 6: "corner_kick"}

_PEN_12 = {0: "none", 1: "illegal_ball_contact", 2: "player_pushing", 3: "illegal_motion_in_set",
           4: "inactive_player", 5: "illegal_defender", 6: "leaving_the_field", 7: "kick_off_goal",
           8: "request_for_pickup", 9: "local_game_stuck", 10: "illegal_positioning",
           14: "substitute", 15: "manual"}
_PEN_13 = {0: "none", 1: "illegal_ball_contact", 2: "player_pushing", 3: "illegal_motion_in_set",
           4: "inactive_player", 5: "illegal_position", 6: "leaving_the_field",
           7: "request_for_pickup", 8: "local_game_stuck", 9: "illegal_position_in_set",
           14: "substitute", 15: "manual"}
_PEN_15 = {**_PEN_13, 10: "player_stance"}
_PEN_16 = {**_PEN_15, 11: "illegal_motion_in_initial"}
_PEN_18 = {**_PEN_15, 11: "illegal_motion_in_standby"}
_PEN_19 = {0: "none", 1: "illegal_positioning", 2: "motion_in_set", 3: "local_game_stuck",
           4: "incapable_robot", 5: "pick_up", 6: "ball_holding", 7: "leaving_the_field",
           8: "playing_with_arms_hands", 9: "pushing", 10: "sent_off", 11: "substitute"}

# version -> names of every enumerated field
NAMES: dict[int, dict[str, dict[int, str]]] = {
    12: {"state": _STATES_5, "game_phase": _PHASES_SPL, "set_play": _SET_PLAYS_2019,
         "penalty": _PEN_12, "competition_phase": _COMP_PHASES_SPL,
         "competition_type": {0: "normal", 1: "mixedteam"}},
    13: {"state": _STATES_5, "game_phase": _PHASES_SPL, "set_play": _SET_PLAYS_2020,
         "penalty": _PEN_13, "competition_phase": _COMP_PHASES_SPL,
         "competition_type": {0: "normal", 1: "1vs1_challenge", 2: "passing_challenge"}},
    14: {"state": _STATES_5, "game_phase": _PHASES_SPL, "set_play": _SET_PLAYS_2020,
         "penalty": _PEN_13, "competition_phase": _COMP_PHASES_SPL,
         "competition_type": {0: "normal", 1: "challenge_shield", 2: "7v7", 3: "dynamic_ball_handling"}},
    15: {"state": _STATES_5, "game_phase": _PHASES_SPL, "set_play": _SET_PLAYS_2020,
         "penalty": _PEN_15, "competition_phase": _COMP_PHASES_SPL,
         "competition_type": {0: "normal", 1: "dynamic_ball_handling"}},
    16: {"state": _STATES_5, "game_phase": _PHASES_SPL, "set_play": _SET_PLAYS_2020,
         "penalty": _PEN_16, "competition_phase": _COMP_PHASES_SPL,
         "competition_type": {0: "normal", 1: "shared_autonomy"}},
    17: {"state": {**_STATES_5, 5: "setup"}, "game_phase": _PHASES_SPL, "set_play": _SET_PLAYS_2020,
         "penalty": _PEN_16, "competition_phase": _COMP_PHASES_SPL,
         "competition_type": {0: "normal", 1: "shared_autonomy"}},
    18: {"state": {**_STATES_5, 5: "standby"}, "game_phase": _PHASES_SPL, "set_play": _SET_PLAYS_2020,
         "penalty": _PEN_18, "competition_phase": _COMP_PHASES_SPL,
         "competition_type": {0: "normal", 1: "most_passes"}},
    19: {"state": _STATES_5, "game_phase": _PHASES_HSL, "set_play": _SET_PLAYS_HSL,
         "penalty": _PEN_19, "competition_type": {0: "small", 1: "middle", 2: "large"}},
}
COMPETITION_TYPE_ALIASES = {(15, 1): "shared_autonomy", (18, 1): "shared_autonomy"}

# the return-data version a GameController of each version understands
RETURN_VERSION_FOR = {12: 3, 13: 3, 14: 4, 15: 4, 16: 4, 17: 4, 18: 4, 19: 4}


def version_for_league(league: str) -> int:
    """The RoboCupGameControlData version the league's current GameController sends: 18 for the
    SPL (its 2025 GameController3; a name starting with "spl": "spl2025", the spl2025 field), 19
    for the 2026 Humanoid Soccer League ("hsl2026", "hsl2026-small" and anything else - the
    league NAO teams play in since 2026)."""
    return 18 if str(league).strip().lower().startswith("spl") else 19


def name(version: int, kind: str, code: int | None) -> str | None:
    """The header's name of `code` for field `kind` in `version`; "unknown(N)" for a code the
    header does not define; None for a field the version does not have."""
    if code is None:
        return None
    table = NAMES[version].get(kind)
    if table is None:
        return None
    return table.get(code, f"unknown({code})")


def states(version: int) -> tuple[str, ...]:
    """Every state name a GameController of `version` can send."""
    return tuple(NAMES[version]["state"].values())
