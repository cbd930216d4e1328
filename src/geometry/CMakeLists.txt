gears_module(geometry DEPS gears::core gears::io PRIVATE_DEPS nanoflann::nanoflann embree)
