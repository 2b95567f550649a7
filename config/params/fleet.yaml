# ROS parameters of a fleet (config/launch/fleet.yaml), given after sim.yaml and control.yaml.
# Every vehicle's nodes run in the vehicle's namespace (/cf2/controller, /cf2/mission, ...):
#   /**/<node>:   every vehicle (the sections of control.yaml use these keys too)
#   /cf2/<node>:  one vehicle only; such a key wins over /**/<node> when it comes later (in a
#                 later file or further down), e.g. /cf3/mission: {ros__parameters: {hover_time: 8.0}}
# Values that must follow the world file (the arena's world_file, the mocap's and radio's
# vehicle lists) are set by the launch file from $(world) and $(vehicles).

/**/mission:
  ros__parameters:
    takeoff_height: 1.0            # m
    hover_time: 5.0                # s
    waypoints_from_start: true     # x, y below are offsets from each vehicle's start: every
                                   # vehicle flies the same 0.5 m square in its own 2 x 2 m cell
    waypoints: [0.5, 0.0, 1.0, 0.0,
                0.5, 0.5, 1.0, 0.0,
                0.0, 0.5, 1.0, 0.0,
                0.0, 0.0, 1.0, 0.0]
    hold_time: 1.0
    land: true
