# fma demo with the live Foxglove view: the demo mission (take off, hover, waypoints, land)
# plus the viz node. Open Foxglove, "Open connection" ws://localhost:8765, import the layout
# config/foxglove/fma_layout.json.   fma launch config/launch/demo_viz.yaml
params: [../params/sim.yaml, ../params/control.yaml]
nodes:
  - {package: fma_sim, executable: arena}
  - {package: fma_sim, executable: mocap}
  - {package: fma_sim, executable: radio}
  - {package: fma_estimator, executable: mocap_estimator}
  - {package: fma_planner, executable: controller}
  - {package: fma_planner, executable: mission}
  - {package: fma_sim, executable: viz, args: ['-p', 'viz:port:=8765']}
stop_on_event: mission/done
timeout: 180
