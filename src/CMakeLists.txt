# Layered modules: each may use only the ones listed before it.
add_subdirectory(util)
add_subdirectory(geometry)
add_subdirectory(camera)
add_subdirectory(target)
add_subdirectory(image)
add_subdirectory(calib)
add_subdirectory(detect)
add_subdirectory(robot)
add_subdirectory(handeye)
add_subdirectory(sim)
add_subdirectory(io)

# The whole library.
get_property(modules GLOBAL PROPERTY EYEINHAND_MODULES)
add_library(eyeinhand INTERFACE)
target_link_libraries(eyeinhand INTERFACE ${modules})
add_library(eyeinhand::eyeinhand ALIAS eyeinhand)
install(TARGETS eyeinhand EXPORT eyeinhandTargets)
