# Four vehicles in one arena (world fleet4: cf1..cf4 on a 2 m grid), one arena, mocap and radio
# for all, and each vehicle's stack in its own namespace; each flies a 0.5 m square and lands.
#   ros2 launch fma_sim fleet4.launch.yaml        fma launch fma_sim fleet4.launch.yaml
launch:
  - arg: {name: world, default: $(find-pkg-share fma_sim)/config/worlds/fleet4.yaml,
          description: 'world file with the vehicles cf1, cf2, cf3, cf4'}
  - arg: {name: fma_ready_timeout, default: '90', description: "fma launch only: wall seconds for every node's ready line"}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/sim.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/control.yaml}
  - set_parameters_from_file: {filename: $(find-pkg-share fma_sim)/config/params/fleet.yaml}
  - node: {pkg: fma_sim, exec: arena, name: arena, param: [{name: world_file, value: $(var world)}]}
  - node: {pkg: fma_sim, exec: mocap, name: mocap, param: [{name: vehicles, value: '[cf1, cf2, cf3, cf4]'}]}
  - node: {pkg: fma_sim, exec: radio, name: radio, param: [{name: vehicles, value: '[cf1, cf2, cf3, cf4]'}]}
  - group: {children: [{include: {file: $(dirname)/vehicle.launch.yaml, arg: [{name: vehicle, value: cf1}]}}]}
  - group: {children: [{include: {file: $(dirname)/vehicle.launch.yaml, arg: [{name: vehicle, value: cf2}]}}]}
  - group: {children: [{include: {file: $(dirname)/vehicle.launch.yaml, arg: [{name: vehicle, value: cf3}]}}]}
  - group: {children: [{include: {file: $(dirname)/vehicle.launch.yaml, arg: [{name: vehicle, value: cf4}]}}]}
