# Cross-checks against OpenCV 4 (a peer, never a dependency of the library): built only when
# OpenCV is found (scripts/install-deps.sh --peers).
add_executable(eyeinhand_opencv_interop_test opencv_camera_file_test.cc)
target_link_libraries(eyeinhand_opencv_interop_test PRIVATE eyeinhand::eyeinhand eyeinhand_test_support ${OpenCV_LIBS}
                      GTest::gtest GTest::gtest_main)
target_compile_definitions(eyeinhand_opencv_interop_test PRIVATE
  EYEINHAND_SHARED_DATA_DIR="${EYEINHAND_SHARED_DATA_DIR}")
gtest_discover_tests(eyeinhand_opencv_interop_test DISCOVERY_TIMEOUT 60)
