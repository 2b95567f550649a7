"""Colours of the scene (RGBA in [0, 1]): one place, so the layout legend stays true."""
from __future__ import annotations

RGBA = tuple[float, float, float, float]

BODY_BY_LEVEL: dict[int, RGBA] = {        # failsafe level (diagnostic_msgs): body colour
    0: (0.20, 0.45, 0.85, 1.0),           # normal flight: blue
    1: (1.00, 0.60, 0.05, 1.0),           # a failsafe is active (blind hover, ...): orange
    2: (0.90, 0.10, 0.10, 1.0),           # emergency (relaxed hover, motors off): red
}
PROPELLER_SPINNING: RGBA = (0.85, 0.85, 0.85, 0.55)
PROPELLER_STOPPED: RGBA = (0.35, 0.35, 0.35, 0.8)
PROPELLER_LOST: RGBA = (1.00, 0.05, 0.05, 0.95)
FRONT: RGBA = (0.95, 0.25, 0.25, 1.0)
ESTIMATE: RGBA = (0.10, 0.80, 0.30, 0.9)
COVARIANCE: RGBA = (0.10, 0.80, 0.30, 0.30)
UWB_ESTIMATE: RGBA = (0.80, 0.20, 0.80, 0.9)
UWB_COVARIANCE: RGBA = (0.80, 0.20, 0.80, 0.25)
MOCAP: RGBA = (0.00, 0.85, 0.95, 1.0)
TRAJECTORY: RGBA = (1.00, 0.85, 0.10, 1.0)
REFERENCE: RGBA = (1.00, 0.85, 0.10, 0.9)
CANDIDATE: RGBA = (0.60, 0.60, 0.60, 0.5)
BALL: RGBA = (1.00, 0.50, 0.00, 1.0)
BALL_PREDICTION: RGBA = (1.00, 0.50, 0.00, 0.6)
CATCH_NET: RGBA = (0.95, 0.95, 0.95, 0.35)
ANCHOR: RGBA = (0.95, 0.95, 0.95, 1.0)
RANGE: RGBA = (0.80, 0.20, 0.80, 0.8)
FLOOR: RGBA = (0.25, 0.25, 0.28, 1.0)
FLOOR_GRID: RGBA = (0.55, 0.55, 0.60, 0.6)
NET: RGBA = (0.30, 0.30, 0.35, 0.45)
TEXT: RGBA = (1.0, 1.0, 1.0, 1.0)


def body_colour(level: int) -> RGBA:
    """Body colour for a failsafe level (levels above 2 count as 2)."""
    return BODY_BY_LEVEL[min(max(int(level), 0), 2)]
