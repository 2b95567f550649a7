# The P3 quadrocopter (AscTec Hummingbird based; thesis P3 §5.1, eqs. (3.28)-(3.30)).
# Propellers in plus configuration: 1 front (+x), 2 left (+y), 3 rear (-x), 4 right (-y);
# 1 and 3 spin about -z (thrust coefficient sign (-1)^i, eq. (3.53)).
name: hummingbird
mass: 0.50                          # kg, including propellers
inertia: [2.7e-3, 2.7e-3, 5.2e-3]   # kg m^2, diagonal (or 9 values, row-major)
arm_length: 0.17                    # m, centre of mass to propeller axis
thrust_coefficient: 6.41e-6         # |kappa_f|, N s^2 / rad^2
torque_coefficient: 1.1e-7          # kappa_tau, N m s^2 / rad^2
rotor_inertia: 1.5e-5               # I_P,zz of propeller + motor rotor, kg m^2
drag_coefficients: [0.7e-4, 0.7e-4, 1.4e-4]   # K_d diagonal, N m s^2 / rad^2, eq. (3.8)
motor_time_constant: 0.015          # s, first-order lag of the rotor speed (P3 §5.3)
thrust_min: 0.2                     # N per propeller while armed (test-bench range)
thrust_max: 3.8                     # N per propeller
collision_half_size: [0.2, 0.2, 0.04]   # m, collision box of frame + landing gear
net:                                # catching net (P1 §9, Fig. 1.6); visual only, mass above includes it
  offset: 0.18                      # m, net centre above the centre of mass along body z (P1 §9)
  radius: 0.2                       # m, net opening (P1 gives none; about the propeller span)
  depth: 0.1                        # m, height of the catch region (a cylinder about body z)
  catch_speed_limit: 10.0           # m/s, fastest ball (relative to the net) that is held
firmware:
  rate_hz: 800.0                    # onboard loop (P4 §2.3)
  rate_gains: [60.0, 60.0, 25.0]    # 1/s, body-rate loop p, q, r
  command_timeout: 0.5              # s without a radio command -> motors off
  max_rate: 20.0                    # rad/s, commanded rates are clipped to this
imu:
  rate_hz: 800.0
  gyro_noise_density: 1.0e-4        # rad/s/sqrt(Hz)
  accel_noise_density: 2.0e-3       # m/s^2/sqrt(Hz)
  gyro_bias: [0.0, 0.0, 0.0]        # rad/s, constant
  accel_bias: [0.0, 0.0, 0.0]       # m/s^2, constant
