# The demo of the CLI (`eyeinhand demo`, docs/demo.md): an orchestration of the library on a
# simulated cell with its tolerances and summary rows, above the library (apps/), one file per stage.
add_library(eyeinhand_demo STATIC demo.cc demo_zeros.cc demo_camera.cc demo_handeye.cc demo_validation.cc)
target_include_directories(eyeinhand_demo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(eyeinhand_demo PUBLIC eyeinhand::eyeinhand)
target_compile_options(eyeinhand_demo PRIVATE -Wall -Wextra)

if(EYEINHAND_BUILD_TESTS)
  add_executable(eyeinhand_demo_test demo_test.cc)
  target_link_libraries(eyeinhand_demo_test PRIVATE eyeinhand_demo GTest::gtest GTest::gtest_main)
  gtest_discover_tests(eyeinhand_demo_test DISCOVERY_TIMEOUT 60)
endif()
