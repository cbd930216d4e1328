gears_module(eval DEPS gears::core gears::geometry gears::sensors gears::hand_torch gears::nn gears::data)
