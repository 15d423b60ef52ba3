# A program against the installed library:
#   cmake --install build --prefix /tmp/eih && cmake -S examples/find_package -B /tmp/ex \
#     -DCMAKE_PREFIX_PATH=/tmp/eih && cmake --build /tmp/ex && /tmp/ex/calibrate_example
cmake_minimum_required(VERSION 3.20)
project(eyeinhand_example LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(eyeinhand 0.1 REQUIRED)
add_executable(calibrate_example main.cc)
target_link_libraries(calibrate_example PRIVATE eyeinhand::eyeinhand)
