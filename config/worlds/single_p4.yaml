# One P4 vehicle (onboard rate gains 100/s, config/vehicles/hummingbird_p4.yaml) in the
# 10 x 10 x 10 m arena: the world of the blind-hover experiments (P4 §5).
arena:
  size: [10.0, 10.0, 10.0]
  physics_rate_hz: 800.0
  gravity: 9.81
vehicles:
  - name: cf1
    model: hummingbird_p4
    position: [0.0, 0.0, 0.0]
    yaw: 0.0
