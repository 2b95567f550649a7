# Relaxed hover (P3) with the live Foxglove view: cut a propeller and watch it turn red,
#   fma inject propeller-failure --vehicle cf1 --props 4
params: [../params/sim.yaml, ../params/control.yaml, ../params/failsafe.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller, args: ['-r', '/cf1/cmd:=/cf1/nominal/cmd']}
  - {package: fma_failsafe, executable: relaxed_hover}
  - {package: fma_sim, executable: viz, args: ['-p', 'viz:port:=8765']}
ready_timeout: 60
