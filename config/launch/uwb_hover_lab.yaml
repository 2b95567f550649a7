# uwb_hover.yaml in the realistic arena (config/params/fma_lab.yaml overlay: drag, imperfect
# vehicle, biased UWB ranges, bursty radio; docs/realism.md). Send a setpoint on /cf1/setpoint.
params: [../params/sim.yaml, ../params/control.yaml, ../params/uwb.yaml, ../params/fma_lab.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: radio}
  - {package: fma_sim, executable: uwb}
  - {package: fma_estimator, executable: uwb_ekf}
  - {package: fma_planner, executable: controller}
