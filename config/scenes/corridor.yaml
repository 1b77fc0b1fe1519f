# Narrow corridor, 40 m x 3 m with a 2.8 m ceiling: two benches against the north wall, a recess
# with a drinks machine, bins and a plant along the walls. People pass close to the walls, the
# sitters and each other in both directions (a pair side by side, crowd groups), someone waits
# standing against the wall, and a trolley is pushed up and down. The robot drives along the
# south half of the corridor. The scene that tests people next to walls and each other; format:
# tools/sim/FORMATS.md.
name: corridor
floor: {reflectivity: 30}
ceiling: {z_m: 2.8, reflectivity: 50}
geo: {latitude_deg: 53.2284, longitude_deg: -0.5488}

statics:
  # Long walls (a recess in the north wall at x 24..26), doors at both ends.
  - {type: wall, from: [0, 0], to: [40, 0], height_m: 2.8, thickness_m: 0.2, reflectivity: 65}
  - {type: wall, from: [0, 3], to: [24, 3], height_m: 2.8, thickness_m: 0.2, reflectivity: 65}
  - {type: wall, from: [24, 3], to: [24, 4], height_m: 2.8, thickness_m: 0.2, reflectivity: 65}
  - {type: wall, from: [24, 4], to: [26, 4], height_m: 2.8, thickness_m: 0.2, reflectivity: 65}
  - {type: wall, from: [26, 4], to: [26, 3], height_m: 2.8, thickness_m: 0.2, reflectivity: 65}
  - {type: wall, from: [26, 3], to: [40, 3], height_m: 2.8, thickness_m: 0.2, reflectivity: 65}
  - {type: wall, from: [0, 0], to: [0, 0.9], height_m: 2.8, thickness_m: 0.2, reflectivity: 45}
  - {type: wall, from: [0, 2.1], to: [0, 3], height_m: 2.8, thickness_m: 0.2, reflectivity: 45}
  - {type: wall, from: [40, 0], to: [40, 0.9], height_m: 2.8, thickness_m: 0.2, reflectivity: 45}
  - {type: wall, from: [40, 2.1], to: [40, 3], height_m: 2.8, thickness_m: 0.2, reflectivity: 45}
  # Benches with their backs against the north wall; sitters face south, feet in the corridor.
  - {type: bench, name: bench_w, at: [11, 2.6], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 40}
  - {type: bench, name: bench_e, at: [31, 2.6], yaw_deg: -90, length_m: 1.2, seats: 2, reflectivity: 40}
  # Drinks machine in the recess, bins and a plant against the walls.
  - {type: box, at: [25, 3.55], length_m: 0.9, width_m: 0.7, height_m: 1.8, reflectivity: 90}
  - {type: bin, at: [6, 0.35], radius_m: 0.22, height_m: 0.8, reflectivity: 20}
  - {type: bin, at: [27, 2.7], radius_m: 0.22, height_m: 0.8, reflectivity: 20}
  - {type: plant, at: [18, 2.6], radius_m: 0.3, height_m: 1.4, reflectivity: 25}

people:
  # Two colleagues walking side by side up and down the corridor.
  - name: colleagues
    members: 2
    spacing_m: 0.6
    start: [2, 1.6]
    speed_mps: 1.1
    repeat: true
    plan:
      - walk: [[38, 1.6]]
      - stand: 10
      - walk: [[2, 1.4]]
  # Someone waiting against the north wall, then sitting on the west bench, then leaving.
  - name: waiting
    start: [21.5, 2.55]
    body: {height_m: 1.75, top_reflectivity: 12, bottom_reflectivity: 15}
    plan:
      - stand: 150
      - sit: bench_w
        for_s: 300
      - walk: [[39.4, 1.5]]
      - leave: true
  # A long sitter on the east bench.
  - name: sitter
    start: [33, 1.5]
    body: {height_m: 1.6}
    plan:
      - sit: bench_e/0
        for_s: 600
      - walk: [[0.6, 1.5]]
      - leave: true

crowd:
  initial: 6
  arrivals_per_min: 9
  max_present: 14
  entrances: [[0.6, 1.5], [39.4, 1.5]]
  destinations:
    - [5, 1.8]
    - [10, 1.7]
    - [15, 1.7]
    - [20, 1.8]
    - [25, 2.5]
    - [30, 1.7]
    - [35, 1.8]
  jitter_m: 0.35
  visits: [1, 3]
  stand_probability: 0.25
  sit_probability: 0.2
  stand_s: [5, 30]
  sit_s: [20, 90]
  speed_mps: [0.9, 1.5]
  group_probability: 0.3

movers:
  - type: trolley
    name: catering_trolley
    path: [[3, 1.9], [37, 1.9]]
    speed_mps: 0.9
    pusher: true
    start_s: 10
    reflectivity: 70

robot:
  path: [[2.5, 0.8], [37.5, 0.8]]
  speed_mps: 0.5
  turn_rate_deg_s: 30
  loop: true

vlp16:
  mount: {x_m: 0.1, y_m: 0.0, z_m: 0.85, roll_deg: 0, pitch_deg: 0, yaw_deg: 0}
  rpm: 600
  return_mode: strongest
  range_noise_m: 0.03
  dropout_probability: 0.005

hokuyo:
  enabled: true
  mount: {x_m: 0.25, y_m: 0.0, z_m: 0.30, yaw_deg: 0}
  range_noise_m: 0.01
  dropout_probability: 0.002
  intensity_noise: 40
