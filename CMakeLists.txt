cmake_minimum_required(VERSION 3.18)
project(gears VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GEARS_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GEARS_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(GEARS_BUILD_EXAMPLES "Build the C++ examples (examples/cpp: gears as a library)" ON)
option(GEARS_USE_TCMALLOC "Link tcmalloc into executables (DESIGN §7: the allocator decides speed)" ON)

find_program(GEARS_CCACHE ccache)
if(GEARS_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GEARS_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GearsModule)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(meshoptimizer REQUIRED)
# libzip-config.cmake names tools from another package (zipcmp); pkg-config needs only the library.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(Torch REQUIRED)
# Added to another project (add_subdirectory, README "From C++"): the dependencies' imported
# targets become global, since gears' targets name them (Torch's even in generator expressions
# that the other project's programs evaluate) and imported targets are seen in this folder only.
if(NOT CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  get_directory_property(gears_imported IMPORTED_TARGETS)
  foreach(t ${gears_imported})
    get_target_property(global ${t} IMPORTED_GLOBAL)
    if(NOT global)
      set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
    endif()
  endforeach()
endif()

set(GEARS_MALLOC_LIB "")
if(GEARS_USE_TCMALLOC)
  find_library(GEARS_TCMALLOC NAMES tcmalloc_minimal)
  if(GEARS_TCMALLOC)
    set(GEARS_MALLOC_LIB ${GEARS_TCMALLOC})
  else()
    message(WARNING "tcmalloc not found: executables use glibc malloc (several times slower for LibTorch)")
  endif()
endif()

# Modules, lowest first (DESIGN §2); a module links only those above it.
add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/geometry)
add_subdirectory(src/hand)
foreach(m sensors nn data train eval synth)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${m}/CMakeLists.txt)
    add_subdirectory(src/${m})
  endif()
endforeach()

add_library(gears_all INTERFACE)
target_link_libraries(gears_all INTERFACE ${GEARS_MODULES})
add_library(gears::gears ALIAS gears_all)

add_subdirectory(apps/gears)
if(GEARS_BUILD_EXAMPLES)
  add_subdirectory(examples/cpp)
endif()

if(GEARS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEARS_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# `cmake --install build --prefix DIR`: DIR/bin/gears (with gears-main and gears-light beside it)
# finds what it reads in DIR/share/gears, where core/paths.cpp and the viewer look when the
# source tree is not there: the assets (open hands, shipped model, demo grasp), the configs
# `gears train --config NAME` looks up, and the built viewer with the scripts and the one npm
# package `gears render` runs (scripts/setup-viewer builds them first).
install(TARGETS gears gears_main gears_light RUNTIME DESTINATION bin)
install(DIRECTORY assets/ DESTINATION share/gears/assets)
install(DIRECTORY configs/ DESTINATION share/gears/configs)
install(DIRECTORY viewer/dist viewer/scripts DESTINATION share/gears/viewer OPTIONAL)
install(DIRECTORY viewer/node_modules/playwright-core DESTINATION share/gears/viewer/node_modules
        OPTIONAL)
