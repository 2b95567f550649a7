"""Experiments of fma_failsafe (run by ``fma experiment ...``)."""
