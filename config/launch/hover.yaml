# fma hover: the demo graph without the mission node (the vehicle waits for a setpoint on
# /cf1/setpoint). Stop with Ctrl-C or --duration S.
params: [../params/sim.yaml, ../params/control.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
