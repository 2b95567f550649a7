# Eight anchors on the corners of a 9 x 9 m area, four on the floor and four at 3 m
# (a better-conditioned layout than P6's five, for comparison). ENU world frame `map`, m.
anchors:
  - {id: 0, position: [-4.5, -4.5, 0.1]}
  - {id: 1, position: [4.5, -4.5, 0.1]}
  - {id: 2, position: [4.5, 4.5, 0.1]}
  - {id: 3, position: [-4.5, 4.5, 0.1]}
  - {id: 4, position: [-4.5, -4.5, 3.0]}
  - {id: 5, position: [4.5, -4.5, 3.0]}
  - {id: 6, position: [4.5, 4.5, 3.0]}
  - {id: 7, position: [-4.5, 4.5, 3.0]}
