# cf1 takes off to 1 m and hovers; the motion capture loses cf1 for 0.5 s (occlusion), later
# the whole mocap system stops for 0.3 s, and the command radio drops packets for 1 s.
#   fma scenario run config/scenarios/hover_mocap_dropout.yaml [-o out/my_run]
description: hover at 1 m through a 0.5 s mocap dropout, a 0.3 s mocap outage and 30 % radio loss
launch: ../launch/hover.yaml
duration: 14.0                       # sim seconds
record:
  topics: [/clock, /cf1/truth/odom, /mocap/cf1/pose, /cf1/estimate/odom, /cf1/cmd, /cf1/radio/cmd,
           /cf1/setpoint, /cf1/controller/reference, /fma/events]
events:
  - {at: 0.2, setpoint: {vehicle: cf1, position: [0.0, 0.0, 1.0], yaw: 0.0}}
  - {at: 6.0, fault: mocap-dropout, vehicle: cf1, duration: 0.5}
  - {at: 9.0, fault: mocap-outage, duration: 0.3}
  - {at: 11.0, fault: radio-loss, probability: 0.3, channel: command, duration: 1.0}
metrics:
  - {metric: hover_error, vehicle: cf1, from: 4.0, to: 6.0}      # before the faults
  - {metric: hover_error, vehicle: cf1, from: 6.0, to: 8.0}      # through the dropout
  - {metric: hover_error, vehicle: cf1, from: 9.0, to: 14.0}     # outage and radio loss
  - {metric: mocap_gaps, vehicle: cf1, min_gap: 0.05}
  - {metric: estimate_error, vehicle: cf1, from: 6.0, to: 7.0}
  - {metric: events, prefix: ''}
