# polyMesher: inside-out polyhedral mesher writing OpenFOAM polyMesh.
cmake_minimum_required(VERSION 3.24)
# The version is written once, in core/Version.hpp.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/libpolyMesher/core/Version.hpp versionLine
     REGEX "polyMesherVersionString = \"[0-9.]+\"")
string(REGEX MATCH "[0-9]+\\.[0-9]+\\.[0-9]+" PM_VERSION "${versionLine}")
project(polyMesher VERSION ${PM_VERSION} LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

option(POLYMESHER_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(POLYMESHER_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(POLYMESHER_TESTS "Build the tests" ON)

add_compile_options(-Wall -Wextra)
if(POLYMESHER_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(POLYMESHER_FUZZ)
  # Instrument the whole library so the fuzzers see coverage inside it.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  set(POLYMESHER_TESTS OFF CACHE BOOL "" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(Threads REQUIRED)

include(cmake/polyMesherModule.cmake)

add_subdirectory(libpolyMesher)
if(NOT POLYMESHER_FUZZ)
  add_subdirectory(utilities)
  add_subdirectory(bench)
endif()

if(POLYMESHER_TESTS OR POLYMESHER_FUZZ)
  enable_testing()
  add_subdirectory(tests)
endif()
