eyeinhand_add_module(io DEPS sim LIBS nlohmann_json::nlohmann_json)
