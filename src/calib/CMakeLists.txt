eyeinhand_add_module(calib DEPS camera geometry target)
