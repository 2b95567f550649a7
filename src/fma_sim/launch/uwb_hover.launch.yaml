# Flying on UWB (P6): arena, radio, UWB radios, the UWB + IMU estimator and the controller on its
# estimate (no mocap node). Send a setpoint on /cf1/setpoint.
launch:
  - arg: {name: world, default: $(find-pkg-share fma_sim)/config/worlds/single.yaml,
          description: 'world file (arena size, vehicles and balls)'}
  - arg: {name: anchors, default: $(find-pkg-share fma_sim)/config/uwb/p6_default.yaml,
          description: UWB anchor positions}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/sim.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/control.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/uwb.yaml}
  - node: {pkg: fma_sim, exec: arena, name: arena, param: [{name: world_file, value: $(var world)}]}
  - node: {pkg: fma_sim, exec: radio, name: radio}
  - node: {pkg: fma_sim, exec: uwb, name: uwb, param: [{name: anchors_file, value: $(var anchors)}]}
  - node: {pkg: fma_estimator, exec: uwb_ekf, name: uwb_ekf}
  - node: {pkg: fma_planner, exec: controller, name: controller}
