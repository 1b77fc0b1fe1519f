# The simulator library (world, people, sensor models, recording writer) and the `motl` tool.
add_library(motl_sim STATIC
  sim/src/geometry.cpp
  sim/src/object_class.cpp
  sim/src/yaml_reader.cpp
  sim/src/scene_parser.cpp
  sim/src/timeline.cpp
  sim/src/body_model.cpp
  sim/src/world.cpp
  sim/src/population.cpp
  sim/src/ray_caster.cpp
  sim/src/vlp16_renderer.cpp
  sim/src/utm30lx_renderer.cpp
  sim/src/hokuyo_truth.cpp
  sim/src/xtion_renderer.cpp
  sim/src/xtion_truth.cpp
  sim/src/hits_file.cpp
  sim/src/truth.cpp
  sim/src/recording.cpp
  sim/src/udp_sender.cpp
  sim/src/odometry_sim.cpp
  sim/src/scip_server.cpp
  sim/src/scip_transport.cpp
  sim/src/xtion_server.cpp
)
target_compile_definitions(motl_sim PRIVATE MOTL_VERSION="${PROJECT_VERSION}")
target_include_directories(motl_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim/include)
target_link_libraries(motl_sim PUBLIC motl_core motl_drivers PRIVATE yaml-cpp)
target_link_libraries(motl_sim PRIVATE Boost::boost Threads::Threads)
motl_warnings(motl_sim)

# The simulated Xtion's OpenNI2 driver plugin, and the .oni writer that records through it (apart
# from motl_sim: it links OpenNI2, which only the programs that record need).
add_subdirectory(sim/openni)
add_library(motl_sim_oni STATIC sim/src/xtion_oni_writer.cpp)
target_link_libraries(motl_sim_oni PUBLIC motl_sim motl_xtion)
motl_warnings(motl_sim_oni)

# Ground-truth-labelled revolutions (recordings or in-memory renders) for eval, run and bench.
add_library(motl_tools_common STATIC src/labelled_revolutions.cpp src/cluster_truth.cpp src/plot.cpp
  src/offline_run.cpp src/run_report.cpp src/evaluation.cpp src/person_truth.cpp
  src/scene_mount.cpp src/recorded_scans.cpp src/record_file.cpp
  src/leg_scans.cpp src/leg_evaluation.cpp src/depth_frames.cpp src/upper_body_evaluation.cpp
  src/recorded_depth.cpp src/xtion_feed.cpp src/annotations.cpp)
target_include_directories(motl_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(motl_tools_common PUBLIC motl_sim motl_drivers motl_xtion motl_daemon)
target_link_libraries(motl_tools_common PRIVATE yaml-cpp)
# cairo: the evaluation's figures as SVG and PNG (plot.cpp only).
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(motl_tools_common PRIVATE PkgConfig::CAIRO)
target_compile_definitions(motl_tools_common PRIVATE
  MOTL_SCENES_DIR="${PROJECT_SOURCE_DIR}/config/scenes"
  MOTL_INSTALLED_SCENES_DIR="${CMAKE_INSTALL_FULL_DATADIR}/motl/scenes")
motl_warnings(motl_tools_common)

add_executable(motl
  src/motl_main.cpp
  src/cmd_vlp16_dump.cpp
  src/cmd_replay.cpp
  src/cmd_sim.cpp
  src/cmd_bench.cpp
  src/cmd_run.cpp
  src/cmd_view.cpp
  src/cmd_eval.cpp
  src/cmd_train_legs.cpp
  src/cmd_train_upper_body.cpp
  src/cmd_bag.cpp
  src/cmd_annotate.cpp
  src/bag_recording.cpp
  src/bench_clustering.cpp
  src/bench_training.cpp
  src/bench_pipeline.cpp
  src/bench_legs.cpp
  src/bench_upper_body.cpp
  src/bench_sensors.cpp
  src/bench_bag.cpp
)
target_link_libraries(motl PRIVATE motl_tools_common motl_sim motl_sim_oni motl_drivers motl_daemon motl_rosbag)
motl_use_openni2(motl)
target_link_libraries(motl PRIVATE CLI11::CLI11)
motl_warnings(motl)
install(TARGETS motl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/motl)
