# 16 vehicles on a 2 m grid: each has a 2 x 2 m cell of its own (the fleet mission
# flies within 0.5 m of its start), so they never meet unless a failure sends one over.
#   fma launch config/launch/fleet.yaml --world config/worlds/fleet16.yaml
arena:
  size: [10.0, 10.0, 10.0]
vehicles:
  - {name: cf1, model: hummingbird, position: [-3.0, 3.0, 0.0]}
  - {name: cf2, model: hummingbird, position: [-1.0, 3.0, 0.0]}
  - {name: cf3, model: hummingbird, position: [1.0, 3.0, 0.0]}
  - {name: cf4, model: hummingbird, position: [3.0, 3.0, 0.0]}
  - {name: cf5, model: hummingbird, position: [-3.0, 1.0, 0.0]}
  - {name: cf6, model: hummingbird, position: [-1.0, 1.0, 0.0]}
  - {name: cf7, model: hummingbird, position: [1.0, 1.0, 0.0]}
  - {name: cf8, model: hummingbird, position: [3.0, 1.0, 0.0]}
  - {name: cf9, model: hummingbird, position: [-3.0, -1.0, 0.0]}
  - {name: cf10, model: hummingbird, position: [-1.0, -1.0, 0.0]}
  - {name: cf11, model: hummingbird, position: [1.0, -1.0, 0.0]}
  - {name: cf12, model: hummingbird, position: [3.0, -1.0, 0.0]}
  - {name: cf13, model: hummingbird, position: [-3.0, -3.0, 0.0]}
  - {name: cf14, model: hummingbird, position: [-1.0, -3.0, 0.0]}
  - {name: cf15, model: hummingbird, position: [1.0, -3.0, 0.0]}
  - {name: cf16, model: hummingbird, position: [3.0, -3.0, 0.0]}
