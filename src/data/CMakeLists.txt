gears_module(data DEPS gears::core gears::io gears::geometry gears::hand nlohmann_json::nlohmann_json)
