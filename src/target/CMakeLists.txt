eyeinhand_add_module(target DEPS camera geometry)
