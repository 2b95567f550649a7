# fma relaxed hover: the hover graph with the propeller-loss failsafe of P3 in front of the
# radio. The controller's commands go to /cf1/nominal/cmd; relaxed_hover forwards them to
# /cf1/cmd until a propeller is lost, then flies the relaxed hover. Cut propellers with
#   fma inject propeller-failure --vehicle cf1 --props 4     (or the arena's propeller_failures)
params: [../params/sim.yaml, ../params/control.yaml, ../params/failsafe.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller, args: ['-r', '/cf1/cmd:=/cf1/nominal/cmd']}
  - {package: fma_failsafe, executable: relaxed_hover}
ready_timeout: 60
