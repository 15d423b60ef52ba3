eyeinhand_add_module(image DEPS camera LIBS PNG::PNG)
