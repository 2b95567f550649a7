# The demo: the hover graph plus the mission node (take off, hover, four waypoints, land).
#   ros2 launch fma_sim demo.launch.yaml [viz:=true]      (runs until Ctrl-C)
#   fma launch fma_sim demo.launch.yaml [--record DIR]    (stops by itself on mission/done)
launch:
  - arg: {name: fma_stop_on_event, default: mission/done,
          description: 'fma launch only: stop cleanly when this event arrives on /fma/events'}
  - arg: {name: fma_timeout, default: '180', description: 'fma launch only: wall seconds before giving up'}
  - include: {file: $(dirname)/hover.launch.yaml}
  - node: {pkg: fma_planner, exec: mission, name: mission}
