# gears_module(NAME DEPS ...): a static library gears_NAME (alias gears::NAME) from every
# src/NAME/*.cpp, with the public headers in include/, strict warnings on our code only.
# EXCEPT f.cpp ... leaves those files of src/NAME out; PART_OF DIR SOURCES f.cpp ... builds a
# library of those files of src/DIR alone (a module split in two libraries, e.g. the hand's
# LibTorch half, so that programs which use none of it need not load LibTorch).
set(GEARS_MODULES "" CACHE INTERNAL "")

function(gears_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
endfunction()

function(gears_module name)
  cmake_parse_arguments(M "" "PART_OF" "DEPS;PRIVATE_DEPS;EXCEPT;SOURCES" ${ARGN})
  if(M_PART_OF)
    set(srcs ${M_SOURCES})
    list(TRANSFORM srcs PREPEND ${PROJECT_SOURCE_DIR}/src/${M_PART_OF}/)
  else()
    file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
    foreach(f ${M_EXCEPT})
      list(REMOVE_ITEM srcs ${PROJECT_SOURCE_DIR}/src/${name}/${f})
    endforeach()
  endif()
  if(NOT srcs)
    # A module whose sources are still to come: headers only, so dependants still configure.
    add_library(gears_${name} INTERFACE)
    target_include_directories(gears_${name} INTERFACE ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(gears_${name} INTERFACE ${M_DEPS})
  else()
    add_library(gears_${name} STATIC ${srcs})
    target_include_directories(gears_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include)
    target_link_libraries(gears_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
    gears_warnings(gears_${name})
  endif()
  add_library(gears::${name} ALIAS gears_${name})
  set(GEARS_MODULES ${GEARS_MODULES} gears_${name} CACHE INTERNAL "")
endfunction()

# gears_module_tests(NAME DEPS ...): one GoogleTest executable per module from
# tests/NAME/*_test.cpp, registered test by test with CTest.
function(gears_module_tests name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${name}/*_test.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(gears_${name}_tests ${srcs})
  target_link_libraries(gears_${name}_tests PRIVATE ${M_DEPS} GTest::gtest_main ${GEARS_MALLOC_LIB})
  target_include_directories(gears_${name}_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(gears_${name}_tests PRIVATE
    GEARS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GEARS_BINARY_DIR="${PROJECT_BINARY_DIR}"
    GEARS_CLI="$<TARGET_FILE:gears>")
  gears_warnings(gears_${name}_tests)
  gtest_discover_tests(gears_${name}_tests DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "GEARS_SHARED_DIR=${PROJECT_SOURCE_DIR}/../shared;OMP_WAIT_POLICY=PASSIVE")
endfunction()
