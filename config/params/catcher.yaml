# ROS parameters of the ball catcher (fma_planner catcher, P1 §9). Every value is the node's
# default unless marked; units SI. P1 gives the limits, the counts (20 x 49 x 10), the 0.18 m
# net offset and the 6 stopping durations from 2 s to 0.25 s; the rest is the project's choice.
catcher:
  ros__parameters:
    use_sim_time: true
    vehicle: cf1
    ball: ball1                    # /mocap/ball1/point in, /ball1/estimate/odom + prediction out
    planner: primitive             # 'primitive': /cf1/trajectory; 'mpc': /cf1/planner/target
    rate_hz: 50.0                  # planning cycles per second (sim time)
    trajectory_rate_hz: 50.0       # samples per second of the catching part of /cf1/trajectory
    stop_rate_hz: 20.0             # ... and of its stopping part (message size: ~5 ms per 100 points)
    # limits of catching and stopping primitives (P1 §9) and the input test's smallest section
    f_min: 5.0
    f_max: 25.0
    w_max: 20.0
    min_section: 0.02
    net_offset: 0.18               # m, net centre above the centre of mass (P1 §9)
    # candidates per cycle: times x normal_grid^2 x thrust_count
    max_catch_times: 20
    min_time_step: 0.02            # s, = the controller period
    min_catch_time: 0.06           # s; a plan closer to its catch than this is flown to the end
    min_catch_height: 0.6          # m, lowest ball height of a catch (node default 0.4)
    normal_grid: 7                 # 7 x 7 = 49 end normals around -v_ball
    normal_spread_deg: 30.0        # deg, half-width of the normal grid
    max_end_tilt_deg: 60.0         # deg from vertical (the controller's max_tilt_deg in catch.yaml)
    thrust_count: 10               # end thrusts from f_min to f_max
    stop_durations: [2.0, 1.5, 1.0, 0.75, 0.5, 0.25]   # s, tried in this order
    stop_search: lazy              # 'lazy': survivors in cost order (same choice); 'all'
    stop_chunk: 16
    stop_max_distance: 1.0         # m a stop may travel from the catch point (node default 0 = no limit, as P1)
    box_lower: [-4.5, -4.5, 0.5]   # m, safe box of the centre of mass (arena walls at +-5 m; node default z 0.3)
    box_upper: [4.5, 4.5, 6.0]
    # ball estimate (window fit + online drag fit)
    ball_window: 0.1               # s
    ball_min_points: 6
    ball_stale_after: 0.1          # s, older points are refused
    ball_reset_gap: 0.25           # s
    ball_max_jump: 0.3             # m
    ball_drag_prior: 0.03          # 1/m (the catch world's ball: 1.1e-3 kg/m / 0.03 kg = 0.037)
    ball_drag_prior_weight: 10000.0
    ball_free_flight_tolerance: 2.0   # m/s^2
    ball_timeout: 0.1              # s
    vehicle_timeout: 0.1           # s
    home: [0.0, 0.0, 1.5]          # m, hover point: take-off and return after each catch
    fly_home: true
    home_delay: 1.0                # s after the stopping primitive
    candidates_rate_hz: 5.0
    candidates_max: 60
    prediction_rate_hz: 10.0
    infeasible_report_cycles: 5    # cycles without any plan before "no feasible catch" is announced
