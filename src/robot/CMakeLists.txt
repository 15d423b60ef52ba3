eyeinhand_add_module(robot DEPS calib)
