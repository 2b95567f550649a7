# The ball-catching arena (P1 §9): give this file after sim.yaml (later files win).
#   fma launch with params: [../params/sim.yaml, ../params/catch_sim.yaml, ...]
arena:
  ros__parameters:
    world_file: config/worlds/catch.yaml   # cf1 with its net + ball1 (parked until thrown)
    # thrower (set by `fma throw`; ~/throw = std_srvs/Trigger):
    throw_mode: random             # 'random' = default throw distribution, 'explicit' = below
    throw_seed: -1                 # -1 = next seed of the arena's sequence
    throw_position: [4.0, 0.0, 1.2]   # m, explicit throw
    throw_velocity: [-4.0, 0.0, 4.0]  # m/s, explicit throw
    throw_launch_distance: [3.0, 4.0] # m, random throw: horizontal distance from the vehicle
    throw_launch_height: [1.0, 1.6]   # m, random throw: launch height
    throw_target_radius: 0.7          # m, random throw: aim spread about the hovering net

mocap:
  ros__parameters:
    vehicles: [cf1]
    points: [ball1]                # /mocap/ball1/point at 200 Hz while the ball is in play
