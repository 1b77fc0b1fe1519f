# The Debian package (CPack DEB): `cpack -G DEB` in a build directory, or tools/build-deb.sh.
# It holds motld, motl, the systemd unit, the sysctl drop-in, the default configuration in
# /etc/motl (a conffile: an edited configuration survives upgrades) and the scenes.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME motl)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "People tracking and online 3D-LiDAR human classifier learning daemon (VLP-16, Hokuyo, Xtion)")
set(CPACK_PACKAGE_CONTACT "MOTL maintainers")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Library dependencies from the binaries themselves (dpkg-shlibdeps, part of dpkg-dev).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${PROJECT_SOURCE_DIR}/systemd/debian/conffiles
    ${PROJECT_SOURCE_DIR}/systemd/debian/postinst
    ${PROJECT_SOURCE_DIR}/systemd/debian/prerm
    ${PROJECT_SOURCE_DIR}/systemd/debian/postrm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
# The simulated Xtion's OpenNI2 driver, where Debian's libOpenNI2 looks for drivers (lib*.so.0);
# it lists a device only for a process that names a simulator socket (MOTL_SIM_XTION_SOCKET).
if(TARGET motl_sim_xtion_openni2)
  install(TARGETS motl_sim_xtion_openni2 LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/OpenNI2/Drivers)
endif()
include(CPack)
