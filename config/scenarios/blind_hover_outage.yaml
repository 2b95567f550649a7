# cf1 hovers at 1.5 m with the blind-hover watchdog (P4) in its command path; at 8 s the whole
# mocap system goes out for 5 s: the watchdog hovers blind for 2 s, crash-lands at 1 m/s² for the
# time the last measured height needs, switches the motors off, and hands back when mocap returns.
#   fma scenario run config/scenarios/blind_hover_outage.yaml [-o out/my_run]
description: mocap lost for 5 s during hover; blind hover, crash landing, motors off (P4 §4.3)
launch: ../launch/blind_hover.yaml
duration: 14.0                       # sim seconds
record:
  topics: [/cf1/truth/odom, /mocap/cf1/pose, /cf1/cmd, /cf1/failsafe/state, /fma/events]
events:
  - {at: 0.2, setpoint: {vehicle: cf1, position: [0.0, 0.0, 1.5], yaw: 0.0}}
  - {at: 8.0, fault: mocap-outage, duration: 5.0}
metrics:
  - {metric: hover_error, vehicle: cf1, from: 5.0, to: 8.0}
  - {metric: mocap_gaps, vehicle: cf1, min_gap: 0.05}
  - {metric: events, prefix: blind_hover}
