# The sample bag bags/hover_mocap_dropout: cf1 takes off to 1 m, hovers, and the motion capture
# loses it for 0.5 s at t = 5 s. Small on purpose (no /clock: `fma replay --clock` makes one).
#   fma scenario run config/scenarios/hover_dropout_sample.yaml -o bags/hover_mocap_dropout
description: take-off and hover at 1 m with a 0.5 s mocap dropout of cf1 at t = 5 s
launch: ../launch/hover.yaml
duration: 8.0
record:
  topics: [/cf1/truth/odom, /mocap/cf1/pose, /cf1/estimate/odom, /cf1/cmd, /cf1/setpoint,
           /fma/events]
events:
  - {at: 0.2, setpoint: {vehicle: cf1, position: [0.0, 0.0, 1.0], yaw: 0.0}}
  - {at: 5.0, fault: mocap-dropout, vehicle: cf1, duration: 0.5}
metrics:
  - {metric: hover_error, vehicle: cf1, from: 3.0, to: 5.0}
  - {metric: hover_error, vehicle: cf1, from: 5.0, to: 8.0}
  - {metric: mocap_gaps, vehicle: cf1, min_gap: 0.05}
  - {metric: estimate_error, vehicle: cf1, from: 5.0, to: 5.5}
