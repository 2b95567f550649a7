# Four vehicles (config/launch/fleet_failsafe.yaml: relaxed hover + blind-hover watchdog each) fly
# crossing diagonals at 1.0, 1.6, 2.2 and 2.8 m: all four pass over the arena centre together,
# 0.6 m apart in height. Back at their own corners, three of them meet a fault, one each:
#   cf1 (1.0 m) loses mocap at 15.5 s   -> blind hover 2 s, crash landing, motors off (P4)
#   cf2 (1.6 m) loses propeller 4 at 17 s -> relaxed hover where it was (P3)
#   cf3 (2.2 m) loses its command radio at 18.5 s -> blind hover 2 s, crash landing (P4)
#   cf4 (2.8 m) flies its diagonal on, untouched (over cf1's corner and the centre).
# The same flight of cf4 alone: config/scenarios/fleet_solo.yaml (its tracking RMS is the reference).
#   fma scenario run config/scenarios/fleet_faults.yaml [-o out/my_run]
description: four vehicles cross at four heights; mocap loss, propeller loss, command-radio loss, one untouched
launch: ../launch/fleet_failsafe.yaml
duration: 34.0
timeout: 1500                        # wall s: 19 processes on 2 cores run slower than real time
record:
  topics: [/cf1/truth/odom, /cf2/truth/odom, /cf3/truth/odom, /cf4/truth/odom,
           /cf1/controller/reference, /cf2/controller/reference, /cf3/controller/reference,
           /cf4/controller/reference, /cf1/setpoint, /cf2/setpoint, /cf3/setpoint, /cf4/setpoint,
           /cf1/failsafe/state, /cf2/failsafe/state, /cf3/failsafe/state, /cf4/failsafe/state,
           /fma/events]
events:
  # take off to the own corner, each at its own height
  - {at: 0.5, setpoint: {vehicle: cf1, position: [-1.0, 1.0, 1.0]}}
  - {at: 0.5, setpoint: {vehicle: cf2, position: [1.0, 1.0, 1.6]}}
  - {at: 0.5, setpoint: {vehicle: cf3, position: [-1.0, -1.0, 2.2]}}
  - {at: 0.5, setpoint: {vehicle: cf4, position: [1.0, -1.0, 2.8]}}
  # cross to the opposite corner ...
  - {at: 6.0, setpoint: {vehicle: cf1, position: [1.0, -1.0, 1.0]}}
  - {at: 6.0, setpoint: {vehicle: cf2, position: [-1.0, -1.0, 1.6]}}
  - {at: 6.0, setpoint: {vehicle: cf3, position: [1.0, 1.0, 2.2]}}
  - {at: 6.0, setpoint: {vehicle: cf4, position: [-1.0, 1.0, 2.8]}}
  # ... and back
  - {at: 11.0, setpoint: {vehicle: cf1, position: [-1.0, 1.0, 1.0]}}
  - {at: 11.0, setpoint: {vehicle: cf2, position: [1.0, 1.0, 1.6]}}
  - {at: 11.0, setpoint: {vehicle: cf3, position: [-1.0, -1.0, 2.2]}}
  - {at: 11.0, setpoint: {vehicle: cf4, position: [1.0, -1.0, 2.8]}}
  # the faults, one vehicle each
  - {at: 15.5, fault: mocap-outage, vehicle: cf1}
  - {at: 17.0, fault: propeller-failure, vehicle: cf2, props: [4]}
  - {at: 18.5, fault: radio-dropout, vehicle: cf3, channel: command}
  # cf4 flies on
  - {at: 16.0, setpoint: {vehicle: cf4, position: [-1.0, 1.0, 2.8]}}
  - {at: 21.0, setpoint: {vehicle: cf4, position: [1.0, -1.0, 2.8]}}
  - {at: 26.0, setpoint: {vehicle: cf4, position: [-1.0, 1.0, 2.8]}}
  - {at: 31.0, setpoint: {vehicle: cf4, position: [1.0, -1.0, 2.8]}}
metrics:
  - {metric: fleet, from: 1.0}
  - {metric: min_separation, from: 1.0, threshold: 0.5}   # the crossing itself: 0.6 m
  - {metric: failsafe_outcome, vehicle: cf1, fault_at: 15.5, kind: blind_hover}
  - {metric: failsafe_outcome, vehicle: cf2, fault_at: 17.0, kind: relaxed_hover}
  - {metric: failsafe_outcome, vehicle: cf3, fault_at: 18.5, kind: blind_hover}
  - {metric: tracking_error, vehicle: cf4, from: 6.0, to: 34.0}
  - {metric: events, prefix: blind_hover}
  - {metric: events, prefix: relaxed_hover}
  - {metric: events, prefix: arena/collision}
