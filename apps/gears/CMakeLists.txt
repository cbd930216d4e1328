# gears-main is the command line program; gears, what users run, is a small launcher that sets
# the thread pools' environment and starts it (launcher/gears_launcher.cpp says why).
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gears_main ${app_srcs})
set_target_properties(gears_main PROPERTIES OUTPUT_NAME gears-main)
target_link_libraries(gears_main PRIVATE gears::gears CLI11::CLI11 ${GEARS_MALLOC_LIB})
gears_warnings(gears_main)

add_executable(gears launcher/gears_launcher.cpp)
target_link_libraries(gears PRIVATE gears::core)
gears_warnings(gears)
add_dependencies(gears gears_main)
