# Ball catching (P1 §9) with the live Foxglove view: balls, their predicted flight, the
# catcher's candidate primitives of each cycle and the chosen trajectory.
#   fma launch config/launch/catch_viz.yaml      then: fma throw --vehicle cf1 --wait 5
params: [../params/sim.yaml, ../params/catch_sim.yaml, ../params/control.yaml, ../params/catcher.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller,
     args: ['-p', 'controller:max_tilt_deg:=60.0', '-p', 'controller:max_rate:=20.0']}
  - {package: fma_planner, executable: catcher}
  - {package: fma_sim, executable: viz,
     args: ['-p', 'viz:port:=8765', '-p', 'viz:world_file:=config/worlds/catch.yaml']}
timeout: 3600
