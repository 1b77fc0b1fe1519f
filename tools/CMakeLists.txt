# The simulator library (world, people, sensor models, recording writer) and the `motl` tool.
add_library(motl_sim STATIC
  # simulator sources go here
)
target_include_directories(motl_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/sim/include)
target_link_libraries(motl_sim PUBLIC motl_core motl_drivers PRIVATE yaml-cpp)
motl_warnings(motl_sim)

add_executable(motl
  src/motl_main.cpp
  src/cmd_vlp16_dump.cpp
  src/cmd_replay.cpp
  src/cmd_sim.cpp
)
target_link_libraries(motl PRIVATE motl_sim motl_drivers motl_daemon)
motl_warnings(motl)
