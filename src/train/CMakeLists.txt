gears_module(train DEPS gears::nn gears::data gears::sensors gears::hand_torch)
