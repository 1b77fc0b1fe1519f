# motl_core: pure algorithms and types. No I/O, threads, logging or YAML.
add_library(motl_core STATIC
  src/clock_sync.cpp
  src/detection.cpp
  src/average_precision.cpp
)
target_include_directories(motl_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(motl_core PUBLIC Eigen3::Eigen)
motl_warnings(motl_core)
