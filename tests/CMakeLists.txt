find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

set(MOTL_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# motl_test(NAME name LABELS label... SOURCES file... [LIBS lib...])
function(motl_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "LABELS;SOURCES;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE ${T_LIBS} GTest::gtest_main Threads::Threads)
  target_compile_definitions(${T_NAME} PRIVATE
    MOTL_TEST_DATA_DIR="${MOTL_TEST_DATA_DIR}"
    MOTL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  motl_warnings(${T_NAME})
  add_test(NAME ${T_NAME} COMMAND ${T_NAME})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
endfunction()

# Unit tests, one executable per module area.
# (entries are added below as modules land)
