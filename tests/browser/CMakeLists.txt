# The HTML report in headless Chromium (label `browser`; skipped, not failed, without Chromium).
add_executable(eyeinhand_browser_test report_browser_test.cc)
target_link_libraries(eyeinhand_browser_test PRIVATE eyeinhand::eyeinhand GTest::gtest GTest::gtest_main)
target_compile_definitions(eyeinhand_browser_test PRIVATE EYEINHAND_CLI="$<TARGET_FILE:eyeinhand_cli>")
add_dependencies(eyeinhand_browser_test eyeinhand_cli)
gtest_discover_tests(eyeinhand_browser_test
                     PROPERTIES LABELS browser TIMEOUT 600 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]"
                     DISCOVERY_TIMEOUT 60)
