# The HTML report of the CLI (docs/report.md): formatting only, above the library (it links
# eyeinhand::eyeinhand for the JSON readers and the camera model of the distortion field).
add_library(eyeinhand_report STATIC html_report.cc svg_plot.cc)
target_include_directories(eyeinhand_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(eyeinhand_report PUBLIC eyeinhand::eyeinhand)
target_compile_options(eyeinhand_report PRIVATE -Wall -Wextra)

if(EYEINHAND_BUILD_TESTS)
  add_executable(eyeinhand_report_test html_report_test.cc)
  target_link_libraries(eyeinhand_report_test PRIVATE eyeinhand_report eyeinhand_demo GTest::gtest GTest::gtest_main)
  gtest_discover_tests(eyeinhand_report_test DISCOVERY_TIMEOUT 60)
endif()
