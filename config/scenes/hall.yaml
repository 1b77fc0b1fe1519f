# Waiting hall with seating, 24 m x 16 m, a 5 m ceiling: two blocks of bench rows facing the
# front (south) wall with an aisle between them, a row of chairs along the front wall, a café
# table, pillars, bins and plants. Many people sit (on benches next to strangers, and as a family
# of three side by side), a pair stands chatting in the aisle, a pair walks laps round the seating,
# the crowd comes and goes in small groups, and a cleaner pushes a trolley along the front. The
# robot drives a loop in front of the seating and up and down the aisle. The scene that tests
# sitting people and people next to furniture; format: tools/sim/FORMATS.md.
name: hall
floor: {reflectivity: 24}
ceiling: {z_m: 5, reflectivity: 45}
geo: {latitude_deg: 53.2284, longitude_deg: -0.5488}

statics:
  # Outer walls, doors west and east (y 7..9).
  - {type: wall, from: [0, 0], to: [24, 0], height_m: 5, thickness_m: 0.3, reflectivity: 60}
  - {type: wall, from: [24, 0], to: [24, 7], height_m: 5, thickness_m: 0.3, reflectivity: 60}
  - {type: wall, from: [24, 9], to: [24, 16], height_m: 5, thickness_m: 0.3, reflectivity: 60}
  - {type: wall, from: [24, 16], to: [0, 16], height_m: 5, thickness_m: 0.3, reflectivity: 50}
  - {type: wall, from: [0, 16], to: [0, 9], height_m: 5, thickness_m: 0.3, reflectivity: 60}
  - {type: wall, from: [0, 7], to: [0, 0], height_m: 5, thickness_m: 0.3, reflectivity: 60}
  - {type: pillar, at: [12, 4.5], radius_m: 0.35, height_m: 5, reflectivity: 70}
  - {type: pillar, at: [3, 12], radius_m: 0.35, height_m: 5, reflectivity: 70}
  - {type: pillar, at: [21.5, 12], radius_m: 0.35, height_m: 5, reflectivity: 70}
  # Bench rows facing south (the sitter looks at -y), block A west and block B east of the aisle
  # (x 8.6..15.4), rows 1.5 m apart.
  - {type: bench, name: a1, at: [5.5, 10.5], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: a2, at: [7.7, 10.5], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: a3, at: [5.5, 12.0], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: a4, at: [7.7, 12.0], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: a5, at: [5.5, 13.5], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: a6, at: [7.7, 13.5], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: b1, at: [16.3, 10.5], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: b2, at: [18.5, 10.5], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: b3, at: [16.3, 12.0], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: b4, at: [18.5, 12.0], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: b5, at: [16.3, 13.5], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  - {type: bench, name: b6, at: [18.5, 13.5], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 38}
  # A row of chairs along the front wall, facing north, in two groups either side of the pillar.
  - {type: chair, name: f1, at: [7.4, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f2, at: [8.0, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f3, at: [8.6, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f4, at: [9.2, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f5, at: [9.8, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f6, at: [14.2, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f7, at: [14.8, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f8, at: [15.4, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f9, at: [16.0, 1.0], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: f10, at: [16.6, 1.0], yaw_deg: 90, reflectivity: 30}
  # Café table with two chairs in the south-east corner.
  - {type: table, at: [21.5, 3.5], length_m: 0.8, width_m: 0.8, height_m: 0.75, reflectivity: 60}
  - {type: chair, name: c1, at: [20.75, 3.5], yaw_deg: 0, reflectivity: 30}
  - {type: chair, name: c2, at: [22.25, 3.5], yaw_deg: 180, reflectivity: 30}
  # Ticket machine, bins, plants.
  - {type: box, at: [2.2, 15.3], length_m: 1.2, width_m: 0.6, height_m: 1.7, reflectivity: 85}
  - {type: bin, at: [11, 1.0], radius_m: 0.25, height_m: 0.9, reflectivity: 20}
  - {type: bin, at: [13, 15.4], radius_m: 0.25, height_m: 0.9, reflectivity: 20}
  - {type: plant, at: [1.0, 1.0], radius_m: 0.4, height_m: 1.5, reflectivity: 25}
  - {type: plant, at: [23.0, 15.0], radius_m: 0.4, height_m: 1.5, reflectivity: 25}

people:
  # A family of three arriving, sitting side by side, moving to the other block, then leaving.
  - name: family
    members: 3
    spacing_m: 0.6
    start: [12, 2.5]
    speed_mps: 0.9
    plan:
      - walk: [[12, 9.2]]
      - sit: a2
        for_s: 240
      - walk: [[12, 9.2], [20, 5.5]]
      - stand: 40
      - sit: b5
        for_s: 300
      - walk: [[12, 9.2], [0.6, 8]]
      - leave: true
  # Two people chatting in the aisle for a long time.
  - name: chat
    members: 2
    spacing_m: 0.7
    start: [12.5, 7.5]
    plan:
      - stand: 420
      - walk: [[23.4, 8]]
      - leave: true
  # A pair walking laps round the seating blocks.
  - name: lap_pair
    members: 2
    spacing_m: 0.6
    start: [3, 5.5]
    speed_mps: 1.0
    repeat: true
    plan:
      - walk: [[21, 5.5], [21, 15], [13.2, 15], [13.2, 9.4], [11, 9.4], [11, 15], [3, 15]]
  # Someone reading on a front chair, then on a bench.
  - name: reader
    start: [6, 3]
    body: {height_m: 1.65, top_reflectivity: 75}
    plan:
      - sit: f2
        for_s: 300
      - sit: a5/0
        for_s: 400
      - walk: [[0.6, 8]]
      - leave: true

crowd:
  initial: 10
  arrivals_per_min: 7
  max_present: 24
  entrances: [[0.6, 8], [23.4, 8]]
  destinations:
    - [4, 4]
    - [8, 3]
    - [16, 3]
    - [19.5, 5.5]
    - [12, 9.5]
    - [5, 8]
    - [19, 8]
    - [12, 14.8]
    - [3.2, 14]
    - [21, 14]
  jitter_m: 0.6
  visits: [1, 3]
  stand_probability: 0.25
  sit_probability: 0.5
  stand_s: [5, 40]
  sit_s: [30, 150]
  speed_mps: [0.8, 1.4]
  group_probability: 0.35

movers:
  - type: trolley
    name: cleaner_trolley
    path: [[2.5, 2.6], [21.5, 2.6]]
    speed_mps: 0.8
    pusher: true
    start_s: 20
    reflectivity: 65

robot:
  path: [[3, 6.5], [21, 6.5], [21, 8.4], [12.3, 8.4], [12.3, 14.6], [11.7, 14.6], [11.7, 8.4], [3, 8.4]]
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
