# Indoor public hall, 30 m x 20 m: pillars, benches, a café corner, an information desk and a
# kiosk; 10 people present at the start, about 8 arriving a minute (at most 25 at a time), a
# group walking laps, a trolley pushed at walking speed and a ride-on cleaning machine; the
# robot drives a loop through the middle. Format: tools/sim/FORMATS.md.
name: atrium
floor: {reflectivity: 28}
geo: {latitude_deg: 53.2284, longitude_deg: -0.5488}

statics:
  # Outer walls with doors west (y 9..11), east (y 9..11) and south (x 14..16).
  - {type: wall, from: [0, 0], to: [14, 0], height_m: 8, thickness_m: 0.3, reflectivity: 55}
  - {type: wall, from: [16, 0], to: [30, 0], height_m: 8, thickness_m: 0.3, reflectivity: 55}
  - {type: wall, from: [30, 0], to: [30, 9], height_m: 8, thickness_m: 0.3, reflectivity: 55}
  - {type: wall, from: [30, 11], to: [30, 20], height_m: 8, thickness_m: 0.3, reflectivity: 55}
  - {type: wall, from: [30, 20], to: [0, 20], height_m: 8, thickness_m: 0.3, reflectivity: 70}
  - {type: wall, from: [0, 20], to: [0, 11], height_m: 8, thickness_m: 0.3, reflectivity: 55}
  - {type: wall, from: [0, 9], to: [0, 0], height_m: 8, thickness_m: 0.3, reflectivity: 55}
  # Two rows of pillars.
  - {type: pillar, at: [7.5, 6], radius_m: 0.4, height_m: 8, reflectivity: 75}
  - {type: pillar, at: [15, 6], radius_m: 0.4, height_m: 8, reflectivity: 75}
  - {type: pillar, at: [22.5, 6], radius_m: 0.4, height_m: 8, reflectivity: 75}
  - {type: pillar, at: [7.5, 14], radius_m: 0.4, height_m: 8, reflectivity: 75}
  - {type: pillar, at: [15, 14], radius_m: 0.4, height_m: 8, reflectivity: 75}
  - {type: pillar, at: [22.5, 14], radius_m: 0.4, height_m: 8, reflectivity: 75}
  # Benches along the south and north walls, and a back-to-back pair in the middle.
  - {type: bench, name: bench_s1, at: [5, 2.2], yaw_deg: 90, length_m: 1.8, seats: 3, reflectivity: 40}
  - {type: bench, name: bench_s2, at: [11, 2.2], yaw_deg: 90, length_m: 1.8, seats: 3, reflectivity: 40}
  - {type: bench, name: bench_s3, at: [19, 2.2], yaw_deg: 90, length_m: 1.8, seats: 3, reflectivity: 40}
  - {type: bench, name: bench_n1, at: [11, 17.8], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 40}
  - {type: bench, name: bench_n2, at: [25, 17.8], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 40}
  - {type: bench, name: bench_c1, at: [15, 9.6], yaw_deg: -90, length_m: 1.8, seats: 3, reflectivity: 35}
  - {type: bench, name: bench_c2, at: [15, 10.4], yaw_deg: 90, length_m: 1.8, seats: 3, reflectivity: 35}
  # Café corner: two tables with chairs.
  - {type: table, at: [25, 4], length_m: 0.8, width_m: 0.8, height_m: 0.75, reflectivity: 60}
  - {type: chair, name: cafe_1, at: [25, 4.75], yaw_deg: -90, reflectivity: 30}
  - {type: chair, name: cafe_2, at: [25, 3.25], yaw_deg: 90, reflectivity: 30}
  - {type: chair, name: cafe_3, at: [24.25, 4], yaw_deg: 0, reflectivity: 30}
  - {type: chair, name: cafe_4, at: [25.75, 4], yaw_deg: 180, reflectivity: 30}
  - {type: table, at: [27.8, 6.5], length_m: 0.8, width_m: 0.8, height_m: 0.75, reflectivity: 60}
  - {type: chair, name: cafe_5, at: [27.05, 6.5], yaw_deg: 0, reflectivity: 30}
  - {type: chair, name: cafe_6, at: [28.55, 6.5], yaw_deg: 180, reflectivity: 30}
  # Information desk, kiosk, bins and plants.
  - {type: box, at: [3.5, 18.6], length_m: 2.5, width_m: 0.9, height_m: 1.1, reflectivity: 65}
  - {type: box, at: [19, 18.2], length_m: 2.0, width_m: 1.4, height_m: 2.3, reflectivity: 90}
  - {type: bin, at: [2, 1], radius_m: 0.25, height_m: 0.9, reflectivity: 20}
  - {type: bin, at: [13.5, 1], radius_m: 0.25, height_m: 0.9, reflectivity: 20}
  - {type: bin, at: [28.5, 18.5], radius_m: 0.25, height_m: 0.9, reflectivity: 20}
  - {type: plant, at: [1.2, 1.2], radius_m: 0.45, height_m: 1.6, reflectivity: 25}
  - {type: plant, at: [28.8, 1.2], radius_m: 0.45, height_m: 1.6, reflectivity: 25}
  - {type: plant, at: [1.2, 18.8], radius_m: 0.45, height_m: 1.6, reflectivity: 25}
  - {type: plant, at: [10, 10], radius_m: 0.4, height_m: 1.3, reflectivity: 25}
  - {type: plant, at: [20, 10], radius_m: 0.4, height_m: 1.3, reflectivity: 25}

people:
  # A group of three walking laps round the hall.
  - name: lap_group
    members: 3
    spacing_m: 0.6
    start: [4, 12.6]
    speed_mps: 1.1
    repeat: true
    plan:
      - walk: [[26, 12.6], [26.5, 10], [26, 7.5], [4, 7.5], [3.5, 10], [4, 12.6]]
  # Someone reading on a bench for a long time, then leaving.
  - name: reader
    start: [12, 16]
    body: {height_m: 1.62, top_reflectivity: 70}
    plan:
      - sit: bench_n1/2
        for_s: 400
      - walk: [[15, 0.5]]
      - leave: true
  # A tall visitor waiting by the kiosk, then sitting in the café.
  - name: waiting
    start: [17, 16.5]
    body: {height_m: 1.93, top_reflectivity: 8, bottom_reflectivity: 10}
    plan:
      - stand: 45
      - sit: cafe_3
        for_s: 120
      - walk: [[29.5, 10]]
      - leave: true

crowd:
  initial: 9
  arrivals_per_min: 8
  max_present: 25
  entrances: [[0.6, 10], [29.4, 10], [15, 0.6]]
  destinations:
    - [4, 5]
    - [9, 4]
    - [13, 4.5]
    - [18, 4.5]
    - [21, 10]
    - [26, 10]
    - [9, 10]
    - [5, 12]
    - [13, 12.5]
    - [18, 12.5]
    - [24, 15.5]
    - [27, 16]
    - [8, 16.5]
  jitter_m: 0.8
  visits: [1, 3]
  stand_probability: 0.35
  sit_probability: 0.3
  stand_s: [5, 40]
  sit_s: [20, 90]
  speed_mps: [0.9, 1.5]
  group_probability: 0.2

movers:
  - type: trolley
    name: luggage_trolley
    path: [[3, 4.5], [22, 4.5]]
    speed_mps: 1.2
    pusher: true
    reflectivity: 70
  - type: cleaning_machine
    name: scrubber
    path: [[2.5, 15.4], [12.5, 15.4], [12.5, 16.4], [2.5, 16.4]]
    speed_mps: 0.6
    start_s: 5
    reflectivity: 50

robot:
  path: [[4, 8.7], [26, 8.7], [26, 11.3], [4, 11.3]]
  speed_mps: 0.6
  turn_rate_deg_s: 30
  loop: true

vlp16:
  mount: {x_m: 0.1, y_m: 0.0, z_m: 0.85, roll_deg: 0, pitch_deg: 0, yaw_deg: 0}
  rpm: 600
  return_mode: strongest
  range_noise_m: 0.03
  dropout_probability: 0.005

hokuyo:                                   # UTM-30LX at shin height on the robot's front
  enabled: true
  mount: {x_m: 0.25, y_m: 0.0, z_m: 0.30, yaw_deg: 0}
  range_noise_m: 0.01
  dropout_probability: 0.002
  intensity_noise: 40
