# One vehicle in the 10 x 10 x 10 m arena (P4 §1). x, y in [-5, 5] m, z in [0, 10] m.
arena:
  size: [10.0, 10.0, 10.0]
  physics_rate_hz: 800.0            # physics step = onboard firmware period
  gravity: 9.81
vehicles:
  - name: cf1
    model: hummingbird              # config/vehicles/hummingbird.yaml
    position: [0.0, 0.0, 0.0]
    yaw: 0.0
