# Ball catching (P1 §9): arena with cf1 + net and ball1, mocap (vehicle + ball), radio,
# estimator, tracking controller and the catcher. The catcher takes off to its `home` hover
# point; throw with `fma throw --vehicle cf1 [--seed S] [--wait 5]`.
#   fma launch config/launch/catch.yaml [--record DIR] [--duration S]
params: [../params/sim.yaml, ../params/catch_sim.yaml, ../params/control.yaml, ../params/catcher.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  # catching needs the full envelope: tilt up to the catcher's max_end_tilt_deg, rates to w_max
  - {package: fma_planner, executable: controller,
     args: ['-p', 'controller:max_tilt_deg:=60.0', '-p', 'controller:max_rate:=20.0']}
  - {package: fma_planner, executable: catcher}
timeout: 3600
