# libFuzzer targets, one per parser, with ASan + UBSan (README "Fuzzing and sanitizers").
# tools/fuzz.sh configures build-fuzz with clang and MOTL_FUZZ=ON, builds `motl_fuzz`, writes
# the seed corpora and runs every target. By hand:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DMOTL_FUZZ=ON
#   cmake --build build-fuzz --target motl_fuzz
option(MOTL_FUZZ "Build the libFuzzer targets (clang only); instruments the whole project" OFF)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MOTL_FUZZ=ON needs clang (libFuzzer): configure a fresh build directory with "
                      "CC=clang CXX=clang++")
endif()

# The fuzz targets link the project's libraries, so every target of the project is compiled
# with coverage instrumentation and the sanitizers, and every executable is linked with the
# sanitizer runtimes. Deferred to the end of the top-level CMakeLists.txt so that it sees every
# target, wherever it is defined. Targets built for ThreadSanitizer (MOTL_SANITIZE_THREAD)
# cannot be mixed with ASan: they are left out of this build.
function(motl_fuzz_instrument_directory dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(NOT type MATCHES "^(EXECUTABLE|STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY)$")
      continue()
    endif()
    get_target_property(options ${target} COMPILE_OPTIONS)
    if(options MATCHES "-fsanitize=thread")
      set_target_properties(${target} PROPERTIES EXCLUDE_FROM_ALL TRUE)
      message(STATUS "MOTL_FUZZ: ${target} (ThreadSanitizer) is not built in this build")
      continue()
    endif()
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link,address,undefined
                                             -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
    if(NOT type MATCHES "^(STATIC_LIBRARY|OBJECT_LIBRARY)$")
      target_link_options(${target} PRIVATE -fsanitize=address,undefined)
    endif()
  endforeach()
  get_property(subdirectories DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(subdirectory IN LISTS subdirectories)
    motl_fuzz_instrument_directory(${subdirectory})
  endforeach()
endfunction()
function(motl_fuzz_instrument_project)
  motl_fuzz_instrument_directory(${PROJECT_SOURCE_DIR})
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL motl_fuzz_instrument_project)

# Builds every fuzz target and the seed generator.
add_custom_target(motl_fuzz)

# motl_fuzz_target(NAME name SOURCE file.cpp LIBS lib...): an executable whose main is libFuzzer's.
function(motl_fuzz_target)
  cmake_parse_arguments(F "" "NAME;SOURCE" "LIBS" ${ARGN})
  add_executable(${F_NAME} ${F_SOURCE})
  target_link_libraries(${F_NAME} PRIVATE ${F_LIBS})
  target_link_options(${F_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
  motl_warnings(${F_NAME})
  add_dependencies(motl_fuzz ${F_NAME})
endfunction()

motl_fuzz_target(NAME fuzz_vlp16_stream SOURCE vlp16_stream_fuzz.cpp LIBS motl_drivers)
motl_fuzz_target(NAME fuzz_pcap_frame SOURCE pcap_frame_fuzz.cpp LIBS motl_drivers PkgConfig::PCAP)
motl_fuzz_target(NAME fuzz_pcap_file SOURCE pcap_file_fuzz.cpp LIBS motl_drivers)
motl_fuzz_target(NAME fuzz_odometry SOURCE odometry_fuzz.cpp LIBS motl_drivers)
motl_fuzz_target(NAME fuzz_model SOURCE model_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_sample_store SOURCE sample_store_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_config SOURCE config_fuzz.cpp LIBS motl_daemon)
motl_fuzz_target(NAME fuzz_http_request SOURCE http_request_fuzz.cpp LIBS motl_daemon)
motl_fuzz_target(NAME fuzz_scip_reply SOURCE scip_reply_fuzz.cpp LIBS motl_drivers)
motl_fuzz_target(NAME fuzz_hokuyo_stream SOURCE hokuyo_stream_fuzz.cpp LIBS motl_drivers)
motl_fuzz_target(NAME fuzz_leg_model SOURCE leg_model_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_upper_body SOURCE upper_body_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_upper_body_template SOURCE upper_body_template_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_laser_scans SOURCE laser_scans_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_depth_frames SOURCE depth_frames_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_revolutions SOURCE revolutions_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_training_request SOURCE training_request_fuzz.cpp LIBS motl_core)
motl_fuzz_target(NAME fuzz_xtion_frame SOURCE xtion_frame_fuzz.cpp LIBS motl_xtion)
motl_fuzz_target(NAME fuzz_ros_messages SOURCE ros_messages_fuzz.cpp LIBS motl_drivers)
# The codec targets recompute the envelope's CRC-32s with core's private binary_codec.hpp.
target_include_directories(fuzz_model PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_include_directories(fuzz_sample_store PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_include_directories(fuzz_leg_model PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_include_directories(fuzz_upper_body_template PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
target_include_directories(fuzz_training_request PRIVATE ${PROJECT_SOURCE_DIR}/core/src)

# The seed generator (make_seeds.cpp): an ordinary program, run by tools/fuzz.sh.
add_executable(motl_fuzz_seeds make_seeds.cpp)
target_link_libraries(motl_fuzz_seeds PRIVATE motl_daemon motl_drivers motl_core PkgConfig::PCAP)
target_include_directories(motl_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests/unit)
motl_warnings(motl_fuzz_seeds)
add_dependencies(motl_fuzz motl_fuzz_seeds)
