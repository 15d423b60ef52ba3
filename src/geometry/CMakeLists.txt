eyeinhand_add_module(geometry DEPS util)
