gears_module(hand DEPS gears::core gears::io gears::geometry ${TORCH_LIBRARIES} PRIVATE_DEPS meshoptimizer::meshoptimizer)
