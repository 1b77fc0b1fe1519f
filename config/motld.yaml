# motld configuration: overrides only. Every key has a built-in default (README.md lists
# them all, `motld --print-config` prints the effective values); uncomment a line to change it.
# Any key can also be set on the command line: motld --set vlp16.port=2368.
# Unknown keys and bad values stop motld with the file, line and key path.

vlp16:
  # bind_address: 0.0.0.0        # IPv4 address the two UDP sockets bind to
  # port: 2368                   # data packets (the sensor's "data port" setting)
  # position_port: 8308          # position (GPS/PPS) packets; 0 = do not listen
  # multicast_group: ""          # e.g. 239.255.0.1 when the sensor sends multicast
  # sender: ""                   # accept only this sensor IPv4 address, e.g. 192.168.1.201
  # rcvbuf_bytes: 4194304        # SO_RCVBUF request; needs net.core.rmem_max >= this
  #                              # (systemd/90-motl-udp.conf)
  # queue_capacity: 4096         # datagrams between receiver and assembly threads (~5 s)
  # cut_azimuth_deg: 180         # azimuth where a revolution ends (0 = forward, 180 = rear)

status:
  # bind_address: 127.0.0.1      # HTTP status endpoint; keep it on localhost
  # port: 9468                   # GET http://127.0.0.1:9468/status; 0 = any free port (logged)
  # log_interval_s: 5            # one statistics line per interval
  # max_connections: 32          # served at once (live view streams included); more get 503
  # max_viewers: 24              # live view pages (GET / streams GET /live) at once; 0 = no live view
  # view_points: 4000            # VLP-16 points drawn per live view frame

log:
  # level: info                  # trace, debug, info, warn, error, critical, off

# state_dir: /var/lib/motl       # learned models and samples (systemd StateDirectory=motl)

detection:
  # sensor_x_m: 0.0              # VLP-16 position on the robot base (base_link on the floor)
  # sensor_y_m: 0.0
  # sensor_z_m: 0.8
  # sensor_roll_deg: 0           # orientation: yaw, then pitch, then roll (fixed axes)
  # sensor_pitch_deg: 0
  # sensor_yaw_deg: 0
  # z_min_m: 0.2                 # height filter, robot frame: ground and ceiling removal
  # z_max_m: 2.0
  # above_band_m: 2.0            # points above z_max_m looked at over each cluster (structure test)
  # min_range_m: 0.4             # nearer points are the robot itself
  # max_range_m: 40              # the outer ring of the adaptive clustering
  # tolerance_step_m: 0.1        # ring i clusters with tolerance (i+1)·step
  # min_cluster_points: 5
  # max_cluster_points: 30000
  # merge_ring_splits: false     # join clusters that a ring boundary cut in two
  # min_width_m: 0.2             # human volume filter (robot-frame box)
  # max_width_m: 1.0
  # min_depth_m: 0.2
  # max_depth_m: 1.0
  # min_height_m: 0.2
  # max_height_m: 2.0
  # separated_min_thin_side_m: 0.1  # separated: one horizontal side may be this thin (a person
  #                                  # seen head on shows only their near surface); 0: the paper's
  # separated_thin_max_across_m: 0.6  # ... when the other side is at most this (shoulders)
  # negatives_per_revolution: 4  # volume-filter negatives handed to the learner
  # min_negative_points: 10
  # structure_negatives_per_revolution: 0  # human-sized clusters on static structure as negatives
  # queue_capacity: 4            # revolutions waiting for the detection thread

tracker:
  # filter: ukf                  # ukf | ekf
  # association: optimal         # optimal (Hungarian) | greedy
  # accel_std_mps2: 1.4          # constant-velocity model noise
  # std_limit_m: 1.0             # delete a track when var(x) + var(y) > std_limit²
  # lidar3d_model: polar         # polar (about the robot) | cartesian
  # lidar3d_noise_x: 0.1         # polar: bearing σ (rad); cartesian: x σ (m)
  # lidar3d_noise_y: 0.1         # polar: range σ (m); cartesian: y σ (m)
  # lidar3d_seq_size: 4          # detections to start a track ...
  # lidar3d_seq_time_s: 0.3      # ... each within this time of the previous
  # queue_capacity: 16

labels:
  # mode: 3d-only                # 3d-only | 3d+2d | 3d+rgbd | all
  # sigma_t: 0.7                 # Eq. 4 threshold on P(Y_T | X_T, D)
  # probability_clamp: 0.99
  # motion_veto_probability: 0.3
  # human_min_path_m: 3.0        # P-expert: moves like a person
  # human_min_speed_mps: 0.3
  # human_max_speed_mps: 1.8
  # human_min_in_range_fraction: 0.5
  # human_min_height_m: 1.5        # P-expert: as tall as a walking adult where the beams tell
  # human_max_structure_share: 0.2 # ... and not a fragment of a wall that goes on up
  # human_positives_reach_height: true # positives (every mode): frames whose cluster reached 1.45 m
  # human_positives_without_structure: true # ... and that had no structure right above them
  # human_positives_min_side_m: 0.2 # ... and were not thin (the volume filter's thin side)
  # human_positives_off_static_map: true # ... and were off the static map
  # human_positives_min_thickness_m: 0.03 # ... and were not flat (a wall fragment)
  # human_positives_below_top_beam: false # ... and had a beam above their top
  # human_structure_as_negatives: false # the structure frames of such movers as negatives
  # static_negatives: true       # N-expert negatives from static trajectories

learner:
  # batch_positives: 300         # one iteration per 300 new positives and 300 new negatives
  # batch_negatives: 300
  # max_iterations: 10
  # max_samples: 6000            # sample store bound, half per class
  # validation_per_class: 300
  # halt_on_stability: true
  # stability_min_growth: 0.005
  # svm_c: 8
  # svm_gamma: 0.02
  # grid_search: false           # cross-validate C and gamma before each training (slow)
  # queue_capacity: 8192
  # save_every_samples: 600
  # idle_priority: true          # train under SCHED_IDLE
  # test_training_hold_s: 0       # test hook: hold every training this long (stop tests)

odometry:
  # enabled: false               # receive odometry datagrams; track in the odometry frame
  # bind_address: 0.0.0.0
  # port: 2370
  # queue_capacity: 512

xtion:
  # enabled: false               # read an ASUS Xtion PRO LIVE through OpenNI2
  # uri: ""                      # empty: the first device; or a URI / an .oni file
  # width: 640                   # 640x480@30 or 320x240@60
  # height: 480
  # fps: 30
  # mount_z_m: 1.59              # the camera's height; mount_x_m, mount_pitch_deg, ...

upper_body:
  # template_file: ""            # empty: the template installed with MOTL
  # max_score: 0.25              # template distance a head and shoulders must stay below

output:
  # address: ""                  # where track and detection JSON datagrams go; empty = none
  # port: 7300
  # detections: true
