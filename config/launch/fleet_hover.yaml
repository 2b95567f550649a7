# The fleet without missions (like hover.yaml): every vehicle of the world waits for a setpoint
# on /<v>/setpoint; its estimator and controller run as /<v>/mocap_estimator, /<v>/controller.
#   fma launch config/launch/fleet_hover.yaml [--world config/worlds/fleet8.yaml] [--vehicles cf1 cf2]
world: ../worlds/fleet4.yaml
params: [../params/sim.yaml, ../params/control.yaml]
nodes:
  - {package: fma_sim, executable: arena, parameters: {world_file: $(world)}}
  - {package: fma_sim, executable: mocap, parameters: {vehicles: $(vehicles)}}
  - {package: fma_sim, executable: radio, parameters: {vehicles: $(vehicles)}}
per_vehicle:
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
ready_timeout: 90
