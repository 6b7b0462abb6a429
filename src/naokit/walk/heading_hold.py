"""Heading hold: a straight speed request walked on the engine's own heading (an engine option,
`balance.headingHold`, default off).

Why: the legs of a real (and a realistic simulated) NAO turn a little in every step, by an amount
that differs from robot to robot; a 30 s walk at 400 mm/s with a yaw rate bias of ~0.01-0.02 rad/s
ends ~2 m to the side of its straight line (in the walk_falls runs from (-5, 3) such walks reached
the far goal posts). The engine's odometry measures the heading (its rotation comes from the gyro,
`naokit.walk.odometry`), so the engine can hold it.

The law: while the request is straight (no turn asked, `vtheta` = 0, and some translation), the
walked turn rate is -`headingHoldGain` x (odometry heading - the heading when the straight request
began), within +-`headingHoldMaxRate`. A turn request, a stop or queued footsteps end the hold; the
next straight request holds the heading it starts with.

Why an option and off by default: the straight-walk evaluation (`naokit walk straight`,
`mean_abs_deviation_deg_per_mm`) measures the legs' calibration *by* the deviation of a straight
request, so it always walks without the hold (`naokit.walk.evaluation`), and the engine's
benchmarks and every other user of a straight request walk as before unless they ask for it.
What it cannot fix: the gyro's own yaw drift (it stays in the held heading) and the sideways
offset that the turning already walked before the hold corrected it.
"""

from __future__ import annotations

from dataclasses import dataclass

from naokit.walk.footsteps import SpeedRequest, wrap


@dataclass
class HeadingHold:
    gain: float = 1.5  # [1/s] heading error -> turn rate
    max_rate: float = 0.3  # [rad/s]
    ref: float | None = None  # the heading to hold [rad], None: no straight request

    @classmethod
    def from_params(cls, params) -> HeadingHold:
        b = params.balance
        return cls(gain=float(b.headingHoldGain), max_rate=float(b.headingHoldMaxRate))

    def cycle(self, engine) -> None:
        """The engine's hook, every cycle before the gait's tick: walk the held turn rate."""
        r = engine.request
        rate = self.rate(r, engine.odometry.torso.theta, bool(engine.gait.queue))
        if rate is not None:
            engine.gait.set_speed(r.vx, r.vy, rate)

    def rate(self, request: SpeedRequest | None, heading: float, queued: bool = False) -> float | None:
        """The turn rate to walk for `request` at the odometry `heading` [rad], or None (no hold:
        a turn request, a stop, no request or queued footsteps)."""
        straight = (request is not None and not queued and request.vtheta == 0.0
                    and (request.vx != 0.0 or request.vy != 0.0))
        if not straight:
            self.ref = None
            return None
        if self.ref is None:
            self.ref = heading
        return max(-self.max_rate, min(self.max_rate, -self.gain * wrap(heading - self.ref)))
