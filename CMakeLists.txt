cmake_minimum_required(VERSION 3.22)
project(roverkit VERSION 0.1.0 LANGUAGES CXX)

# Keep the user's build type; default only when none was given (style.md, practice 14).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ROVERKIT_WERROR "Treat warnings as errors (CI sets this)" OFF)
set(ROVERKIT_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
option(ROVERKIT_BUILD_TESTS "Build unit, CLI and golden tests" ON)
option(ROVERKIT_BUILD_BENCH "Build benchmarks" ON)
option(ROVERKIT_BUILD_PCL_ANCHORS "build benchmarks that link PCL's registration (slow to compile)" OFF)
option(ROVERKIT_FUZZ "Build libFuzzer targets only (needs clang)" OFF)
set(ROVERKIT_SHARED_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" CACHE PATH
    "The shared public test data (../shared/data beside the project)")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(RoverkitHelpers)
include(RoverkitDependencies)

if(ROVERKIT_SANITIZE)
  add_compile_options(-fsanitize=${ROVERKIT_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${ROVERKIT_SANITIZE})
endif()

add_subdirectory(lib)

if(ROVERKIT_FUZZ)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(apps)

if(ROVERKIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
