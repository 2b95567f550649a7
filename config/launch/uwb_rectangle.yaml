# fma UWB rectangle (P6): take off, fly a 4 x 3 m rectangle at 1 m height and land, on the
# UWB + IMU estimate alone (no mocap node; the mission's estimate input is remapped to
# /cf1/uwb/odom).   fma launch config/launch/uwb_rectangle.yaml [--record DIR]
params: [../params/sim.yaml, ../params/control.yaml, ../params/uwb.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: radio}
  - {package: fma_sim, executable: uwb}
  - {package: fma_estimator, executable: uwb_ekf}
  - {package: fma_planner, executable: controller}
  - {package: fma_planner, executable: mission, args: ['-r', '/cf1/estimate/odom:=/cf1/uwb/odom']}
stop_on_event: mission/done
timeout: 300
