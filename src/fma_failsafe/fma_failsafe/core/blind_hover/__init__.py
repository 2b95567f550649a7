"""Blind-hover failsafe of P4 (thesis Part B, paper P4 §4-§5): survive mocap and radio loss.

* :mod:`.params`: every number of the failsafe, with P4's values as defaults.
* :mod:`.lateral_estimator`: onboard rate/angle/velocity estimate, eqs. (4.17)-(4.22).
* :mod:`.emergency_controller`: level-hover law (4.24) with the 60 deg limit, thrust (4.30).
* :mod:`.switching`: the switching logic of §4.3 (Fig. 4.4) as an explicit state machine.
* :mod:`.calibration`: static calibration of §5.2 (gyro bias, frame misalignment, eq. (4.31)).
* :mod:`.watchdog`: the onboard command path that ties them together at 800 Hz.

Pure Python (no ROS); the node ``fma_failsafe blind_hover_watchdog`` is a thin adapter.
"""
