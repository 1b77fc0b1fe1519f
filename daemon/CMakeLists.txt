# motl_daemon: wiring, threads, queues, configuration (yaml-cpp), logging (spdlog), status, outputs.
# The live view's page is compiled in (cmake/embed.cmake): motld serves it without files.
motl_embed(${CMAKE_CURRENT_SOURCE_DIR}/web/view.html ${CMAKE_CURRENT_BINARY_DIR}/view_page.cpp view_page_html)
add_library(motl_daemon STATIC
  ${CMAKE_CURRENT_BINARY_DIR}/view_page.cpp
  src/live_view.cpp
  src/log_format.cpp
  src/config.cpp
  src/daemon.cpp
  src/sd_notify.cpp
  src/status_report.cpp
  src/status_server.cpp
  src/metrics.cpp
  src/http_request.cpp
  src/vlp16_pipeline.cpp
  src/model_store.cpp
  src/learner_thread.cpp
  src/training_process.cpp
  src/health.cpp
  src/latency_recorder.cpp
  src/json_sender.cpp
  src/perception_stages.cpp
  src/perception_config.cpp
  src/perception_pipeline.cpp
  src/leg_model_file.cpp
  src/test_hooks.cpp
  src/sensor_status.cpp
)
target_include_directories(motl_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(motl_daemon PUBLIC motl_core motl_drivers motl_xtion spdlog::spdlog PRIVATE yaml-cpp Boost::boost Threads::Threads nlohmann_json::nlohmann_json)
motl_warnings(motl_daemon)
include(GNUInstallDirs)
set_source_files_properties(src/leg_model_file.cpp PROPERTIES COMPILE_DEFINITIONS
  "MOTL_INSTALLED_LEGS_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/motl/legs\";MOTL_SOURCE_LEGS_DIR=\"${PROJECT_SOURCE_DIR}/config/legs\";MOTL_INSTALLED_UPPER_BODY_DIR=\"${CMAKE_INSTALL_FULL_DATADIR}/motl/upper_body\";MOTL_SOURCE_UPPER_BODY_DIR=\"${PROJECT_SOURCE_DIR}/config/upper_body\"")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/config/legs ${PROJECT_SOURCE_DIR}/config/upper_body
        DESTINATION ${CMAKE_INSTALL_DATADIR}/motl)

# motl-train: the learner's training process (training_process.hpp), started by motld with
# posix_spawn. Installed in libexec/motl; motld finds it there relative to its own bin/, or in
# the build tree it was built in.
add_executable(motl-train src/motl_train_main.cpp)
target_link_libraries(motl-train PRIVATE motl_core CLI11::CLI11)
target_include_directories(motl-train PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
motl_warnings(motl-train)
install(TARGETS motl-train RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/motl)
add_dependencies(motl_daemon motl-train)
file(RELATIVE_PATH MOTL_TRAINER_FROM_BINDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBEXECDIR}/motl)
set_source_files_properties(src/training_process.cpp PROPERTIES COMPILE_DEFINITIONS
  "MOTL_TRAINER_FROM_BINDIR=\"${MOTL_TRAINER_FROM_BINDIR}\";MOTL_BUILD_TRAINER=\"$<TARGET_FILE:motl-train>\";MOTL_INSTALLED_TRAINER=\"${CMAKE_INSTALL_FULL_LIBEXECDIR}/motl/motl-train\"")

add_executable(motld src/motld_main.cpp)
target_link_libraries(motld PRIVATE motl_daemon CLI11::CLI11)
motl_use_openni2(motld)
target_compile_definitions(motld PRIVATE MOTL_VERSION="${PROJECT_VERSION}")
motl_warnings(motld)

include(GNUInstallDirs)
install(TARGETS motld RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The configuration goes to ${sysconfdir}/motl (/etc/motl for the default /usr prefix), which is
# systemd's $CONFIGURATION_DIRECTORY for ConfigurationDirectory=motl. The unit names
# /usr/bin/motld and /etc/motl; another prefix gets a copy of the unit with its own paths.
install(FILES ${PROJECT_SOURCE_DIR}/config/motld.yaml DESTINATION ${CMAKE_INSTALL_FULL_SYSCONFDIR}/motl)
file(READ ${PROJECT_SOURCE_DIR}/systemd/motld.service MOTL_UNIT)
string(REPLACE "/usr/bin/motld" "${CMAKE_INSTALL_FULL_BINDIR}/motld" MOTL_UNIT "${MOTL_UNIT}")
if(NOT CMAKE_INSTALL_FULL_SYSCONFDIR STREQUAL "/etc")
  string(REPLACE "\${CONFIGURATION_DIRECTORY}/motld.yaml" "${CMAKE_INSTALL_FULL_SYSCONFDIR}/motl/motld.yaml"
         MOTL_UNIT "${MOTL_UNIT}")
endif()
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/motld.service CONTENT "${MOTL_UNIT}")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/motld.service DESTINATION lib/systemd/system)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/90-motl-udp.conf DESTINATION lib/sysctl.d)
install(FILES ${PROJECT_SOURCE_DIR}/systemd/90-motl-cdc-acm.conf DESTINATION lib/modules-load.d RENAME motl.conf)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
