# Relaxed hover after propeller loss (P3): the hover graph with fma_failsafe relaxed_hover between
# the controller (now on /cf1/nominal/cmd) and the radio. Cut propellers while it flies:
#   fma inject propeller-failure --vehicle cf1 --props 4
launch:
  - arg: {name: world, default: $(find-pkg-share fma_sim)/config/worlds/single.yaml,
          description: 'world file (arena size, vehicles and balls)'}
  - arg: {name: viz, default: 'false', description: 'also start the live Foxglove view (fma_sim viz)'}
  - arg: {name: fma_ready_timeout, default: '60', description: "fma launch only: wall seconds for every node's ready line"}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/sim.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/control.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/failsafe.yaml}
  - node: {pkg: fma_sim, exec: arena, name: arena, param: [{name: world_file, value: $(var world)}]}
  - node: {pkg: fma_sim, exec: mocap, name: mocap}
  - node: {pkg: fma_sim, exec: radio, name: radio}
  - node: {pkg: fma_estimator, exec: mocap_estimator, name: mocap_estimator}
  - node: {pkg: fma_planner, exec: controller, name: controller,
           remap: [{from: /cf1/cmd, to: /cf1/nominal/cmd}]}
  - node: {pkg: fma_failsafe, exec: relaxed_hover, name: relaxed_hover,
           param: [{name: world_file, value: $(var world)}]}
  - node: {pkg: fma_sim, exec: viz, name: viz, if: $(var viz),
           param: [{name: world_file, value: $(var world)}, {name: port, value: 8765}]}
