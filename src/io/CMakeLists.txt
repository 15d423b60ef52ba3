eyeinhand_add_module(io DEPS calib handeye image robot LIBS nlohmann_json::nlohmann_json)
