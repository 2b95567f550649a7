# ROS parameters of the estimator and control nodes:
#   ros2 run fma_estimator mocap_estimator --ros-args --params-file config/params/control.yaml
#   ros2 run fma_planner controller / mission (same file).
# Every value below is the node's default; units SI unless the name says otherwise.
# The keys /**/<node> reach the node in every namespace: the fleet's /cf2/controller gets the
# same section as /controller. `vehicle` is not set here: it defaults to the node's namespace
# (cf2 for /cf2/controller, cf1 at /); set it under /<ns>/<node> or with -p where needed.

/**/mocap_estimator:
  ros__parameters:
    use_sim_time: true             # follow the arena's /clock
    # vehicle: cf1                 # filters /mocap/<vehicle>/pose -> /<vehicle>/estimate/odom
    position_noise: 1.0e-4         # m, std of one mocap position (P4 §2.3: ~0.1 mm)
    attitude_noise: 1.745e-3       # rad, std of one mocap attitude per axis (~0.1 deg)
    accel_psd: 2.0                 # m^2/s^3, white-acceleration process noise density
    angular_accel_psd: 50.0        # rad^2/s^3, white angular-acceleration density
    initial_velocity_std: 1.0      # m/s, velocity uncertainty when the filter (re)starts
    initial_rate_std: 2.0          # rad/s, body-rate uncertainty when the filter (re)starts
    reset_after: 0.5               # s, a gap between poses longer than this restarts the filter
    timeout: 0.05                  # s without a pose -> "mocap lost" on /diagnostics

/**/controller:
  ros__parameters:
    use_sim_time: true
    # vehicle: cf1                 # /<vehicle>/estimate/odom, setpoint, trajectory -> /<vehicle>/cmd
    rate_hz: 50.0                  # command rate (sim time)
    natural_frequency: 2.0         # rad/s, position loop omega_n (P4 §4.2; P3 uses 1.5)
    damping_ratio: 0.7             # position loop zeta (P4 §4.2, P3 §4)
    integral_gain: 1.0             # 1/s^3, integral on the z error (0 = off)
    max_integral_accel: 1.0        # m/s^2, clamp of the integral term
    integral_band: 0.1             # m, z error clipped to this before integrating
    max_tilt_deg: 35.0             # deg, max tilt of the desired thrust axis
    min_thrust: 2.0                # m/s^2, c_min (mass-normalised collective)
    max_thrust: 25.0               # m/s^2, c_max
    tilt_time_constant: 0.12       # s, reduced-attitude (tilt) loop
    yaw_time_constant: 0.4         # s, yaw loop
    max_rate: 10.0                 # rad/s, clip of every commanded body rate
    feedforward_rates: true        # body rates from the reference jerk (trajectories)
    max_speed: 1.0                 # m/s, speed limit of shaped setpoints
    max_accel: 2.0                 # m/s^2, acceleration limit of shaped setpoints
    max_yaw_rate: 1.5              # rad/s, yaw rate limit of shaped setpoints
    estimate_timeout: 0.1          # s without an estimate -> mocap_lost commands (level, c = g/tilt)
    auto_arm: true                 # the first setpoint/trajectory arms and takes off from where it is
    land_speed: 0.4                # m/s, descent speed of ~/land
    touchdown_height: 0.05         # m, below this and nearly still (< 0.1 m/s) -> motors off
    sleep_when_idle: 1.0           # s with motors off and nothing to fly -> asleep (no commands,
                                   # no /clock, ~0 CPU) until a setpoint, trajectory or ~/arm; 0 = never

/**/mission:
  ros__parameters:
    use_sim_time: true
    # vehicle: cf1
    controller_node: controller    # its ~/land service, in this node's namespace: /cf2/controller/land
    takeoff_height: 1.0            # m above the start position
    hover_time: 5.0                # s of hover after take-off
    # flattened x, y, z, yaw (m, m, m, rad) per waypoint; write floats (1.0, not 1)
    waypoints: [1.0, 0.0, 1.0, 0.0,
                1.0, 1.0, 1.0, 0.0,
                0.0, 1.0, 1.0, 0.0,
                0.0, 0.0, 1.0, 0.0]
    hold_time: 1.0                 # s at each waypoint once within tolerance
    tolerance: 0.1                 # m, distance that counts as reached
    land: true                     # land after the last waypoint (false: keep hovering there)
    start_delay: 1.0               # s of sim time after the first estimate before take-off
    waypoints_from_start: false    # true: waypoint x, y are offsets from the start x, y (fleets)
    phase_timeout: 60.0            # s a take-off, waypoint or landing may take, then mission/aborted
                                   # (also when the controller cuts the motors mid-flight); 0 = never
