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
