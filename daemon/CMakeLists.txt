# motl_daemon: wiring, threads, queues, configuration (yaml-cpp), logging (spdlog), status, outputs.
add_library(motl_daemon STATIC
  # daemon library sources go here
)
target_include_directories(motl_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(motl_daemon PUBLIC motl_core motl_drivers spdlog::spdlog PRIVATE yaml-cpp Boost::boost Threads::Threads)
motl_warnings(motl_daemon)

add_executable(motld src/motld_main.cpp)
target_link_libraries(motld PRIVATE motl_daemon)
motl_warnings(motld)
