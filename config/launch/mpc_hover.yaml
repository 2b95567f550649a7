# fma hover + the interception MPC: the vehicle waits for a setpoint on /cf1/setpoint, then
# flies to every InterceptionTarget on /cf1/planner/target (P2). Stop with Ctrl-C or --duration S.
params: [../params/sim.yaml, ../params/control.yaml, ../params/mpc.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
  - {package: fma_planner, executable: mpc}
