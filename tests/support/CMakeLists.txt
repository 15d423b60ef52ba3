# Test support, not installed: readers of the plain-text data sets published with other tools
# (../shared/data), used by the golden tests only.
add_library(eyeinhand_test_support STATIC datasets.cc)
target_include_directories(eyeinhand_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(eyeinhand_test_support PUBLIC eyeinhand::eyeinhand)
target_compile_options(eyeinhand_test_support PRIVATE -Wall -Wextra)

add_executable(eyeinhand_test_support_test datasets_test.cc)
target_link_libraries(eyeinhand_test_support_test PRIVATE eyeinhand_test_support GTest::gtest GTest::gtest_main)
target_compile_definitions(eyeinhand_test_support_test PRIVATE
  EYEINHAND_SHARED_DATA_DIR="${EYEINHAND_SHARED_DATA_DIR}"
  EYEINHAND_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
gtest_discover_tests(eyeinhand_test_support_test DISCOVERY_TIMEOUT 60)
