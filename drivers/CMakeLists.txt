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
