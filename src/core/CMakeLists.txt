gears_module(core DEPS Eigen3::Eigen spdlog::spdlog Threads::Threads)
target_compile_definitions(gears_core PRIVATE GEARS_SOURCE_ASSETS="${PROJECT_SOURCE_DIR}/assets")
