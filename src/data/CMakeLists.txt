gears_module(data DEPS gears::core gears::io gears::geometry gears::hand_torch nlohmann_json::nlohmann_json)
