# fma UWB hover (P6): the vehicle flies on the UWB + IMU estimate alone. No mocap node runs:
# the arena's /cf1/truth/odom is the ground truth, read only by the uwb radio simulator.
# Send a setpoint on /cf1/setpoint (or run config/launch/uwb_rectangle.yaml).
params: [../params/sim.yaml, ../params/control.yaml, ../params/uwb.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: radio}
  - {package: fma_sim, executable: uwb}
  - {package: fma_estimator, executable: uwb_ekf}
  - {package: fma_planner, executable: controller}
