"""The behaviour configuration (the report's `behavior.cfg`): one TOML file with a table per
part. Every key has a documented default; a missing file section keeps the defaults, unknown
keys or non-finite values raise `InputError` naming the file and key.

`naokit behavior config --write behavior.toml` writes the defaults to start from.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from naokit.errors import InputError
from naokit.fileio import atomic_write_toml, read_toml
from naokit.net.budget import rules as budget_rules
from naokit.validate import table_values


@dataclass
class ApproachConfig:
    """Ball-approach weight (report 7.2). Each component is normalised to seconds of walking
    (distance by `v_forward`, rotations by `v_turn`) and then multiplied by its weight."""

    w_distance: float = 1.0  # component 1: distance to the kick pose
    w_rotation_to_pose: float = 1.0  # component 2: turn to face the kick pose
    w_rotation_at_pose: float = 0.63  # component 3: turn at the pose into kick direction
    w_obstacles: float = 1.0  # component 4: obstacles in the corridor
    v_forward: float = 0.32  # normalisation speed [m/s] (walking engine maxSpeedX)
    v_turn: float = 1.2  # normalisation turn rate [rad/s] (walking engine maxSpeedTheta)
    corridor_half_width: float = 0.45  # obstacles closer than this to the path count [m]
    obstacle_cost: float = 0.31  # cost of an obstacle right on the path [s]
    ball_as_obstacle: bool = True  # the ball itself must be walked around
    ball_clearance: float = 0.2  # corridor half-width used for the ball [m]
    kick_distance: float = 0.17  # ball centre ahead of the robot centre at a forward kick [m]
    foot_offset: float = 0.05  # lateral offset ball - robot centre for a forward kick [m]
    side_kick_distance: float = 0.15  # lateral distance robot - ball for a sideways kick [m]
    side_kick_penalty: float = 1.0  # extra cost of the weaker sideways kick [s]
    omni_radius: float = 0.35  # within this distance the robot turns while walking [m]
    goal_x: float = 4.5  # opponent goal centre x [m] (field frame, SPL field)
    goal_y: float = 0.0


@dataclass
class TeamConfig:
    handover_time: float = 1.0  # no two robots chase the ball longer than this [s]
    mate_timeout: float = 4.0  # a mate not heard for this long is ignored [s]
    keepalive_interval: float = 2.0  # longest silence of a robot [s] (if the budget allows)
    min_interval: float = 0.25  # shortest time between two own messages [s]
    weight_change: float = 0.5  # send when the own weight changed by this much [s]
    claim_retry: float = 0.3  # resend a new chasing claim this often until acknowledged [s]
    switch_margin: float = 0.5  # a mate must beat the current chaser by this much [s]
    message_rules: str = "hsl2026"  # team-message rules: "hsl2026" or "spl2025" (naokit.net.budget)
    payload_limit: int = 512  # bytes (default: the rules' limit - 512 under hsl2026, 128 under spl2025)
    game_budget: int = 12000  # messages per team per game when no GameController announces it
    # (default: the rules' budget - 12000 under hsl2026, 1200 under spl2025)
    budget_reserve: float = 0.1  # fraction of the budget kept for role-change claims


STOP_MODES = ("halt", "stand", "step_in_place", "slow")


@dataclass
class GuardConfig:
    """Instability stop (report 7.1): by default on the capture-point error estimated from the
    IMU (`mode = "capture"`), or the report's thresholds on the ring-buffer mean of |angleX|,
    |angleY| (`mode = "angle"`). Defaults are for naokit's simulated NAO with its walking engine
    (angle thresholds from probe runs with seeds 2 and 3, capture thresholds from undisturbed and
    pushed walks under `--realism realistic` with robot seeds 301-312; the benchmark evaluates
    seeds 1000+); a real robot needs its own."""

    buffer_length: int = 10  # samples (at the simulator's 100 Hz: 0.1 s)
    threshold_x: float = 0.06  # [rad] mean |angleX| (roll); undisturbed sim walk peaks at 0.043
    threshold_y: float = 0.07  # [rad] mean |angleY| (pitch); undisturbed sim walk peaks at 0.056
    release_factor: float = 0.8  # resume when both means are below factor x threshold
    use_abs: bool = True  # mean of |angle| (True) or |mean of angle| (False)
    stop_mode: str = "halt"  # "halt" (the engine stops at once, no deceleration ramp: the
    # default, it halved push falls), "stand" (walk request 0: the engine decelerates, closes the
    # feet and stands) or "step_in_place" (the engine keeps stepping on the spot, so its push
    # recovery can still place the feet; requested as a negligible 1e-6 m/s forward speed) or
    # "slow" (the walked speed drops at once to `slow_speed` and the walk goes on stepping)
    slow_speed: float = 0.1  # [m/s] stop_mode "slow": walking speed while stopped
    halt_pauses_impulse: bool = True  # stop_mode "halt": the walking engine's impulse push recovery
    # is paused until the walk resumes (the halt's own deceleration looks like a frontal push to it,
    # and its backward capture steps tipped the stopping robot backwards: of the 20 N tuning pushes
    # from the side or behind, 3 of 30 fell with the halt alone, 0 with the pause; False = the previous halt)
    pause_max_speed: float = 0.31  # [m/s] the pause only when the walked speed at the stop is at most
    # this (10: always, the previous default): above it the impulse recovery was off
    # (balance.impulseMaxSpeed) and is left to act once the halt has slowed the walk (tuning 20 N at
    # 350 mm/s: 19 -> 11 falls, 19 -> 13 with the pause; at 300 mm/s 20 N 5 -> 1 with the pause, 5 -> 5 without)
    halt_steps_in_place: bool = False  # after the halt the engine keeps stepping on the spot (its push
    # recoveries can still place the feet) instead of standing (tuning 25 N at 300 mm/s: 14 -> 14
    # falls, 14 -> 10 standing: sideways-pushed robots stepping on the spot fell backwards)
    mode: str = "capture"  # "capture" (capture-point error from tilt deviation and tilt rate,
    # acts within ~0.1 s of a push) or "angle" (the report's ring-buffer means of |angle| above)
    com_height: float = 0.26  # [m] pendulum height of the capture-point estimate
    capture_threshold_lat: float = 0.035  # [m] sideways capture-point error that stops the walk
    # (undisturbed realistic walks on seeds 301-312 peak at 0.025, at the start of the walk)
    capture_threshold_fwd: float = 0.07  # [m] falling forwards (undisturbed realistic walks peak
    # at 0.030-0.054 with the 0.05 s rate filter: the walk's own pitch rocking under backlash and
    # turf; 0.04, tuned on ideal walks, stopped 13 times in 5 undisturbed realistic walks)
    capture_threshold_back: float = 0.07  # [m] falling backwards (see `back_above_speed`; 1.0 = never,
    # the previous default). At 300 mm/s a halt on top of the impulse recovery felled 3 of 10 frontal
    # 20 N tuning pushes (seeds 2000-2039) that the engine alone survives
    back_above_speed: float = 0.31  # [m/s] falling backwards stops the walk only while the walked
    # forward speed is above this: at and below it a frontal push is the walking engine's impulse
    # recovery's (balance.impulseMaxSpeed 0.31), above it that recovery is off (tuning 20 N at
    # 350 mm/s, seeds 2000-2039: 19 -> 15 falls with the halt alone, 19 -> 13 with this stop)
    tilt_mean_time: float = 2.0  # [s] running mean of the tilt (the walk's own lean drops out)
    rate_filter_time: float = 0.05  # [s] low-pass of the tilt rate (0.02 lets heel-strike spikes
    # of the gyro through: undisturbed peaks 0.039-0.065 instead of 0.030-0.054; a push is seen
    # about 0.01 s later)
    hold_s: float = 1.0  # [s] stay stopped at least this long after the error fell below release
    pause_step_adjustment: bool = True  # stop_mode "halt": the walking engine's IMU step adjustment
    # (balance.stepAdjustment) is off while stopped, so the halt closes the feet and stands; with it
    # on, it kept moving the closing steps, the halted robot stepped on the spot for seconds, rocking
    # in pitch, and fell (tuning 20 N at 300 mm/s, seeds 2000-2119: 13 -> 4 falls with it on, 13 -> 0
    # paused). False = the previous stop


@dataclass
class GameConfig:
    silent_gc_timeout: float = 3.0  # no GameController packet for this long -> buttons [s]
    head_buttons_hold: float = 1.0  # all three head buttons this long -> unstiff [s]
    selection_wait: float = 1.0  # "press and wait briefly": end of a chest-press count [s]
    penalty_window: float = 3.0  # after both foot bumpers, chest within this -> penalty [s]
    bumper_backoff_hits: int = 3  # bumper hits within the window -> back off
    bumper_backoff_window: float = 5.0  # [s]


@dataclass
class BehaviorConfig:
    approach: ApproachConfig = field(default_factory=ApproachConfig)
    team: TeamConfig = field(default_factory=TeamConfig)
    guard: GuardConfig = field(default_factory=GuardConfig)
    game: GameConfig = field(default_factory=GameConfig)


def load_config(path: str | Path | None) -> BehaviorConfig:
    """Read a behaviour config TOML (None -> defaults)."""
    cfg = BehaviorConfig()
    if path is None:
        return cfg
    data = read_toml(path)
    for section, values in data.items():
        if not hasattr(cfg, section) or not isinstance(values, dict):
            raise InputError(f"{path}: unknown section [{section}] (expected approach, team, guard, game)")
        sub = getattr(cfg, section)
        checked = table_values(sub, values, name=lambda k, s=section: f"{path}: [{s}] {k}",
                               unknown=lambda k, s=section: f"{path}: [{s}] unknown key {k!r}", nonneg_ints=True)
        for key, val in checked.items():
            setattr(sub, key, val)
    if cfg.guard.stop_mode not in STOP_MODES:
        raise InputError(f"{path}: [guard] stop_mode must be one of {', '.join(STOP_MODES)}")
    if cfg.guard.mode not in ("capture", "angle"):
        raise InputError(f"{path}: [guard] mode must be \"capture\" or \"angle\"")
    team_keys = data.get("team", {})
    if not isinstance(team_keys, dict):
        team_keys = {}
    try:
        preset = budget_rules(cfg.team.message_rules)
    except InputError as exc:
        raise InputError(f"{path}: [team] {exc}") from None
    if "payload_limit" not in team_keys:
        cfg.team.payload_limit = preset.payload_limit
    if "game_budget" not in team_keys:
        cfg.team.game_budget = preset.messages_per_game
    if cfg.team.payload_limit > preset.payload_limit:
        raise InputError(f"{path}: [team] payload_limit {cfg.team.payload_limit} exceeds the "
                         f"{preset.name} limit of {preset.payload_limit} bytes")
    if cfg.team.payload_limit < 22:
        raise InputError(f"{path}: [team] payload_limit must be at least 22 bytes (one naokit team message)")
    return cfg


def write_config(path: str | Path, cfg: BehaviorConfig | None = None) -> Path:
    return atomic_write_toml(path, dataclasses.asdict(cfg or BehaviorConfig()))
