gears_module(nn DEPS gears::core gears::io gears::sensors gears::hand_torch nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})
