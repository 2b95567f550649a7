# UWB anchor layout for the P6 experiments (thesis P6 §5: five anchors, three on the floor in a
# roughly isosceles triangle and two raised to about 1.7 m; the paper gives no coordinates).
# These are the coordinates of the engineering notes (p5_p6_estimation.md §3.7), in the arena's
# ENU world frame `map` (m). Every anchor needs a unique integer id >= 0.
anchors:
  - {id: 0, position: [-4.0, -3.0, 0.0]}
  - {id: 1, position: [4.0, -3.0, 0.0]}
  - {id: 2, position: [0.0, 4.0, 0.0]}
  - {id: 3, position: [-4.0, 3.0, 1.7]}
  - {id: 4, position: [4.0, 3.0, 1.7]}
