eyeinhand_add_module(io DEPS calib handeye image robot LIBS nlohmann_json::nlohmann_json yaml-cpp tinyxml2::tinyxml2)
