cmake_minimum_required(VERSION 3.22)
project(anyrig VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANYRIG_NATIVE "Compile for this machine's processor (-march=native); the binaries then run only on like processors" OFF)
option(ANYRIG_VULKAN "Build the Vulkan compute backend (needs libvulkan-dev and glslang-tools)" ON)
option(ANYRIG_TESTS "Build the tests" ON)
option(ANYRIG_BENCH "Build the benchmarks" ON)
option(ANYRIG_WERROR "Treat the project's warnings as errors (CI turns it on)" OFF)
option(ANYRIG_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer, stopping at the first error" OFF)
option(ANYRIG_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)

# Where the real data lives: ../shared/data beside the project, or ANYRIG_DATA at run time.
set(ANYRIG_DEFAULT_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Real mocap data folder")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)  # the figures of anyrig reproduce --plots

# Warnings for the project's own code: the third-party headers (Eigen, nlohmann-json, CLI11,
# GoogleTest, Google Benchmark, Vulkan-Hpp) come in through imported targets or /usr/include,
# both system include directories, so their warnings are not reported. -Wno-psabi: GCC's note
# that a function passing a vector type by value has another ABI under other -march settings;
# every such function is internal to one file, compiled with one setting.
add_compile_options(-Wall -Wextra -Wno-unused-parameter -Wno-psabi)
if(ANYRIG_WERROR)
  add_compile_options(-Werror)
endif()
if(ANYRIG_NATIVE)
  add_compile_options(-march=native)
endif()
if(ANYRIG_SANITIZE)
  # Line tables only (-g1): enough for the reports' file:line, cheaper to build than -g.
  set(ANYRIG_SANITIZER_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
                             -fno-omit-frame-pointer -g1)
  # GCC's flow warnings see the instrumentation and report false positives (std::regex's
  # std::function "may be used uninitialized"); the other configurations keep the warning.
  add_compile_options(${ANYRIG_SANITIZER_FLAGS})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(${ANYRIG_SANITIZER_FLAGS})
endif()
if(ANYRIG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ANYRIG_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # The library is instrumented for coverage; each fuzz target links libFuzzer's main.
  # FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION cuts src/core/limits.hpp's sizes (docs/LIMITS.md).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -g1)
  add_compile_definitions(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
  add_link_options(-fsanitize=address,undefined)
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
anyrig_stage(rig core)
# glTF rigs (src/rig/gltf_*): tinygltf's header from Debian (libtinygltf-dev), compiled in
# src/rig/tinygltf.cpp, with nlohmann-json under it.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
target_include_directories(anyrig_rig SYSTEM PUBLIC ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(anyrig_rig PUBLIC nlohmann_json::nlohmann_json)
anyrig_stage(compute core)
# The CPU reference's numbers must not depend on the instruction set: no a*b+c contracted into
# a fused multiply-add, which GCC does by default wherever the target has FMA (docs/COMPUTE.md).
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/compute/compute_cpu.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
anyrig_stage(motion rig)
anyrig_stage(synthesis motion)
anyrig_stage(learning motion compute nlohmann_json::nlohmann_json)
anyrig_stage(generation learning)
anyrig_stage(evaluation generation PkgConfig::CAIRO)
# PRIVATE: only environment.cpp reads it, and a path on every command line would keep ccache
# from sharing objects between clones
target_compile_definitions(anyrig_core PRIVATE ANYRIG_DEFAULT_DATA="${ANYRIG_DEFAULT_DATA}")
if(ANYRIG_SANITIZE)  # every program keeps the libraries it opens (tests/sanitizer/keep_libraries.cpp)
  target_sources(anyrig_core INTERFACE ${PROJECT_SOURCE_DIR}/tests/sanitizer/keep_libraries.cpp)
endif()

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
# The preview page's template, embedded in the binary; three.js is inlined from Debian's
# libjs-three when a page is written (tools/preview.cpp).
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/preview/page.html)
file(READ ${PROJECT_SOURCE_DIR}/tools/preview/page.html ANYRIG_PREVIEW_HTML)
configure_file(${PROJECT_SOURCE_DIR}/tools/preview/page.hpp.in ${PROJECT_BINARY_DIR}/generated/preview_page.hpp @ONLY)
target_include_directories(anyrig PRIVATE ${PROJECT_BINARY_DIR}/generated)
set(ANYRIG_THREE_JS_DIR /usr/share/javascript/three CACHE PATH "three.js (Debian's libjs-three), inlined in preview pages")
target_compile_definitions(anyrig PRIVATE ANYRIG_THREE_JS_DIR="${ANYRIG_THREE_JS_DIR}")

if(ANYRIG_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB ANYRIG_TESTS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/test_*.cpp)
  # fixtures shared by the tests (tests/rig_edit: hierarchy edits on a BVH file; tests/held_out:
  # the CMU model without subject 07)
  add_library(anyrig_test_fixtures STATIC ${PROJECT_SOURCE_DIR}/tests/rig_edit.cpp
                                          ${PROJECT_SOURCE_DIR}/tests/held_out.cpp)
  target_link_libraries(anyrig_test_fixtures PUBLIC anyrig_lib)
  if(NOT TARGET anyrig_vulkan)  # these two test the Vulkan backend itself
    list(REMOVE_ITEM ANYRIG_TESTS_SOURCES ${PROJECT_SOURCE_DIR}/tests/test_parity.cpp
                                          ${PROJECT_SOURCE_DIR}/tests/test_vulkan.cpp)
  endif()
  foreach(src ${ANYRIG_TESTS_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    if(name STREQUAL "test_rigs")  # the rig classes it builds
      target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/rig_classes.cpp)
    endif()
    target_link_libraries(${name} PRIVATE anyrig_lib anyrig_test_fixtures GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE ANYRIG_BINARY="$<TARGET_FILE:anyrig>"
                                               ANYRIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} anyrig)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                         PROPERTIES ENVIRONMENT "ANYRIG_VALIDATION=1")
  endforeach()
  # A helper that writes the rig classes to files, to look at their walks in a client
  # (docs/RIGS.md).
  add_executable(write_rig_classes ${PROJECT_SOURCE_DIR}/tests/write_rig_classes.cpp
                                   ${PROJECT_SOURCE_DIR}/tests/rig_classes.cpp)
  target_link_libraries(write_rig_classes PRIVATE anyrig_lib anyrig_test_fixtures)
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
  # glTF walks in Blender, three.js (Node) and headless Chromium (tests/gltf_clients.sh).
  find_program(NODE_EXECUTABLE NAMES node nodejs)
  find_program(CHROMIUM_EXECUTABLE NAMES chromium chromium-browser)
  if(BLENDER_EXECUTABLE AND NODE_EXECUTABLE AND CHROMIUM_EXECUTABLE AND EXISTS ${ANYRIG_THREE_JS_DIR}/build/three.min.js)
    add_test(NAME GltfClients
             COMMAND bash ${PROJECT_SOURCE_DIR}/tests/gltf_clients.sh $<TARGET_FILE:anyrig> ${BLENDER_EXECUTABLE}
                     ${NODE_EXECUTABLE} ${CHROMIUM_EXECUTABLE} ${ANYRIG_THREE_JS_DIR})
    set_tests_properties(GltfClients PROPERTIES TIMEOUT 600)
  else()
    message(WARNING "blender, node, chromium or libjs-three not found: the glTF clients test is left out (tools/setup.sh installs them)")
  endif()
endif()

# Fuzz targets of the readers (tests/fuzz, docs/CI.md): with ANYRIG_FUZZ, libFuzzer programs
# fuzz_bvh, fuzz_gltf and fuzz_model; in every test build, the same targets driven by replay.cpp over the
# seed corpus that fuzz_corpus writes and over the saved crash inputs of tests/fuzz/regressions.
set(ANYRIG_FUZZ_TARGETS bvh:anyrig_rig gltf:anyrig_rig model:anyrig_learning)
if(ANYRIG_FUZZ OR ANYRIG_TESTS)
  add_executable(fuzz_corpus ${PROJECT_SOURCE_DIR}/tests/fuzz/make_corpus.cpp)
  target_link_libraries(fuzz_corpus PRIVATE anyrig_synthesis anyrig_learning)
endif()
foreach(entry ${ANYRIG_FUZZ_TARGETS})
  string(REPLACE ":" ";" entry ${entry})
  list(GET entry 0 reader)
  list(GET entry 1 stage)
  if(ANYRIG_FUZZ)
    add_executable(fuzz_${reader} ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_${reader}.cpp)
    target_link_libraries(fuzz_${reader} PRIVATE ${stage})
    target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  elseif(ANYRIG_TESTS)
    add_executable(fuzz_${reader}_replay ${PROJECT_SOURCE_DIR}/tests/fuzz/fuzz_${reader}.cpp
                                         ${PROJECT_SOURCE_DIR}/tests/fuzz/replay.cpp)
    target_link_libraries(fuzz_${reader}_replay PRIVATE ${stage})
    file(GLOB regressions ${PROJECT_SOURCE_DIR}/tests/fuzz/regressions/${reader}/*)
    add_test(NAME FuzzReplay.${reader}
             COMMAND fuzz_${reader}_replay ${CMAKE_BINARY_DIR}/fuzz-corpus/${reader} ${regressions})
    set_tests_properties(FuzzReplay.${reader} PROPERTIES FIXTURES_REQUIRED FuzzCorpus)
  endif()
endforeach()
if(ANYRIG_TESTS AND NOT ANYRIG_FUZZ)
  add_test(NAME FuzzCorpus COMMAND fuzz_corpus ${CMAKE_BINARY_DIR}/fuzz-corpus)
  set_tests_properties(FuzzCorpus PROPERTIES FIXTURES_SETUP FuzzCorpus)
endif()

if(ANYRIG_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB ANYRIG_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/bench_*.cpp)
  if(ANYRIG_BENCH_SOURCES)
    add_executable(anyrig_bench ${ANYRIG_BENCH_SOURCES})
    target_link_libraries(anyrig_bench PRIVATE anyrig_lib benchmark::benchmark benchmark::benchmark_main)
  endif()
endif()
