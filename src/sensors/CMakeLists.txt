gears_module(sensors DEPS gears::core gears::geometry)
