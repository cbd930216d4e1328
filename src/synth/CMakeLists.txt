gears_module(synth DEPS gears::core gears::io gears::geometry gears::hand_torch gears::sensors gears::nn gears::data gears::train gears::eval)
