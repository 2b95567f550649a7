"""Failsafes of fma: relaxed hover after propeller loss (P3), blind-hover watchdog (P4)."""
