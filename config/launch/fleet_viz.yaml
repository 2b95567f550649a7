# config/launch/fleet.yaml watched live: the viz draws every vehicle of the world (Foxglove on
# ws://localhost:8765, layout config/foxglove/fma_layout.json); collisions show in the event log.
#   fma launch config/launch/fleet_viz.yaml [--world config/worlds/fleet8.yaml]
world: ../worlds/fleet4.yaml
params: [../params/sim.yaml, ../params/control.yaml, ../params/fleet.yaml]
nodes:
  - {package: fma_sim, executable: arena, parameters: {world_file: $(world)}}
  - {package: fma_sim, executable: mocap, parameters: {vehicles: $(vehicles)}}
  - {package: fma_sim, executable: radio, parameters: {vehicles: $(vehicles)}}
  - {package: fma_sim, executable: viz, parameters: {world_file: $(world), port: 8765}}
per_vehicle:
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
  - {package: fma_planner, executable: mission}
ready_timeout: 90
