# fleet4 with P4's vehicle (rate gains 100/s), for the failsafe fleet (config/launch/fleet_failsafe.yaml):
# cf1..cf4 on a 2 m grid, each in a 2 x 2 m cell of its own.
arena:
  size: [10.0, 10.0, 10.0]
vehicles:
  - {name: cf1, model: hummingbird_p4, position: [-1.0, 1.0, 0.0]}
  - {name: cf2, model: hummingbird_p4, position: [1.0, 1.0, 0.0]}
  - {name: cf3, model: hummingbird_p4, position: [-1.0, -1.0, 0.0]}
  - {name: cf4, model: hummingbird_p4, position: [1.0, -1.0, 0.0]}
