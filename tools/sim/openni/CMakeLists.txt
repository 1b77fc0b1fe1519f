# The OpenNI2 driver plugin of the simulated Xtion: libMotlSimXtion.so.0, loaded by libOpenNI2
# from its drivers directory (Debian matches drivers as lib*.so.0). Built against Debian's
# Driver/OniDriverAPI.h only: it links neither libOpenNI2 nor any MOTL library (the wire format
# is the header-only motl/sim/xtion_wire.hpp). The build tree puts it into the OpenNI2 runtime of
# cmake/openni2_runtime.cmake; the package installs it into the system's drivers directory.
add_library(motl_sim_xtion_openni2 MODULE
  sim_socket.cpp
  sim_device.cpp
  sim_driver.cpp
)
set_target_properties(motl_sim_xtion_openni2 PROPERTIES
  PREFIX "lib"
  OUTPUT_NAME "MotlSimXtion"
  SUFFIX ".so.0"
  LIBRARY_OUTPUT_DIRECTORY ${MOTL_OPENNI2_DRIVERS_DIR}
  # Only the oniDriver* entry points (ONI_C_API_EXPORT = visibility default) are exported.
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(motl_sim_xtion_openni2 SYSTEM PRIVATE ${MOTL_OPENNI2_INCLUDE_DIRS})
target_include_directories(motl_sim_xtion_openni2 PRIVATE ${PROJECT_SOURCE_DIR}/tools/sim/include)
target_link_libraries(motl_sim_xtion_openni2 PRIVATE Threads::Threads)
target_link_options(motl_sim_xtion_openni2 PRIVATE -Wl,--no-undefined)
motl_warnings(motl_sim_xtion_openni2)
