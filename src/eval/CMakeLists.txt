gears_module(eval DEPS gears::core gears::geometry gears::sensors gears::hand gears::nn gears::data)
