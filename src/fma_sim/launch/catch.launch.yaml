# Ball catching (P1 §9): the catch world (cf1 with its net, ball1) with the estimator, the tracking
# controller and fma_planner catcher, each its own process. Throw with
#   fma throw --vehicle cf1 --wait 5
launch:
  - arg: {name: world, default: $(find-pkg-share fma_sim)/config/worlds/catch.yaml,
          description: 'world file (arena size, vehicles and balls)'}
  - arg: {name: viz, default: 'false', description: 'also start the live Foxglove view (fma_sim viz)'}
  - arg: {name: fma_timeout, default: '3600', description: 'fma launch only: wall seconds before giving up'}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/sim.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/catch_sim.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/control.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/catcher.yaml}
  - node: {pkg: fma_sim, exec: arena, name: arena, param: [{name: world_file, value: $(var world)}]}
  - node: {pkg: fma_sim, exec: mocap, name: mocap}
  - node: {pkg: fma_sim, exec: radio, name: radio}
  - node: {pkg: fma_estimator, exec: mocap_estimator, name: mocap_estimator}
  - node: {pkg: fma_planner, exec: controller, name: controller,
           param: [{name: max_tilt_deg, value: 60.0}, {name: max_rate, value: 20.0}]}
  - node: {pkg: fma_planner, exec: catcher, name: catcher}
  - node: {pkg: fma_sim, exec: viz, name: viz, if: $(var viz),
           param: [{name: world_file, value: $(var world)}, {name: port, value: 8765}]}
