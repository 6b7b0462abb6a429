"""What the behaviour reads (`WorldState`) and writes (`Requests`). The behaviour never touches
a simulator or robot: an adapter fills a `WorldState` from the robot port / perception each
frame and executes the `Requests` (motion, head, LEDs)."""

from __future__ import annotations

from dataclasses import dataclass, field

from naokit.robot.port import Buttons

RGB = tuple[float, float, float]
OFF: RGB = (0.0, 0.0, 0.0)
RED: RGB = (1.0, 0.0, 0.0)
GREEN: RGB = (0.0, 1.0, 0.0)
BLUE: RGB = (0.0, 0.0, 1.0)
YELLOW: RGB = (1.0, 1.0, 0.0)
CYAN: RGB = (0.0, 1.0, 1.0)
WHITE: RGB = (1.0, 1.0, 1.0)


def no_buttons() -> Buttons:
    return Buttons(False, False, False, False, False, False, False, False)


@dataclass
class WorldState:
    time: float  # [s]
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)  # own pose estimate, field frame
    ball: tuple[float, float] | None = None  # ball estimate, field frame (None = unknown)
    ball_age: float = float("inf")  # since last seen [s]
    obstacles: list[tuple[float, float]] = field(default_factory=list)
    buttons: Buttons = field(default_factory=no_buttons)
    angle_x: float = 0.0  # IMU roll [rad]
    angle_y: float = 0.0  # IMU pitch [rad]
    gyro_x: float | None = None  # IMU roll rate [rad/s] (None: the stop differentiates the angles)
    gyro_y: float | None = None  # IMU pitch rate [rad/s]
    fallen: bool = False


@dataclass
class MotionRequest:
    kind: str = "stand"  # stand | walk_to | walk | kick | stand_up | unstiff | back_off | freeze (hold still)
    target: tuple[float, float, float] | None = None  # walk_to: field pose
    speed: tuple[float, float, float] = (0.0, 0.0, 0.0)  # walk: robot-frame velocity
    kick: str | None = None


@dataclass
class Requests:
    motion: MotionRequest = field(default_factory=MotionRequest)
    head: str = "scan"  # scan | look_at_ball | fixed
    leds: dict[str, RGB] = field(default_factory=dict)  # "eyes", "left_eye", "right_eye", "chest", ...
