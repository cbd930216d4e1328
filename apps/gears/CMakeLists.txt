file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gears ${app_srcs})
target_link_libraries(gears PRIVATE gears::gears CLI11::CLI11 ${GEARS_MALLOC_LIB})
gears_warnings(gears)
