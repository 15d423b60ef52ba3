# CLI end-to-end tests: every *_e2e_test.cc here runs the built `eyeinhand` binary on synthetic
# scenes through cli_runner.h and checks exit codes, stdout/stderr and output files.
file(GLOB e2e_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_e2e_test.cc)
file(GLOB e2e_slow_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_e2e_slowtest.cc)
foreach(kind IN ITEMS test slowtest)
  if(kind STREQUAL "test")
    set(files ${e2e_sources})
  else()
    set(files ${e2e_slow_sources})
  endif()
  if(NOT files)
    continue()
  endif()
  add_executable(eyeinhand_e2e_${kind} ${files})
  target_link_libraries(eyeinhand_e2e_${kind} PRIVATE eyeinhand::eyeinhand eyeinhand_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(eyeinhand_e2e_${kind} PRIVATE
    EYEINHAND_CLI="$<TARGET_FILE:eyeinhand_cli>"
    EYEINHAND_SHARED_DATA_DIR="${EYEINHAND_SHARED_DATA_DIR}"
    EYEINHAND_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  add_dependencies(eyeinhand_e2e_${kind} eyeinhand_cli)
  if(kind STREQUAL "slowtest")
    gtest_discover_tests(eyeinhand_e2e_${kind} PROPERTIES LABELS "e2e;slow" DISCOVERY_TIMEOUT 60)
  else()
    gtest_discover_tests(eyeinhand_e2e_${kind} PROPERTIES LABELS e2e DISCOVERY_TIMEOUT 60)
  endif()
endforeach()
