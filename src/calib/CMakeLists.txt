eyeinhand_add_module(calib DEPS image)
