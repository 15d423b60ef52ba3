cmake_minimum_required(VERSION 3.20)
project(eyeinhand VERSION 0.1.0 LANGUAGES CXX)

# eyeinhand: calibrate a camera carried by a robot arm, end to end (INRIA RR-0994 and beyond).
# Modules are layered (never include or link upward; docs/architecture.md):
#   util -> geometry -> camera -> target -> image -> calib -> detect | robot | handeye -> sim -> io -> apps
# Each module is a static library eyeinhand_<module>; `eyeinhand` (alias eyeinhand::eyeinhand) is the
# whole library.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EYEINHAND_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(EYEINHAND_BUILD_BENCHMARKS "Build the benchmarks (peers side by side when installed)" ON)
option(EYEINHAND_BUILD_PYTHON "Build the Python module (pybind11; skipped when not found)" ON)
option(EYEINHAND_BUILD_APPS "Build the eyeinhand command-line tool" ON)
set(EYEINHAND_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Public image and pose sets read by the tests (skipped when absent)")
# Sanitizer build (a separate build folder; scripts/sanitize.sh): AddressSanitizer +
# UndefinedBehaviorSanitizer on everything, any report fatal. With EYEINHAND_BUILD_FUZZERS (clang):
# libFuzzer coverage on the library and the harnesses of fuzz/.
option(EYEINHAND_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(EYEINHAND_BUILD_FUZZERS "Build the libFuzzer harnesses of fuzz/ (clang; implies EYEINHAND_SANITIZE)" OFF)
if(EYEINHAND_BUILD_FUZZERS)
  set(EYEINHAND_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(EYEINHAND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.2 REQUIRED)
find_package(PNG REQUIRED)
find_package(yaml-cpp REQUIRED)   # io: OpenCV/ROS/Kalibr YAML camera files
find_package(tinyxml2 REQUIRED)   # io: OpenCV/ViSP XML camera files
find_package(urdfdom REQUIRED)     # io: URDF robot descriptions

include(GNUInstallDirs)
include(cmake/EyeinhandModule.cmake)

if(EYEINHAND_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(src)

if(EYEINHAND_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps/demo)
  add_subdirectory(apps/report)
  add_subdirectory(apps/eyeinhand)
endif()

if(EYEINHAND_BUILD_PYTHON)
  # Debian's interpreter (with python3-numpy and python3-pytest) unless -DPython_EXECUTABLE=... is
  # given: a python3 earlier on PATH (pyenv, venv) may lack numpy.
  if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python for the eyeinhand module and its tests")
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python COMPONENTS Interpreter Development.Module QUIET)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND AND Python_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 not found: the Python module is not built")
  endif()
endif()

if(EYEINHAND_BUILD_TESTS)
  add_subdirectory(tests)
endif()

if(EYEINHAND_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(EYEINHAND_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: benchmarks are not built")
  endif()
endif()

# ---- install + CMake package config (find_package(eyeinhand)) ----
install(DIRECTORY include/eyeinhand DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT eyeinhandTargets NAMESPACE eyeinhand::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eyeinhand)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/eyeinhandConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/eyeinhandConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eyeinhand)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/eyeinhandConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eyeinhandConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/eyeinhandConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/eyeinhand)
