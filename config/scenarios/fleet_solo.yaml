# cf4's flight of config/scenarios/fleet_faults.yaml alone: the same launch file and setpoints,
# only cf4 gets its stack (the others stay parked), no faults. Its tracking RMS is the
# reference for cf4 in the fleet run (within +-20 % is the goal).
#   fma scenario run config/scenarios/fleet_solo.yaml
description: cf4 of fleet_faults alone (reference for its tracking RMS)
launch: ../launch/fleet_failsafe.yaml
vehicles: [cf4]
duration: 34.0
timeout: 900
record:
  topics: [/cf4/truth/odom, /cf4/controller/reference, /cf4/setpoint, /fma/events]
events:
  - {at: 0.5, setpoint: {vehicle: cf4, position: [1.0, -1.0, 2.8]}}
  - {at: 6.0, setpoint: {vehicle: cf4, position: [-1.0, 1.0, 2.8]}}
  - {at: 11.0, setpoint: {vehicle: cf4, position: [1.0, -1.0, 2.8]}}
  - {at: 16.0, setpoint: {vehicle: cf4, position: [-1.0, 1.0, 2.8]}}
  - {at: 21.0, setpoint: {vehicle: cf4, position: [1.0, -1.0, 2.8]}}
  - {at: 26.0, setpoint: {vehicle: cf4, position: [-1.0, 1.0, 2.8]}}
  - {at: 31.0, setpoint: {vehicle: cf4, position: [1.0, -1.0, 2.8]}}
metrics:
  - {metric: tracking_error, vehicle: cf4, from: 6.0, to: 34.0}
  - {metric: fleet, from: 1.0}
