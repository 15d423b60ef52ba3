# Architecture check: no module includes a header of a module above it (see src/CMakeLists.txt).
add_test(NAME architecture.layering
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.cmake)
add_subdirectory(support)
if(EYEINHAND_BUILD_APPS)
  add_subdirectory(e2e)
  add_subdirectory(browser)
endif()

# find_package(eyeinhand) from an installed tree (examples/find_package).
add_test(NAME architecture.install_find_package
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -DBUILD=${PROJECT_BINARY_DIR}
                 -DWORK=${PROJECT_BINARY_DIR}/install-check -P ${CMAKE_CURRENT_SOURCE_DIR}/check_install.cmake)
set_tests_properties(architecture.install_find_package PROPERTIES TIMEOUT 600)

# Camera files read by OpenCV itself (only when the peer is installed).
find_package(OpenCV 4 QUIET COMPONENTS core calib3d)
if(OpenCV_FOUND)
  add_subdirectory(opencv)
else()
  message(STATUS "OpenCV not found: the OpenCV camera-file cross-check is not built")
endif()

# The fuzz campaign's closure of a harness (scripts/fuzz_closure.py) on a small tree compiled as the
# fuzz build compiles (needs clang and binutils; skipped without clang).
find_program(EYEINHAND_CLANGXX NAMES clang++ clang++-14)
find_program(EYEINHAND_READELF readelf)
if(EYEINHAND_CLANGXX AND EYEINHAND_READELF AND EXISTS /usr/bin/python3)
  add_test(NAME tools.fuzz_closure
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/fuzz_closure_test.py ${EYEINHAND_CLANGXX})
else()
  message(STATUS "clang++ or readelf not found: the fuzz-closure test is not built")
endif()
