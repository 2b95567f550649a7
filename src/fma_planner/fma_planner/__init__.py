"""Planning and control of fma: tracking controller, mission runner, motion primitives (P1), interception MPC (P2)."""
