eyeinhand_add_module(image DEPS camera geometry target LIBS PNG::PNG)
