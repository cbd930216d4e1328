# gears-main is the command line program; gears, what users run, is a small launcher that sets
# the thread pools' environment and starts it (launcher/gears_launcher.cpp says why).
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gears_main ${app_srcs})
set_target_properties(gears_main PROPERTIES OUTPUT_NAME gears-main)
target_link_libraries(gears_main PRIVATE gears::gears CLI11::CLI11 ${GEARS_MALLOC_LIB})
gears_warnings(gears_main)

# gears-light: the commands that need no LibTorch (launcher/program_for.hpp lists them), the same
# sources as in gears-main. It links the hand module's Eigen half alone (src/hand/CMakeLists.txt),
# so it starts in milliseconds: gears-main loads LibTorch first, about a second.
set(light_srcs main.cpp commands.cpp export.cpp info.cpp render.cpp task.cpp view.cpp hand.cpp
    hand_make.cpp hand_pose.cpp)
list(TRANSFORM light_srcs PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
add_executable(gears_light ${light_srcs})
set_target_properties(gears_light PROPERTIES OUTPUT_NAME gears-light)
target_link_libraries(gears_light PRIVATE gears::io gears::geometry gears::hand CLI11::CLI11)
gears_warnings(gears_light)

# The launcher prints `gears --help` itself, from gears-main's help embedded at build time.
set(top_level_help ${CMAKE_CURRENT_BINARY_DIR}/generated/top_level_help.inc)
add_custom_command(
  OUTPUT ${top_level_help}
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:gears_main> -DOUTPUT=${top_level_help} -P
          ${CMAKE_CURRENT_SOURCE_DIR}/launcher/embed_help.cmake
  DEPENDS gears_main ${CMAKE_CURRENT_SOURCE_DIR}/launcher/embed_help.cmake
  COMMENT "Embedding gears-main --help in the gears launcher")
add_executable(gears launcher/gears_launcher.cpp ${top_level_help})
target_include_directories(gears PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(gears PRIVATE gears::core)
gears_warnings(gears)
add_dependencies(gears gears_main gears_light)
