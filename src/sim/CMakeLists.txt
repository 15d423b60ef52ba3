eyeinhand_add_module(sim DEPS robot handeye calib)
