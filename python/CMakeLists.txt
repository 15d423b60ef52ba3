# Python bindings (pybind11): the module `eyeinhand` in <build>/python, installed by cmake --install
# into EYEINHAND_PYTHON_INSTALL_DIR (docs/python.md). The pytest suite is one ctest test.
pybind11_add_module(eyeinhand_python eyeinhand_python.cc)
set_target_properties(eyeinhand_python PROPERTIES OUTPUT_NAME eyeinhand
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(eyeinhand_python PRIVATE eyeinhand::eyeinhand)
target_compile_options(eyeinhand_python PRIVATE -Wall -Wextra)

set(python_version "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}")
set(EYEINHAND_PYTHON_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/python${python_version}/dist-packages"
    CACHE STRING "Where cmake --install puts the eyeinhand Python module (relative to the prefix)")
install(TARGETS eyeinhand_python LIBRARY DESTINATION ${EYEINHAND_PYTHON_INSTALL_DIR})

if(EYEINHAND_BUILD_TESTS)
  add_test(NAME python.pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests
                   --doctest-glob=python.md ${PROJECT_SOURCE_DIR}/docs/python.md
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;EYEINHAND_SHARED_DATA_DIR=${EYEINHAND_SHARED_DATA_DIR};EYEINHAND_CLI=$<TARGET_FILE:eyeinhand_cli>"
    TIMEOUT 300)
endif()
