cmake_minimum_required(VERSION 3.20)
# C is enabled too: PCL's VTK config runs FindMPI for C (see build notes).
project(motl VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(MOTL_TOP_LEVEL ON)
else()
  set(MOTL_TOP_LEVEL OFF)
endif()
option(MOTL_BUILD_TESTS "Build MOTL's tests" ${MOTL_TOP_LEVEL})
option(MOTL_BUILD_TOOLS "Build the motl command-line tool" ${MOTL_TOP_LEVEL})
option(MOTL_SANITIZE_THREAD "Build the ThreadSanitizer variant of the queue test" ${MOTL_TOP_LEVEL})

find_program(MOTL_CCACHE ccache)
if(MOTL_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${MOTL_CCACHE})
endif()

# One warnings policy for every target of ours.
function(motl_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wnon-virtual-dtor)
endfunction()

# Install where the systemd unit and the Debian package expect MOTL (/usr/bin, /etc/motl,
# /usr/lib/systemd/system) unless a prefix is given; GNUInstallDirs then puts sysconfdir in /etc.
if(CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT)
  set(CMAKE_INSTALL_PREFIX /usr CACHE PATH "Install prefix" FORCE)
endif()
include(GNUInstallDirs)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
pkg_check_modules(PCAP REQUIRED IMPORTED_TARGET libpcap)
# PCL only inside a few core/ .cpp files (the clustering oracle); its headers are slow to compile.
find_package(PCL 1.12 REQUIRED COMPONENTS common search kdtree segmentation)
# OpenNI2 (the Xtion): only motl_xtion and the programs that read the camera link it. Not under
# the prefix OPENNI2: PCL's configuration links OpenNI2 into every PCL user when it finds
# OPENNI2_* set (also from the cache of an earlier configure).
pkg_check_modules(MOTL_OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
include(cmake/openni2_runtime.cmake)
include(cmake/embed.cmake)
# libsvm ships neither a CMake config nor a pkg-config file.
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)
add_library(motl_libsvm INTERFACE IMPORTED)
target_include_directories(motl_libsvm INTERFACE ${LIBSVM_INCLUDE_DIR})
target_link_libraries(motl_libsvm INTERFACE ${LIBSVM_LIBRARY})

add_subdirectory(core)
add_subdirectory(drivers)
add_subdirectory(daemon)
if(MOTL_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
include(cmake/packaging.cmake)
if(MOTL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
