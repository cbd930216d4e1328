# Programs that use gears as a library (README, "From C++"). In your own project:
#   add_subdirectory(path/to/gears)            # GEARS_BUILD_TESTS / _BENCH OFF to build less
#   target_link_libraries(my_program PRIVATE gears::gears)
foreach(example synthesize_task stream_task)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE gears::gears ${GEARS_MALLOC_LIB})
  gears_warnings(${example})
endforeach()
