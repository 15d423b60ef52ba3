eyeinhand_add_module(detect DEPS calib image)
