eyeinhand_add_module(handeye DEPS camera geometry target)
