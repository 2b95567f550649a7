# The hover graph (vehicle waits for /cf1/setpoint) with the live Foxglove view on port 8765.
params: [../params/sim.yaml, ../params/control.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
  - {package: fma_sim, executable: viz, args: ['-p', 'viz:port:=8765']}
