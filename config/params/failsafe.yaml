# ROS parameters of the relaxed-hover failsafe (P3):
#   ros2 run fma_failsafe relaxed_hover --ros-args --params-file config/params/failsafe.yaml
# Every value below is the node's default; units SI unless the name says otherwise.

/**/relaxed_hover:
  ros__parameters:
    use_sim_time: true
    # vehicle: cf1                     # guards /<vehicle>: /<v>/nominal/cmd -> /<v>/cmd
    world_file: config/worlds/single.yaml   # where the vehicle model comes from
    rate_hz: 50.0                      # relaxed-hover command rate (the radio's slot rate)
    natural_frequency: 1.5             # rad/s, position loop omega_n (P3 §5.3)
    damping_ratio: 0.7                 # position loop zeta (P3 §5.3)
    averaging: true                    # feed back position/velocity averaged over one rotation
    max_accel: 4.0                     # m/s^2, norm limit of the desired acceleration
    integral_gain: 1.0                 # 1/s^3 on every axis (P3 §5.4 suggests it), 0 = off
    integral_band: 0.3                 # m, error clip before integrating
    max_integral_accel: 2.0            # m/s^2 per axis
    load_threshold: 0.05               # N, motor load below which a flying propeller is lost
    persistence: 3                     # consecutive low-load samples (200 Hz) = 15 ms
    flying_fraction: 0.15              # total load / weight above which the vehicle flies
    entry: true                        # single loss: enter via the two-opposing hover, then least power
    precompute: true                   # solve every 1-3 propeller loss at start-up (background thread)
