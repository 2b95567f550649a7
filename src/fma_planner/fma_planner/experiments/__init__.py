"""Experiments of the planning papers (``fma experiment ...``)."""
