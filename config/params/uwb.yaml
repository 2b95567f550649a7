# ROS parameters of the UWB radios (fma_sim uwb) and the P6 UWB + IMU estimator
# (fma_estimator uwb_ekf), and the controller's switch to fly on it. Used after sim.yaml and
# control.yaml by config/launch/uwb_hover.yaml. SI units unless the name says otherwise.

uwb:
  ros__parameters:
    use_sim_time: true
    vehicles: [cf1]                       # one tag per vehicle: /<v>/truth/odom -> /<v>/uwb/range
    anchors_file: config/uwb/p6_default.yaml   # P6 §5: 5 anchors (3 floor, 2 at 1.7 m)
    rate_hz: 200.0                        # exchanges per second, round robin (P6: 200 Hz)
    reply_delay: 1.0e-3                   # s, anchor reply / repeat delay delta (P6: 1 ms)
    timing_noise_ns: 0.17                 # std of n2 - n1 (P6 §5) -> 25 mm range noise
    clock_rate_std_ppm: 10.0              # initial rate error of each clock
    clock_drift_ppm_per_sqrt_s: 0.05      # random walk of the clock rate errors
    delay_filter_gain: 0.05               # low-pass gain of the reply-delay estimate (6.19)
    nlos_probability: 0.0                 # outliers per exchange (fault; settable while running)
    nlos_bias_mean: 0.5                   # m, mean extra path of an outlier
    dropout_probability: 0.0              # lost exchanges (fault)
    anchor_dropout: ['']                  # per anchor, ['<id>:<probability>', ...] (fault)
    outage: false                         # no ranges at all (fault)
    seed: 7

uwb_ekf:
  ros__parameters:
    use_sim_time: true
    vehicle: cf1
    anchors_file: ''                      # '' = anchors from /uwb/anchors (latched)
    # vehicle constants: the simulated Hummingbird (config/vehicles/hummingbird.yaml). The
    # MuJoCo arena models no translational air drag, so the drag coefficients of P6
    # (6.22)-(6.23), kappa_perp -1.1e-4 and kappa_par -2.3e-4, would be a model error here:
    # they are 0, which switches the drag accelerometer update (6.18) off.
    mass: 0.5                             # kg (P6 vehicle: 0.56)
    thrust_coefficient: 6.41e-6           # N s^2/rad^2 (6.4)
    kappa_perp: 0.0
    kappa_par: 0.0
    gravity: 9.81
    # noise (P6 §6.1)
    gyro_var: [0.01, 0.01, 0.25]          # rad^2/s^2 (6.24)
    accel_var: [9.0, 9.0, 81.0]           # m^2/s^4 (6.25)
    accel_process_var: 9.0                # m^2/s^4
    range_variance: 0.0625                # m^2 ((0.25 m)^2, P6's inflated value); <= 0: each message's
    gate_threshold: 3.0                   # P6 §4.3
    gate_squared: true                    # reject y^2/S > 3 (literal P6; false: |y|/sqrt(S) > 3)
    reset_mode: first_order               # P5 Theorem 1; 'none' = P6 as published
    exact_error_kinematics: true          # d delta+/d delta = I - S(omega dt)/2 (false: P6's I)
    use_accelerometer: true
    max_imu_gap: 0.02                     # s, longer gaps are reported and bridged
    rotor_timeout: 0.1                    # s
    max_range_age: 0.1                    # s
    initial_position: [0.0, 0.0, 0.0]     # m, the spawn point of config/worlds/single.yaml
    initial_yaw_deg: 0.0
    yaw_warn_std_deg: 10.0                # diagnostic: yaw weakly observable above this
    publish_every: 4                      # /<v>/uwb/odom at 800 / 4 = 200 Hz

controller:
  ros__parameters:
    estimate_source: uwb                  # fly on /<v>/uwb/odom instead of /<v>/estimate/odom

# config/launch/uwb_rectangle.yaml: the mission flies a 4 x 3 m horizontal rectangle at 1 m
# height through setpoints (shaped by the controller at max_speed 1 m/s, like P6's slow
# rectangle at 1 m/s) on the UWB estimate, then lands. The fast P6 rectangle (3.4 m/s,
# rest-to-rest primitives) is `fma experiment uwb --only rectangle`.
mission:
  ros__parameters:
    waypoints: [-2.0, -1.5, 1.0, 0.0,
                2.0, -1.5, 1.0, 0.0,
                2.0, 1.5, 1.0, 0.0,
                -2.0, 1.5, 1.0, 0.0,
                -2.0, -1.5, 1.0, 0.0,
                0.0, 0.0, 1.0, 0.0]
    hold_time: 0.5
    tolerance: 0.15
