eyeinhand_add_module(handeye DEPS calib)
