cmake_minimum_required(VERSION 3.16)
# C is enabled because PCL's CMake config (later modules) loads VTK, which needs it.
project(gilnav VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Rebuilds of unchanged files come from ccache where it is installed (not needed to build).
find_program(GILNAV_CCACHE ccache)
if(GILNAV_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${GILNAV_CCACHE})
endif()

option(GILNAV_BUILD_TESTS "Build the unit tests" ON)
option(GILNAV_BUILD_BENCH "Build the Google Benchmark programs" ON)
# AddressSanitizer + UndefinedBehaviorSanitizer for everything built here (library, CLI, tests, benchmarks);
# any undefined behaviour aborts instead of printing and going on. scripts/sanitize.sh uses it.
option(GILNAV_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(GILNAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Boost 1.70 REQUIRED)
# Ceres Solver: the factor-graph backend (src/fgo); its headers stay inside src/fgo.
find_package(Ceres 2.1 REQUIRED)

set(GILNAV_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)

# One library. Sources are listed per module, lowest first; a module includes only modules above it in
# this list (see README, "Architecture").
file(GLOB GILNAV_CORE_SOURCES CONFIGURE_DEPENDS src/core/*.cpp)
file(GLOB GILNAV_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
file(GLOB GILNAV_GNSS_SOURCES CONFIGURE_DEPENDS src/gnss/*.cpp)
file(GLOB GILNAV_EVAL_SOURCES CONFIGURE_DEPENDS src/eval/*.cpp)
file(GLOB GILNAV_INS_SOURCES CONFIGURE_DEPENDS src/ins/*.cpp)
file(GLOB GILNAV_LIDAR_SOURCES CONFIGURE_DEPENDS src/lidar/*.cpp)
file(GLOB GILNAV_SIM_SOURCES CONFIGURE_DEPENDS src/sim/*.cpp)
file(GLOB GILNAV_FILTER_SOURCES CONFIGURE_DEPENDS src/filter/*.cpp)
file(GLOB GILNAV_FGO_SOURCES CONFIGURE_DEPENDS src/fgo/*.cpp)
file(GLOB GILNAV_PIPELINE_SOURCES CONFIGURE_DEPENDS src/pipeline/*.cpp)

add_library(gilnav
  ${GILNAV_CORE_SOURCES} ${GILNAV_IO_SOURCES} ${GILNAV_GNSS_SOURCES}
  ${GILNAV_INS_SOURCES} ${GILNAV_LIDAR_SOURCES} ${GILNAV_FILTER_SOURCES} ${GILNAV_FGO_SOURCES} ${GILNAV_SIM_SOURCES} ${GILNAV_PIPELINE_SOURCES} ${GILNAV_EVAL_SOURCES})
target_include_directories(gilnav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(gilnav
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp ZLIB::ZLIB nlohmann_json::nlohmann_json Boost::boost Ceres::ceres)
target_compile_options(gilnav PRIVATE ${GILNAV_WARNINGS})

file(GLOB GILNAV_TOOL_SOURCES CONFIGURE_DEPENDS tools/*.cpp)
add_executable(gilnav_cli ${GILNAV_TOOL_SOURCES})
set_target_properties(gilnav_cli PROPERTIES OUTPUT_NAME gilnav)
target_link_libraries(gilnav_cli PRIVATE gilnav CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(gilnav_cli PRIVATE ${GILNAV_WARNINGS})
target_compile_definitions(gilnav_cli PRIVATE GILNAV_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config/scenarios"
  GILNAV_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scripts")

if(GILNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(GILNAV_BUILD_BENCH)
  add_subdirectory(bench)
endif()
