# fma fleet: every vehicle of the world file flies its own stack (estimator, controller, mission),
# each node in the vehicle's namespace (/cf2/controller ...); the arena, mocap and radio serve
# them all. Each vehicle takes off, hovers 5 s, flies a 0.5 m square in its own cell and lands.
#   fma launch config/launch/fleet.yaml                                    # fleet4 (default)
#   fma launch config/launch/fleet.yaml --world config/worlds/fleet16.yaml  # 2, 4, 8 or 16
#   fma launch config/launch/fleet.yaml --world config/worlds/single.yaml   # one vehicle
#   fma launch config/launch/fleet.yaml --vehicles cf1 cf2                  # the others stay down
world: ../worlds/fleet4.yaml
params: [../params/sim.yaml, ../params/control.yaml, ../params/fleet.yaml]
nodes:
  - {package: fma_sim, executable: arena, parameters: {world_file: $(world)}}
  - {package: fma_sim, executable: mocap, parameters: {vehicles: $(vehicles)}}
  - {package: fma_sim, executable: radio, parameters: {vehicles: $(vehicles)}}
per_vehicle:
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
  - {package: fma_planner, executable: mission}
ready_timeout: 90
