# The idealised arena (the default): the P3/P4/P6 models exactly, nothing the thesis's real
# flights add. Every imperfection of fma_sim.core.profile is off; a world without a
# `profile:` key uses this one. See fma_lab.yaml for the realistic arena.
name: ideal
aerodynamics:
  rotor_drag_perpendicular: 0.0     # P3 §2.1: translational aerodynamics neglected
  rotor_drag_parallel: 0.0
  body_drag: 0.0
  thrust_inflow_gain: 0.0
  lift_asymmetry: 0.0
vehicle: {}                         # every vehicle exactly its model
mocap: {}                           # independent frame drops only (mocap node parameters)
radio: {}                           # independent packet loss only (radio node parameters)
uwb: {}                             # white timestamp noise and independent NLOS outliers only
