# Two vehicles side by side.
arena:
  size: [10.0, 10.0, 10.0]
vehicles:
  - {name: cf1, model: hummingbird, position: [-1.0, 0.0, 0.0]}
  - {name: cf2, model: hummingbird, position: [1.0, 0.0, 0.0]}
