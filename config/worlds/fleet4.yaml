# 4 vehicles on a 2 m grid: each has a 2 x 2 m cell of its own (the fleet mission
# flies within 0.5 m of its start), so they never meet unless a failure sends one over.
#   fma launch config/launch/fleet.yaml --world config/worlds/fleet4.yaml
arena:
  size: [10.0, 10.0, 10.0]
vehicles:
  - {name: cf1, model: hummingbird, position: [-1.0, 1.0, 0.0]}
  - {name: cf2, model: hummingbird, position: [1.0, 1.0, 0.0]}
  - {name: cf3, model: hummingbird, position: [-1.0, -1.0, 0.0]}
  - {name: cf4, model: hummingbird, position: [1.0, -1.0, 0.0]}
