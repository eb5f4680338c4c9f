cmake_minimum_required(VERSION 3.22)
project(anyrig VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANYRIG_NATIVE "Compile for this machine's processor (-march=native)" ON)
option(ANYRIG_VULKAN "Build the Vulkan compute backend (needs libvulkan-dev and glslang-tools)" ON)
option(ANYRIG_TESTS "Build the tests" ON)
option(ANYRIG_BENCH "Build the benchmarks" ON)

# Where the real data lives: ../shared/data beside the project, or ANYRIG_DATA at run time.
set(ANYRIG_DEFAULT_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Real mocap data folder")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)  # the figures of anyrig reproduce --plots

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
if(ANYRIG_NATIVE)
  add_compile_options(-march=native)
endif()

# The library: a folder per stage of the data flow, each its own static library whose
# dependencies run one way (docs/ARCHITECTURE.md; tests/test_architecture.cpp checks the
# includes against this order).
function(anyrig_stage name)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(anyrig_${name} STATIC ${sources})
  target_include_directories(anyrig_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
  foreach(dep ${ARGN})
    if(TARGET anyrig_${dep})
      target_link_libraries(anyrig_${name} PUBLIC anyrig_${dep})
    else()
      target_link_libraries(anyrig_${name} PUBLIC ${dep})
    endif()
  endforeach()
endfunction()

anyrig_stage(core Eigen3::Eigen Threads::Threads)
anyrig_stage(rig core nlohmann_json::nlohmann_json)
anyrig_stage(compute core)
# The CPU reference's numbers must not depend on the instruction set: no a*b+c contracted into
# a fused multiply-add, which GCC does by default wherever the target has FMA (docs/COMPUTE.md).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/compute/compute_cpu.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
anyrig_stage(motion rig)
anyrig_stage(synthesis motion)
anyrig_stage(learning motion compute nlohmann_json::nlohmann_json)
anyrig_stage(generation learning)
anyrig_stage(evaluation generation PkgConfig::CAIRO)
target_compile_definitions(anyrig_core PUBLIC ANYRIG_DEFAULT_DATA="${ANYRIG_DEFAULT_DATA}")

# Everything the programs link: every stage, and the Vulkan backend where it is built.
add_library(anyrig_lib INTERFACE)
target_link_libraries(anyrig_lib INTERFACE anyrig_evaluation anyrig_synthesis)

# The Vulkan backend (host/ and kernels/), built when the loader and glslang are there.
if(ANYRIG_VULKAN)
  find_package(Vulkan)
  find_program(GLSLANG_VALIDATOR glslangValidator)
  if(Vulkan_FOUND AND GLSLANG_VALIDATOR)
    include(${PROJECT_SOURCE_DIR}/host/vulkan.cmake)
    target_link_libraries(anyrig_lib INTERFACE anyrig_vulkan)
  else()
    message(WARNING "Vulkan loader or glslangValidator not found: building the CPU backend only")
    set(ANYRIG_VULKAN OFF)
  endif()
endif()

file(GLOB ANYRIG_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/*.cpp)
add_executable(anyrig ${ANYRIG_TOOL_SOURCES})
target_link_libraries(anyrig PRIVATE anyrig_lib CLI11::CLI11)

if(ANYRIG_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ANYRIG_TESTS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/test_*.cpp)
  # fixtures shared by the tests (tests/rig_edit: hierarchy edits on a BVH file)
  add_library(anyrig_test_fixtures STATIC ${PROJECT_SOURCE_DIR}/tests/rig_edit.cpp)
  target_link_libraries(anyrig_test_fixtures PUBLIC anyrig_lib)
  foreach(src ${ANYRIG_TESTS_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE anyrig_lib anyrig_test_fixtures GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE ANYRIG_BINARY="$<TARGET_FILE:anyrig>"
                                               ANYRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} anyrig)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "ANYRIG_VALIDATION=1")
  endforeach()
  # The generated BVH imports in Blender (tools/setup.sh installs Debian's blender).
  find_program(BLENDER_EXECUTABLE blender)
  if(BLENDER_EXECUTABLE)
    add_test(NAME BlenderImport
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/blender_import.sh $<TARGET_FILE:anyrig>
                     ${BLENDER_EXECUTABLE} ${ANYRIG_DEFAULT_DATA})
    set_tests_properties(BlenderImport PROPERTIES TIMEOUT 600)
  else()
    message(WARNING "blender not found: the Blender import test is left out (tools/setup.sh installs it)")
  endif()
endif()

if(ANYRIG_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB ANYRIG_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/bench_*.cpp)
  if(ANYRIG_BENCH_SOURCES)
    add_executable(anyrig_bench ${ANYRIG_BENCH_SOURCES})
    target_link_libraries(anyrig_bench PRIVATE anyrig_lib benchmark::benchmark benchmark::benchmark_main)
  endif()
endif()
