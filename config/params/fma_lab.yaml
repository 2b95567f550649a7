# Overlay: the realistic arena (config/profiles/fma_lab.yaml, docs/realism.md) for every fma_sim
# node that has a part of it. Add it after sim.yaml in a launch file's `params:` list, e.g.
# config/launch/uwb_hover_lab.yaml.
arena:
  ros__parameters:
    profile: fma_lab                # aerodynamics and vehicle imperfections ('' = the world's)
mocap:
  ros__parameters:
    profile: fma_lab                # occlusion bursts, marker swaps
radio:
  ros__parameters:
    profile: fma_lab                # Gilbert-Elliott burst losses beside independent drops
uwb:
  ros__parameters:
    profile: fma_lab                # anchor / orientation biases, multipath drift, NLOS bursts
