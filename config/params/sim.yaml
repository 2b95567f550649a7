# ROS parameters of the fma_sim nodes (ros2 run fma_sim <node> --ros-args --params-file this).
/**:
  ros__parameters:
    use_sim_time: true              # every node runs on the arena's /clock (the arena ignores it)

arena:
  ros__parameters:
    world_file: config/worlds/single.yaml   # arena size + vehicles (relative to the working dir)
    rate: 1.0                      # target real-time factor; <= 0 = as fast as possible
    start_delay: 2.0               # wall s at sim time 0 before the physics runs (lets every node connect)
    clock_rate_hz: 200.0           # /clock rate in sim time (= the time resolution of sim-time timers)
    truth_rate_hz: 200.0           # /<v>/truth/odom and /<v>/rotors
    publish_imu: true              # /<v>/imu at the physics rate (800 Hz)
    seed: 0
    command_input: radio           # firmware commands from /<v>/radio/cmd ('onboard': /<v>/onboard/cmd)
    # propeller_failures: ['cf1:2']  # lost propellers '<vehicle>:<i>' (1 front, 2 left, 3 rear, 4 right)
    # balls: world_file config/worlds/catch.yaml + the thrower's throw_* parameters, see
    # config/params/catch_sim.yaml (give it after this file) and `fma throw --help`

mocap:
  ros__parameters:
    vehicles: [cf1]                # tracked with full pose -> /mocap/<v>/pose
    # points: [ball1]              # balls -> /mocap/<b>/point (default: none; catch_sim.yaml sets it)
    rate_hz: 200.0
    position_noise_std: 1.0e-4     # m   (P4 §2.3: ~0.1 mm)
    attitude_noise_std_deg: 0.1    # deg (P4 §2.3: ~0.1 deg)
    latency: 0.005                 # s, capture -> publication
    dropout_probability: 0.0       # random frame loss per body
    # occluded: [cf1]              # bodies hidden from the cameras (default: none)
    outage: false                  # whole system out
    seed: 1

radio:
  ros__parameters:
    vehicles: [cf1]
    command_rate_hz: 50.0          # command channel slots (P4: ~60 Hz controller)
    command_latency: 0.005
    command_loss_probability: 0.0
    command_down: false
    data_rate_hz: 10.0             # data channel: offboard estimate to the vehicle (P4 §5.1)
    data_latency: 0.02
    data_loss_probability: 0.0
    data_down: false
    seed: 2
