# Ball catching (P1 §9): one vehicle with a net (config/vehicles/hummingbird.yaml, net:) and
# one ball, parked 1 m outside the +x wall until thrown (fma throw, /arena/throw).
arena:
  size: [10.0, 10.0, 10.0]
  physics_rate_hz: 800.0
  gravity: 9.81
vehicles:
  - name: cf1
    model: hummingbird
    position: [0.0, 0.0, 0.0]
    yaw: 0.0
balls:
  - name: ball1
    mass: 0.03                      # kg (P1 gives no ball; a light foam ball)
    radius: 0.035                   # m
    drag_coefficient: 1.1e-3        # kg/m: F = -c |v| v, c = rho C_d A / 2 (1.2 kg/m^3, C_d 0.47)
