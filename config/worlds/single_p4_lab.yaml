# single_p4.yaml in the realistic arena: the P4 vehicle with the imperfections the thesis
# reports for its real flights (config/profiles/fma_lab.yaml; docs/realism.md). The mocap,
# radio and UWB nodes take the same profile through their own `profile` parameter.
arena:
  size: [10.0, 10.0, 10.0]
  physics_rate_hz: 800.0
  gravity: 9.81
profile: fma_lab
vehicles:
  - name: cf1
    model: hummingbird_p4
    position: [0.0, 0.0, 0.0]
    yaw: 0.0
