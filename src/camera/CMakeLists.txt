eyeinhand_add_module(camera DEPS util)
