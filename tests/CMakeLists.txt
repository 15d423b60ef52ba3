# Architecture check: no module includes a header of a module above it (see src/CMakeLists.txt).
add_test(NAME architecture.layering
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
if(EYEINHAND_BUILD_APPS)
  add_subdirectory(e2e)
endif()
