file(GLOB cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cc)
add_executable(eyeinhand_cli main.cc cli_util.cc output_guard.cc progress_line.cc ${cmd_sources})
set_target_properties(eyeinhand_cli PROPERTIES OUTPUT_NAME eyeinhand
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(eyeinhand_cli PRIVATE eyeinhand::eyeinhand eyeinhand_demo eyeinhand_report CLI11::CLI11)
target_compile_options(eyeinhand_cli PRIVATE -Wall -Wextra)
install(TARGETS eyeinhand_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
