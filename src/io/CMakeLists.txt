gears_module(io DEPS gears::core nlohmann_json::nlohmann_json PRIVATE_DEPS PkgConfig::LIBZIP assimp::assimp TinyGLTF::TinyGLTF)
