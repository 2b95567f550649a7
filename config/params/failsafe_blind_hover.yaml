# ROS parameters of the blind-hover watchdog (P4):
#   ros2 run fma_failsafe blind_hover_watchdog --ros-args --params-file config/params/failsafe_blind_hover.yaml
# Every value below is the node's default except estimator.delay_source (see there). Run the
# arena with command_input: onboard.

/**/blind_hover_watchdog:
  ros__parameters:
    use_sim_time: true
    # vehicle: cf1                          # its command path: /cf1/radio/cmd -> /cf1/onboard/cmd
    world_file: config/worlds/single_p4.yaml   # the vehicle model (mass, arm, inertia)
    publish_every: 2                        # emergency commands every 2nd onboard cycle (400 Hz)
    state_rate_hz: 10.0                     # /<v>/failsafe/state
    # onboard lateral estimator, P4 §4.1, eqs. (4.17)-(4.22)
    estimator.dt: 0.00125                   # s, onboard cycle (800 Hz)
    estimator.delay_cycles: 21              # N, age of an offboard update (P4 §5.1: ~27 ms)
    estimator.model_weight: 0.5             # lambda of (4.18) (not reported in P4)
    estimator.replay: stored                # (4.22) as printed ('rebased': re-integrate angles)
    # 'fixed' = N (P4, default of the node); 'stamp' = age from the update's capture stamp on
    # the shared sim clock. 'stamp' here: over the node graph the data channel delivers after
    # 21-91 ms (mean 33 ms; in process a constant 26 ms = N), and with a fixed N the replay of
    # (4.22) starts at the wrong cycle: 0.07-0.38 m/s after 2 s from 2 m/s instead of 0.08-0.12.
    estimator.delay_source: stamp
    estimator.max_delay_cycles: 400         # history for 'stamp' ages (0.5 s)
    estimator.gravity: 9.81
    # emergency controller, P4 §4.2, eqs. (4.24), (4.30)
    controller.damping_ratio: 0.7
    controller.natural_frequency: 2.0       # rad/s
    controller.max_angle_deg: 60.0
    controller.max_rate: 10.0               # rad/s
    controller.gravity: 9.81
    # switching logic, P4 §4.3
    switching.command_timeout: 0.2          # s without a radio command (not given in P4): 10 slots of the
                                            # 50 Hz radio, so a starved offboard process is no false alarm
    switching.hover_duration: 2.0           # s of emergency hover
    switching.descent_accel: 1.0            # m/s^2, crash landing at c = g - 1
    switching.floor_height: 0.0             # m
    switching.max_update_age: 2.0           # s, entry check
    switching.max_entry_angle_deg: 60.0     # entry check
    switching.max_entry_speed: 10.0         # m/s, entry check
    # static calibration, P4 §5.2
    calibration.initial_window: 2.0         # s of gyro averaging after power-on
    calibration.hover_window: 2.0           # s of stationary hover per calibration
    calibration.hover_max_speed: 0.05       # m/s
    calibration.hover_max_rate: 0.05        # rad/s
    calibration.enabled: true
