# A 20 m x 20 m room with nothing in it: floor and four walls, the robot standing in the middle.
# For tests. Format: tools/sim/FORMATS.md.
name: empty
floor: {reflectivity: 30}
statics:
  - {type: wall, from: [-10, -10], to: [10, -10], height_m: 3, reflectivity: 60}
  - {type: wall, from: [10, -10], to: [10, 10], height_m: 3, reflectivity: 60}
  - {type: wall, from: [10, 10], to: [-10, 10], height_m: 3, reflectivity: 60}
  - {type: wall, from: [-10, 10], to: [-10, -10], height_m: 3, reflectivity: 60}
robot:
  path: [[0, 0]]
vlp16:
  mount: {z_m: 0.85}
