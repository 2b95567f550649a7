# fma demo: one vehicle (cf1) takes off, hovers, flies waypoints and lands; `fma demo` records it.
#   fma launch config/launch/demo.yaml [--record DIR] [--duration S]
params: [../params/sim.yaml, ../params/control.yaml]   # given to every node
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
  - {package: fma_planner, executable: mission}
stop_on_event: mission/done      # shut down cleanly when the mission reports done
timeout: 180                     # wall seconds before giving up
