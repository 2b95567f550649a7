# The realistic arena: the imperfections the thesis reports for its real flights, so that a
# failsafe or an estimator can be judged against the lab before it flies (issue 21).
# Select it with `profile: fma_lab` in a world file, the arena node's `profile` parameter or
# `fma experiment blind-hover|uwb|relaxed-hover --profile fma_lab`.
#
# Every value names its source: a paper and equation, or "chosen to match <experiment>" (tuned
# on P4's hover and 4 m/s rows and on P6's hover; P4's 1, 2 and 8 m/s rows, P6's fast rectangle
# and P3's one-propeller flight are held back, see docs/realism.md), or "chosen" (a plausible
# value the thesis gives no number for). Keys and units: fma_sim/core/profile.py.
name: fma_lab

aerodynamics:                        # fma_sim/core/aerodynamics.py
  rotor_drag_perpendicular: -1.1e-4  # kappa_perp, N s^2/(rad m): P6 (6.22), applied per hub (6.5)-(6.7)
  rotor_drag_parallel: -2.3e-4       # kappa_par, N s^2/(rad m): P6 (6.23)
  body_drag: 0.006                   # N s^2/m^2: chosen to match P4 §5's ~10 deg pitch at 4 m/s
                                     #   without accelerating (rotor drag alone gives 8.9 deg)
  thrust_inflow_gain: 0.1            # s/m: chosen to match the P4 4 m/s row (the braking overshoot
                                     #   P4 §5 ascribes to the higher propeller efficiency at angle
                                     #   of attack); the row is nearly insensitive to it, see docs
  rotor_drag_rotation_share: 0.0     # the rotor drag sees the centre of mass's velocity only,
                                     #   not the hubs' omega x r: P3's K_d (3.30), identified on
                                     #   the real vehicle, already is its rotational drag, and P3
                                     #   §5.4 finds its two-opposing flight (24.5 rad/s) matching
                                     #   the simulation with K_d alone (share 1 spins it at 14)
  lift_asymmetry: 0.0                # rolling moment of an edgewise propeller (1: rigid, blade
                                     #   elements): off. One of the hub-translation torques P3 §5.4
                                     #   suspects behind its one-lost flight; at 1 it moves that
                                     #   flight by 0.01 m and 0.05 rad/s (docs/realism.md); it
                                     #   cancels on symmetric vehicles, so no other row feels it

air:                                 # fma_sim/core/air_motion.py: draughts at each vehicle
  horizontal_std: 0.45               # m/s per horizontal axis: chosen to match P6's hover
                                     #   (horizontal error std 36 mm; also its tracking RMS
                                     #   302 mm); P6 §1 assumes still air, the room is not
  vertical_std: 0.0                  # m/s: chosen (P6's vertical std is met without it)
  time_constant: 2.0                 # s: chosen to match P6's hover (with horizontal_std)

vehicle:                             # fma_sim/core/vehicle_imperfections.py
  seed: 0                            # each vehicle's draw: (seed, vehicle name)
  thrust_coefficient_spread: 0.02    # relative std of kappa_f per propeller: chosen (P4 §5:
                                     #   "mis-calibration", P3 §5.4: two motors of one vehicle unequal)
  torque_coefficient_spread: 0.03    # relative std of kappa_tau: chosen
  motor_time_constant_spread: 0.1    # relative std of the 15 ms lag (P3 §5.3): chosen
  com_offset_std: 0.002              # m per horizontal axis: chosen to match P4's hover row (P3 §5.4
                                     #   suspects an offset; P4's rate model (4.17) assumes none)
  misalignment_std_deg: 0.3          # IMU axes: chosen
  gyro_scale_std: 0.01               # chosen
  accel_scale_std: 0.01              # chosen
  gyro_bias_walk: 0.0002             # rad/s/sqrt(s): chosen (P4 §5.2 recalibrates biases in hover
                                     #   only; P6 estimates none: 1e-3 made P6's hover wander 0.3 m)
  accel_bias_walk: 0.0005            # m/s^2/sqrt(s): chosen
  gyro_vibration_std: [0.02, 0.02, 0.05]  # rad/s per sample at hover rotor speed (scales with it):
                                     #   chosen (P4 §5: noise on the angle estimate); P6 (6.24)
                                     #   budgets 0.1 / 0.1 / 0.5 in its filter
  accel_vibration_std: [1.0, 1.0, 3.0]    # m/s^2 per sample at hover speed: chosen, a third of
                                     #   P6 (6.25)'s 3 / 3 / 9
  by_model:                          # per vehicle model (config/vehicles/<name>.yaml)
    hummingbird_p4:                  # P4's vehicle (2012: a modified Hummingbird, P4 §2.1)
      gyro_scale: [0.87, 0.87, 1.0]  # roll/pitch gyro reads 13 % low: chosen to match P4's 4 m/s
                                     #   row. P4 §5.2 calibrates gyro biases, not scale factors;
                                     #   an angle error that grows with the braking manoeuvre is
                                     #   the one error drag cannot damp (docs/realism.md). P6's
                                     #   PX4 vehicle (model hummingbird) is "well calibrated",
                                     #   P6 §3.1, and keeps its gyro
  by_vehicle:
    cf1:                             # P4 §5: "a consistent left turn ... the left propeller
      thrust_scale: [1.0, 0.98, 1.0, 1.0]   #   producing less thrust": propeller 2 (left) 2 % weak

mocap:                               # fma_sim/core/mocap_artifacts.py (P4 §2.3 gives no rates)
  occlusion_rate_hz: 0.05            # occlusion bursts per body and second: chosen
  occlusion_mean_s: 0.05             # s: chosen (a few frames at 200 Hz)
  marker_swap_rate_hz: 0.005         # chosen: rare
  marker_swap_mean_s: 0.1            # s: chosen
  swap_yaw_deg: 90.0                 # a swapped marker pair turns the fitted pose: chosen
  swap_offset: 0.03                  # m: chosen

radio:                               # fma_sim/core/burst_loss.py (P4 §2.2 gives no loss rates)
  loss_probability: 0.005            # independent drops per slot: chosen
  burst:                             # Gilbert-Elliott: mean burst 4 slots (80 ms at 50 Hz), chosen
    p_good_to_bad: 0.002
    p_bad_to_good: 0.25
    loss_good: 0.0
    loss_bad: 0.8

uwb:                                 # fma_sim/core/uwb_bias.py (P6 §6: orientation-dependent group
                                     #   delay and position-dependent errors, no numbers)
  anchor_bias: {0: 0.11, 1: -0.08, 2: 0.03, 3: -0.01, 4: 0.04}   # m per anchor of
                                     #   config/uwb/p6_default.yaml: chosen to match P6's hover mean
                                     #   (50 mm horizontal; the step from the first table adds
                                     #   25 mm along x: u_x of each anchor's line of sight)
  orientation_linear: -0.13          # m per unit cos(tag axis, line of sight): chosen to match P6's
                                     #   hover mean (244 mm vertical)
  orientation_quadratic: 0.0
  drift_std: 0.02                    # m, multipath drift per anchor: chosen to match P6's hover std
                                     #   (vertical; the horizontal stays at half of P6's, see docs)
  drift_time_constant: 3.0           # s: chosen
  nlos_rate_hz: 0.02                 # NLOS bursts per anchor and second: chosen
  nlos_mean_s: 0.5                   # s: chosen
  nlos_bias_mean: 0.2                # m extra path in a burst: chosen (P6 §5: outliers exist)
