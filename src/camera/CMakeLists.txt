eyeinhand_add_module(camera DEPS geometry)
