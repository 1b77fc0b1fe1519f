# The build tree's own OpenNI2 runtime, so that programs run from the build tree load MOTL's
# simulated-Xtion driver without installing anything and without LD_LIBRARY_PATH.
#
# libOpenNI2 scans exactly one drivers directory, found relative to the directory of the loaded
# libOpenNI2 itself ("OpenNI2/Drivers"; Debian's /etc/openni2/OpenNI.ini leaves Repository unset,
# and there is no environment override). So the build tree gets a copy of Debian's library whose
# drivers directory is ours (unless an OpenNI.ini names an absolute Repository, which wins):
#
#   ${PROJECT_BINARY_DIR}/openni2/libOpenNI2.so.0                  copy of the system library
#   ${PROJECT_BINARY_DIR}/openni2/OpenNI2/Drivers/libMotlSimXtion.so.0   the plugin (tools/sim/openni)
#   ${PROJECT_BINARY_DIR}/openni2/OpenNI2/Drivers/libOniFile.so.0  -> the system's (.oni playback)
#
# motl_use_openni2(target) links a program to OpenNI2 and gives it a BUILD_RPATH to that copy.
# Installed programs have no such RPATH: they load the system library, which scans the system
# drivers directory, where the package installs the plugin (cmake/packaging.cmake).
#
# Expects pkg_check_modules(MOTL_OPENNI2 REQUIRED IMPORTED_TARGET libopenni2) before it.

# libopenni2.pc says libdir=/usr/lib while Debian ships the library in the multiarch directory;
# CMake resolved the pkg-config link line (-L${libdir} -lOpenNI2) to the file it found, so the
# library's real location comes from that.
set(MOTL_OPENNI2_LIBRARY "")
foreach(lib IN LISTS MOTL_OPENNI2_LINK_LIBRARIES)
  if(lib MATCHES "OpenNI2")
    set(MOTL_OPENNI2_LIBRARY ${lib})
  endif()
endforeach()
if(NOT MOTL_OPENNI2_LIBRARY)
  find_library(MOTL_OPENNI2_LIBRARY OpenNI2 HINTS ${MOTL_OPENNI2_LIBDIR} ${MOTL_OPENNI2_LIBRARY_DIRS} REQUIRED)
endif()
get_filename_component(MOTL_OPENNI2_SYSTEM_LIBRARY "${MOTL_OPENNI2_LIBRARY}" REALPATH)  # the .so.0 file
get_filename_component(MOTL_OPENNI2_SYSTEM_DIR "${MOTL_OPENNI2_SYSTEM_LIBRARY}" DIRECTORY)
set(MOTL_OPENNI2_SYSTEM_ONIFILE "${MOTL_OPENNI2_SYSTEM_DIR}/OpenNI2/Drivers/libOniFile.so.0")
if(NOT EXISTS "${MOTL_OPENNI2_SYSTEM_ONIFILE}")
  message(FATAL_ERROR "OpenNI2's file driver is not at ${MOTL_OPENNI2_SYSTEM_ONIFILE} (libopenni2-0 installed?)")
endif()

set(MOTL_OPENNI2_RUNTIME_DIR ${PROJECT_BINARY_DIR}/openni2)
set(MOTL_OPENNI2_DRIVERS_DIR ${MOTL_OPENNI2_RUNTIME_DIR}/OpenNI2/Drivers)

set(MOTL_OPENNI2_RUNTIME_STAMP ${MOTL_OPENNI2_RUNTIME_DIR}/runtime.stamp)
add_custom_command(
  OUTPUT ${MOTL_OPENNI2_RUNTIME_STAMP}
  BYPRODUCTS ${MOTL_OPENNI2_RUNTIME_DIR}/libOpenNI2.so.0 ${MOTL_OPENNI2_DRIVERS_DIR}/libOniFile.so.0
  COMMAND ${CMAKE_COMMAND} -E make_directory ${MOTL_OPENNI2_DRIVERS_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${MOTL_OPENNI2_SYSTEM_LIBRARY}
          ${MOTL_OPENNI2_RUNTIME_DIR}/libOpenNI2.so.0
  COMMAND ${CMAKE_COMMAND} -E create_symlink ${MOTL_OPENNI2_SYSTEM_ONIFILE} ${MOTL_OPENNI2_DRIVERS_DIR}/libOniFile.so.0
  COMMAND ${CMAKE_COMMAND} -E touch ${MOTL_OPENNI2_RUNTIME_STAMP}
  DEPENDS ${MOTL_OPENNI2_SYSTEM_LIBRARY} ${MOTL_OPENNI2_SYSTEM_ONIFILE}
  COMMENT "OpenNI2 runtime of the build tree in ${MOTL_OPENNI2_RUNTIME_DIR}"
  VERBATIM)
add_custom_target(motl_openni2_runtime DEPENDS ${MOTL_OPENNI2_RUNTIME_STAMP})

# Links `target` (an executable) to OpenNI2 and makes it load the build tree's runtime, with the
# simulated Xtion's driver in it when the tools (and so the plugin) are built.
function(motl_use_openni2 target)
  target_link_libraries(${target} PRIVATE PkgConfig::MOTL_OPENNI2)
  set_property(TARGET ${target} APPEND PROPERTY BUILD_RPATH ${MOTL_OPENNI2_RUNTIME_DIR})
  add_dependencies(${target} motl_openni2_runtime)
  if(TARGET motl_sim_xtion_openni2)
    add_dependencies(${target} motl_sim_xtion_openni2)
  endif()
endfunction()
