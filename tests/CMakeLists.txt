find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

set(MOTL_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# motl_test(NAME name LABELS label... SOURCES file... [LIBS lib...])
function(motl_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest_main Threads::Threads)
  target_compile_definitions(${T_NAME} PRIVATE
    MOTL_TEST_DATA_DIR="${MOTL_TEST_DATA_DIR}"
    MOTL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  motl_warnings(${T_NAME})
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

# Unit tests, one executable per module area.
# (entries are added below as modules land)
motl_test(NAME clock_sync_test LABELS unit SOURCES unit/clock_sync_test.cpp LIBS motl_core)
motl_test(NAME laser_scan_codec_test LABELS unit SOURCES unit/laser_scan_codec_test.cpp LIBS motl_core)
motl_test(NAME depth_frame_codec_test LABELS unit SOURCES unit/depth_frame_codec_test.cpp LIBS motl_core)
motl_test(NAME revolution_codec_test LABELS unit SOURCES unit/revolution_codec_test.cpp LIBS motl_core)
motl_test(NAME vlp16_codec_test LABELS unit SOURCES unit/vlp16_codec_test.cpp LIBS motl_drivers)
motl_test(NAME scip_codec_test LABELS unit SOURCES unit/scip_codec_test.cpp LIBS motl_drivers)
motl_test(NAME scip_encoder_test LABELS unit SOURCES unit/scip_encoder_test.cpp LIBS motl_drivers)
motl_test(NAME hokuyo_stream_test LABELS unit SOURCES unit/hokuyo_stream_test.cpp LIBS motl_drivers)
motl_test(NAME revolution_assembler_test LABELS unit SOURCES unit/revolution_assembler_test.cpp LIBS motl_drivers)
motl_test(NAME pcap_source_test LABELS unit SOURCES unit/pcap_source_test.cpp LIBS motl_drivers PkgConfig::PCAP)
motl_test(NAME udp_source_test LABELS unit SOURCES unit/udp_source_test.cpp LIBS motl_drivers)
motl_test(NAME malformed_input_test LABELS unit SOURCES unit/malformed_input_test.cpp LIBS motl_drivers)
motl_test(NAME spsc_queue_test LABELS unit SOURCES unit/spsc_queue_test.cpp LIBS motl_drivers)
motl_test(NAME doorbell_test LABELS unit SOURCES unit/doorbell_test.cpp LIBS motl_drivers)

# The same queue test under ThreadSanitizer: the queue is header-only, so only the test is
# instrumented and nothing else needs a TSan build.
if(MOTL_SANITIZE_THREAD)
  motl_test(NAME spsc_queue_tsan_test LABELS unit tsan SOURCES unit/spsc_queue_test.cpp LIBS motl_core)
  target_include_directories(spsc_queue_tsan_test PRIVATE ${PROJECT_SOURCE_DIR}/drivers/include)
  target_compile_options(spsc_queue_tsan_test PRIVATE -fsanitize=thread -O1 -g)
  target_link_options(spsc_queue_tsan_test PRIVATE -fsanitize=thread)
  set_tests_properties(spsc_queue_tsan_test PROPERTIES ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1")
  motl_test(NAME doorbell_tsan_test LABELS unit tsan SOURCES unit/doorbell_test.cpp LIBS motl_core)
  target_include_directories(doorbell_tsan_test PRIVATE ${PROJECT_SOURCE_DIR}/drivers/include)
  target_compile_options(doorbell_tsan_test PRIVATE -fsanitize=thread -O1 -g)
  target_link_options(doorbell_tsan_test PRIVATE -fsanitize=thread)
  set_tests_properties(doorbell_tsan_test PROPERTIES ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1")
endif()

# The Debian package: paths agree between unit, binaries and configuration, and the unit verifies.
if(TARGET motl)
  add_test(NAME package_test COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.sh ${PROJECT_BINARY_DIR}
                                     ${CMAKE_INSTALL_PREFIX} ${CMAKE_INSTALL_FULL_SYSCONFDIR})
  set_tests_properties(package_test PROPERTIES LABELS integration TIMEOUT 600)
endif()

# Benchmarks (Google Benchmark); run by hand, not by ctest: they measure, they do not assert.
add_executable(vlp16_bench bench/vlp16_bench.cpp)
target_link_libraries(vlp16_bench PRIVATE motl_drivers benchmark::benchmark)
motl_warnings(vlp16_bench)

if(TARGET motl)
  motl_test(NAME vlp16_dump_test LABELS integration SOURCES integration/vlp16_dump_test.cpp)
  target_compile_definitions(vlp16_dump_test PRIVATE MOTL_TOOL="$<TARGET_FILE:motl>")
  add_dependencies(vlp16_dump_test motl)
  motl_test(NAME motl_replay_test LABELS integration SOURCES integration/motl_replay_test.cpp LIBS motl_drivers)
  target_compile_definitions(motl_replay_test PRIVATE MOTL_TOOL="$<TARGET_FILE:motl>")
  add_dependencies(motl_replay_test motl)
endif()

# motld: configuration, status endpoint, and the whole daemon on a replayed simulator recording.
motl_test(NAME daemon_config_test LABELS unit SOURCES unit/daemon_config_test.cpp LIBS motl_daemon)
motl_test(NAME status_server_test LABELS unit SOURCES unit/status_server_test.cpp LIBS motl_daemon)
motl_test(NAME live_view_test LABELS unit SOURCES unit/live_view_test.cpp LIBS motl_daemon nlohmann_json::nlohmann_json)
motl_test(NAME health_test LABELS unit SOURCES unit/health_test.cpp LIBS motl_daemon)
motl_test(NAME metrics_test LABELS unit SOURCES unit/metrics_test.cpp LIBS motl_daemon)
if(TARGET motl)
  motl_test(NAME daemon_replay_test LABELS integration TIMEOUT 600
            SOURCES integration/daemon_replay_test.cpp LIBS motl_drivers)
  target_compile_definitions(daemon_replay_test PRIVATE
    MOTLD_PATH="$<TARGET_FILE:motld>" MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(daemon_replay_test motld motl)
  motl_test(NAME learning_loop_test LABELS integration TIMEOUT 900 SOURCES integration/learning_loop_test.cpp)
  target_compile_definitions(learning_loop_test PRIVATE
    MOTLD_PATH="$<TARGET_FILE:motld>" MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(learning_loop_test motld motl)
  motl_test(NAME motld_fault_test LABELS integration SOURCES integration/motld_fault_test.cpp LIBS motl_drivers)
  target_compile_definitions(motld_fault_test PRIVATE MOTLD_PATH="$<TARGET_FILE:motld>")
  add_dependencies(motld_fault_test motld)
  motl_test(NAME metrics_parse_test LABELS integration SOURCES integration/metrics_parse_test.cpp)
  target_compile_definitions(metrics_parse_test PRIVATE MOTLD_PATH="$<TARGET_FILE:motld>")
  add_dependencies(metrics_parse_test motld)
  motl_test(NAME motld_stop_test LABELS integration SOURCES integration/motld_stop_test.cpp LIBS motl_daemon)
  target_compile_definitions(motld_stop_test PRIVATE MOTLD_PATH="$<TARGET_FILE:motld>")
  add_dependencies(motld_stop_test motld)
  motl_test(NAME motld_reload_test LABELS integration SOURCES integration/motld_reload_test.cpp LIBS motl_daemon)
  target_compile_definitions(motld_reload_test PRIVATE MOTLD_PATH="$<TARGET_FILE:motld>")
  add_dependencies(motld_reload_test motld)
  # SOAK_SECONDS (default 30) sets its length: SOAK_SECONDS=3600 ctest -L soak.
  motl_test(NAME soak_test LABELS soak TIMEOUT 7500 SOURCES integration/soak_test.cpp LIBS motl_daemon)
  target_compile_definitions(soak_test PRIVATE MOTLD_PATH="$<TARGET_FILE:motld>" MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(soak_test motld motl)
  # These time real UDP traffic against motld's threads: alone on the machine, a loaded CI box
  # cannot starve the receiver into kernel drops.
  motl_test(NAME multisensor_test LABELS integration TIMEOUT 600 SOURCES integration/multisensor_test.cpp
            LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(multisensor_test PRIVATE
    MOTLD_PATH="$<TARGET_FILE:motld>" MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(multisensor_test motld motl)
  set_tests_properties(daemon_replay_test learning_loop_test soak_test multisensor_test PROPERTIES RUN_SERIAL TRUE)
  # ROS1 bags: the fixtures are written and read with Debian's Python rosbag.
  motl_test(NAME rosbag_test LABELS integration TIMEOUT 600 SOURCES integration/rosbag_test.cpp
            LIBS motl_drivers nlohmann_json::nlohmann_json)
  target_compile_definitions(rosbag_test PRIVATE MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(rosbag_test motl)
  motl_test(NAME output_schema_test LABELS integration TIMEOUT 600 SOURCES integration/output_schema_test.cpp
            LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(output_schema_test PRIVATE MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(output_schema_test motl)
  motl_test(NAME motl_commands_test LABELS integration TIMEOUT 600 SOURCES integration/motl_commands_test.cpp)
  target_compile_definitions(motl_commands_test PRIVATE MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(motl_commands_test motl)
  motl_test(NAME annotations_test LABELS integration TIMEOUT 600 SOURCES integration/annotations_test.cpp
            LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(annotations_test PRIVATE MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(annotations_test motl)
  # The live view in Debian's headless chromium; screenshots land in test-artifacts/.
  motl_test(NAME live_view_browser_test LABELS integration TIMEOUT 600
            SOURCES integration/live_view_browser_test.cpp LIBS nlohmann_json::nlohmann_json)
  target_compile_definitions(live_view_browser_test PRIVATE MOTLD_PATH="$<TARGET_FILE:motld>"
    MOTL_TOOL_PATH="$<TARGET_FILE:motl>" MOTL_ARTIFACT_DIR="${CMAKE_BINARY_DIR}/test-artifacts")
  add_dependencies(live_view_browser_test motld motl)
  motl_test(NAME offline_determinism_test LABELS integration TIMEOUT 900
            SOURCES integration/offline_determinism_test.cpp)
  target_compile_definitions(offline_determinism_test PRIVATE MOTL_TOOL_PATH="$<TARGET_FILE:motl>")
  add_dependencies(offline_determinism_test motl)
endif()
motl_test(NAME vlp16_pipeline_test LABELS unit SOURCES unit/vlp16_pipeline_test.cpp LIBS motl_daemon)
motl_test(NAME sd_notify_test LABELS unit SOURCES unit/sd_notify_test.cpp LIBS motl_daemon)
motl_test(NAME log_format_test LABELS unit SOURCES unit/log_format_test.cpp LIBS motl_daemon)
motl_test(NAME motld_cli_test LABELS unit SOURCES unit/motld_cli_test.cpp LIBS motl_daemon)
target_compile_definitions(motld_cli_test PRIVATE MOTLD_PATH="$<TARGET_FILE:motld>")
add_dependencies(motld_cli_test motld)
motl_test(NAME sim_test LABELS unit SOURCES unit/sim_test.cpp LIBS motl_sim)
motl_test(NAME hokuyo_sim_test LABELS unit SOURCES unit/hokuyo_sim_test.cpp LIBS motl_sim)
motl_test(NAME xtion_renderer_test LABELS unit SOURCES unit/xtion_renderer_test.cpp LIBS motl_sim)
motl_test(NAME scip_recording_test LABELS unit SOURCES unit/scip_recording_test.cpp LIBS motl_drivers)
motl_test(NAME scip_server_test LABELS unit SOURCES unit/scip_server_test.cpp LIBS motl_sim)
motl_test(NAME hokuyo_client_test LABELS integration SOURCES integration/hokuyo_client_test.cpp LIBS motl_sim motl_drivers)
# The Xtion: the simulator's wire format, and xtion::Client / OniWriter / OniReader against the
# real libOpenNI2 with MOTL's driver plugin (the build tree's OpenNI2 runtime).
motl_test(NAME xtion_wire_test LABELS unit SOURCES unit/xtion_wire_test.cpp LIBS motl_sim)
if(TARGET motl_sim_oni)
  motl_test(NAME xtion_client_test LABELS integration SOURCES integration/xtion_client_test.cpp
            LIBS motl_sim_oni motl_xtion motl_sim)
  motl_use_openni2(xtion_client_test)
endif()
motl_test(NAME average_precision_test LABELS unit SOURCES unit/average_precision_test.cpp LIBS motl_core)
motl_test(NAME daemon_output_test LABELS unit SOURCES unit/daemon_output_test.cpp LIBS motl_daemon)
# 3D detection: height filter, adaptive clustering (grid vs the PCL oracle), features, volume filter.
motl_test(NAME clustering_test LABELS unit SOURCES unit/clustering_test.cpp LIBS motl_core motl_tools_common)
motl_test(NAME features_test LABELS unit SOURCES unit/features_test.cpp LIBS motl_core)
motl_test(NAME detector3d_test LABELS unit SOURCES unit/detector3d_test.cpp LIBS motl_core motl_tools_common)
motl_test(NAME segmentation_test LABELS unit SOURCES unit/segmentation_test.cpp LIBS motl_core motl_tools_common)
motl_test(NAME evaluation_test LABELS unit SOURCES unit/evaluation_test.cpp LIBS motl_tools_common)
# The 3D classifier and its learning loop: libsvm model, model files, model slot, Batch
# Incremental Training, the sample store and the learner thread.
motl_test(NAME svm_classifier_test LABELS unit SOURCES unit/svm_classifier_test.cpp LIBS motl_core)
motl_test(NAME model_codec_test LABELS unit SOURCES unit/model_codec_test.cpp LIBS motl_core)
target_include_directories(model_codec_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
motl_test(NAME model_slot_test LABELS unit SOURCES unit/model_slot_test.cpp LIBS motl_core)
motl_test(NAME batch_learner_test LABELS unit SOURCES unit/batch_learner_test.cpp LIBS motl_core)
motl_test(NAME model_store_test LABELS unit SOURCES unit/model_store_test.cpp LIBS motl_daemon)
motl_test(NAME learner_thread_test LABELS unit SOURCES unit/learner_thread_test.cpp LIBS motl_daemon)
# The slot under ThreadSanitizer: header-only, exercised with a fake model type, so no
# uninstrumented code (libsvm) is involved.
if(MOTL_SANITIZE_THREAD)
  motl_test(NAME model_slot_tsan_test LABELS unit tsan SOURCES unit/model_slot_test.cpp)
  target_include_directories(model_slot_tsan_test PRIVATE ${PROJECT_SOURCE_DIR}/core/include)
  target_compile_options(model_slot_tsan_test PRIVATE -fsanitize=thread -O1 -g)
  target_link_options(model_slot_tsan_test PRIVATE -fsanitize=thread)
  set_tests_properties(model_slot_tsan_test PROPERTIES ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1")
endif()
motl_test(NAME tracker_test LABELS unit SOURCES unit/tracker_test.cpp LIBS motl_core)
motl_test(NAME frame_merger_test LABELS unit SOURCES unit/frame_merger_test.cpp LIBS motl_core)
motl_test(NAME tracker_fusion_test LABELS unit SOURCES unit/tracker_fusion_test.cpp LIBS motl_core)
motl_test(NAME label_generator_test LABELS unit SOURCES unit/label_generator_test.cpp LIBS motl_core)
motl_test(NAME odometry_test LABELS unit SOURCES unit/odometry_test.cpp LIBS motl_sim)
motl_test(NAME ros_messages_test LABELS unit SOURCES unit/ros_messages_test.cpp LIBS motl_drivers)
# The 2D leg detector: segmentation and features, the random forest and its file, the detector.
motl_test(NAME leg_features_test LABELS unit SOURCES unit/leg_features_test.cpp LIBS motl_core)
motl_test(NAME leg_classifier_test LABELS unit SOURCES unit/leg_classifier_test.cpp LIBS motl_core)
target_include_directories(leg_classifier_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
motl_test(NAME leg_detector_test LABELS unit SOURCES unit/leg_detector_test.cpp LIBS motl_core)
# The shipped leg model on held-out scans rendered in memory (precision / recall floors).
motl_test(NAME leg_detector_sim_test LABELS unit SOURCES unit/leg_detector_sim_test.cpp LIBS motl_tools_common)
motl_test(NAME upper_body_sim_test LABELS unit SOURCES unit/upper_body_sim_test.cpp LIBS motl_tools_common)
# The RGB-D upper-body detector: ROIs, template matching, the template and its file.
motl_test(NAME upper_body_detector_test LABELS unit SOURCES unit/upper_body_detector_test.cpp LIBS motl_core)
if(MOTL_FUZZ)
  add_subdirectory(fuzz)
endif()
