eyeinhand_add_module(io DEPS sim LIBS nlohmann_json::nlohmann_json)
# URDF and YAML parsers: used inside io's .cc files only (no public io header includes them).
target_link_libraries(eyeinhand_io PRIVATE urdfdom::urdfdom_model yaml-cpp)
