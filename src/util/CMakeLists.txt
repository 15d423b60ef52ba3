eyeinhand_add_module(util)
