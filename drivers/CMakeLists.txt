# motl_drivers: per-sensor pure codecs plus thin transports (Asio UDP, libpcap files).
add_library(motl_drivers STATIC
  src/vlp16_wire.cpp
  src/vlp16_packet.cpp
  src/vlp16_unpack.cpp
  src/vlp16_position.cpp
  src/revolution_assembler.cpp
  src/vlp16_stream.cpp
  src/pcap_source.cpp
  src/pcap_writer.cpp
  src/udp_source.cpp
  src/odometry_codec.cpp
  src/scip_codec.cpp
  src/scip_reply_parser.cpp
  src/scip_encoder.cpp
  src/scip_recording.cpp
  src/hokuyo_stream.cpp
  src/hokuyo_client.cpp
  src/ros_messages.cpp
)
target_include_directories(motl_drivers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(motl_drivers PUBLIC motl_core PRIVATE PkgConfig::PCAP Boost::boost Threads::Threads)
motl_warnings(motl_drivers)

# motl_xtion: the Xtion over OpenNI2 (live client, .oni reading), a target of its own so that only
# the programs that read the camera link libOpenNI2 (and get motl_use_openni2 for the build tree).
add_library(motl_xtion STATIC
  src/xtion_client.cpp
  src/oni_file.cpp
)
target_link_libraries(motl_xtion PUBLIC motl_drivers PkgConfig::MOTL_OPENNI2 PRIVATE Threads::Threads)
motl_warnings(motl_xtion)

# motl_rosbag: ROS1 bags through Debian's rosbag_storage (no pkg-config file: Debian's pluginlib
# is the ROS 2 one, so its headers, rcpputils, rcutils and ament_index are found one by one). Only the programs
# that read or write bags link it.
find_path(MOTL_ROSBAG_INCLUDE_DIR rosbag/bag.h REQUIRED)
find_path(MOTL_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib REQUIRED)
find_path(MOTL_CLASS_LOADER_INCLUDE_DIR class_loader/class_loader.hpp PATH_SUFFIXES class_loader REQUIRED)
find_path(MOTL_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils REQUIRED)
find_path(MOTL_RCUTILS_INCLUDE_DIR rcutils/types.h PATH_SUFFIXES rcutils REQUIRED)
find_path(MOTL_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp REQUIRED)
foreach(lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge)
  find_library(MOTL_LIB_${lib} ${lib} REQUIRED)
  list(APPEND MOTL_ROSBAG_LIBRARIES ${MOTL_LIB_${lib}})
endforeach()
find_package(Boost REQUIRED COMPONENTS filesystem)
add_library(motl_rosbag STATIC src/ros_bag.cpp)
target_include_directories(motl_rosbag SYSTEM PRIVATE ${MOTL_ROSBAG_INCLUDE_DIR} ${MOTL_PLUGINLIB_INCLUDE_DIR}
  ${MOTL_CLASS_LOADER_INCLUDE_DIR} ${MOTL_RCPPUTILS_INCLUDE_DIR} ${MOTL_RCUTILS_INCLUDE_DIR}
  ${MOTL_AMENT_INDEX_INCLUDE_DIR})
target_link_libraries(motl_rosbag PUBLIC motl_core motl_drivers PRIVATE ${MOTL_ROSBAG_LIBRARIES} Boost::filesystem)
motl_warnings(motl_rosbag)
