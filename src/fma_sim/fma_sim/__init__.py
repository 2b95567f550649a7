"""MuJoCo arena of fma: vehicles, onboard firmware, IMU, motion capture, command radio, clock;
and the fma command-line tool."""
