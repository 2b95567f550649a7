"""State estimation of fma: mocap estimator, attitude Kalman filters (P5), UWB estimator (P6)."""
