gears_module(nn DEPS gears::core gears::io nlohmann_json::nlohmann_json ${TORCH_LIBRARIES})
