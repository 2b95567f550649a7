# bench/graph_cpu.py `mission_idle`: the hover graph with a mission that takes off, hovers 1 s
# at its one waypoint (right above the start) and stays there: after mission/done it has
# nothing left to do, which is what the idle-cost figure measures.
params: [../../config/params/sim.yaml, ../../config/params/control.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
  - {package: fma_planner, executable: mission,
     args: ['-p', 'mission:hover_time:=1.0', '-p', 'mission:land:=false',
            '-p', 'mission:waypoints:=[0.0, 0.0, 1.0, 0.0]', '-p', 'mission:hold_time:=0.5']}
