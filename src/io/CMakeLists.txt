gears_module(io DEPS gears::core nlohmann_json::nlohmann_json PRIVATE_DEPS TinyGLTF::TinyGLTF PkgConfig::LIBZIP assimp::assimp)
