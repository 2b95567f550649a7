# The hover graph: arena, mocap, radio, mocap estimator, controller, each its own process; cf1
# waits on the floor for a setpoint on /cf1/setpoint.
#   ros2 launch fma_sim hover.launch.yaml [viz:=true]                (a ROS 2 Jazzy install)
#   fma launch fma_sim hover.launch.yaml [viz:=true] [--duration S]  (the venv, same file)
launch:
  - arg: {name: world, default: $(find-pkg-share fma_sim)/config/worlds/single.yaml,
          description: 'world file (arena size, vehicles and balls)'}
  - arg: {name: viz, default: 'false', description: 'also start the live Foxglove view (fma_sim viz)',
          choice: [{value: 'true'}, {value: 'false'}]}
  - arg: {name: viz_port, default: '8765', description: WebSocket port of the Foxglove view}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/sim.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/control.yaml}
  - node: {pkg: fma_sim, exec: arena, name: arena, param: [{name: world_file, value: $(var world)}]}
  - node: {pkg: fma_sim, exec: mocap, name: mocap}
  - node: {pkg: fma_sim, exec: radio, name: radio}
  - node: {pkg: fma_estimator, exec: mocap_estimator, name: mocap_estimator}
  - node: {pkg: fma_planner, exec: controller, name: controller}
  - node: {pkg: fma_sim, exec: viz, name: viz, if: $(var viz),
           param: [{name: world_file, value: $(var world)}, {name: port, value: $(var viz_port)}]}
