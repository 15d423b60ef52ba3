eyeinhand_add_module(io DEPS sim LIBS nlohmann_json::nlohmann_json yaml-cpp tinyxml2::tinyxml2)
