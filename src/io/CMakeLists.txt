eyeinhand_add_module(io DEPS calib handeye image robot LIBS nlohmann_json::nlohmann_json yaml-cpp tinyxml2::tinyxml2)
# URDF parser: used inside io's .cc files only (no public io header includes it).
target_link_libraries(eyeinhand_io PRIVATE urdfdom::urdfdom_model)
