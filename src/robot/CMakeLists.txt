eyeinhand_add_module(robot DEPS camera geometry)
