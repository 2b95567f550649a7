# ROS parameters of the interception MPC (P2):
#   ros2 run fma_planner mpc --ros-args --params-file config/params/mpc.yaml
# Every value below is the node's default; units SI.

mpc:
  ros__parameters:
    use_sim_time: true
    vehicle: cf1                   # /<vehicle>/planner/target + estimate -> /<vehicle>/trajectory
    rate_hz: 50.0                  # replanning rate (sim time), P2: the controller rate
    dt: 0.02                       # s, discretisation step (P2 §3.1)
    max_steps: 200                 # longest horizon N (P2: 200 = 4 s)
    f_min: 5.0                     # m/s^2, thrust limits of P2 §4 (FMA vehicles)
    f_max: 20.0                    # m/s^2
    omega_max: 25.0                # rad/s -> |j| <= f_min omega_max / sqrt(3) = 72.17 m/s^3 (2.17)
    horizontal_acc: 0.0            # m/s^2, x/y box; 0 = equal split of f_max (2.33): 7.31
    timeout: 0.015                 # s, a later answer is discarded (previous plan kept)
    start_source: estimate         # 'estimate' (P2: re-solve from the estimate) or 'plan'
    backend: piqp                  # 'piqp' (sparse interior point) or 'quadprog' (active set)
    warm_up: true                  # set the solver up for every horizon and 3 end masks at start (~0.5 s)
    estimate_timeout: 0.2          # s without an estimate -> no planning
