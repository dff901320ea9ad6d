cmake_minimum_required(VERSION 3.18)
project(bezcore VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BEZCORE_BUILD_PYTHON "Build the bezcore._core Python extension" ON)
option(BEZCORE_BUILD_TESTS "Build the C++ unit tests (ctest)" OFF)
option(BEZCORE_BUILD_FUZZERS "Build the libFuzzer parser harness (needs clang)" OFF)

find_package(glm CONFIG REQUIRED)
find_package(OpenMP COMPONENTS CXX)

# The core library: loaders, evaluation, tessellation. Everything the bindings and the C++
# tests use.
add_library(bezcore_core STATIC
  cpp/src/scene_data.cpp
  cpp/src/text_scanner.cpp
  cpp/src/bv_parser.cpp
  cpp/src/mesh_parsers.cpp
  cpp/src/load_scene.cpp
  cpp/src/cpu_features.cpp
  cpp/src/weight_sign.cpp
  cpp/src/evaluate.cpp
  cpp/src/eval_methods.cpp
  cpp/src/standard_form.cpp
  cpp/src/error_bounds.cpp
  cpp/src/eval_isa_scalar.cpp
  cpp/src/polyhedron_mesh.cpp
  cpp/src/mesh_io.cpp
  cpp/src/store_rate.cpp
  cpp/src/render/triangle_setup.cpp
  cpp/src/render/normal_winding.cpp
  cpp/src/render/tile_raster.cpp
  cpp/src/render/visibility.cpp
  cpp/src/render/gbuffer.cpp
  cpp/src/render/shadow_map.cpp
  cpp/src/render/lighting.cpp
  cpp/src/render/ssao.cpp
  cpp/src/render/composite.cpp
  cpp/src/render/srgb_codes.cpp
  cpp/src/render/resolve.cpp
  cpp/src/render/render_frame.cpp
  cpp/src/render/pixel_buffer.cpp
  cpp/src/tess/bernstein_poly.cpp
  cpp/src/tess/net_bounds.cpp
  cpp/src/tess/net_split.cpp
  cpp/src/tess/triangle_split.cpp
  cpp/src/tess/stitch.cpp
  cpp/src/tess/strip_bound.cpp
  cpp/src/tess/patch_cull.cpp
  cpp/src/tess/zero_weights.cpp
  cpp/src/tess/patch_sides.cpp
  cpp/src/tess/joined_sides.cpp
  cpp/src/tess/adaptive_tessellation.cpp
)
target_include_directories(bezcore_core PUBLIC cpp/include kernels)
target_link_libraries(bezcore_core PUBLIC glm::glm)
# Separately rounded float operations everywhere: results are identical across instruction
# sets and match the OpenCL kernels (built with FP_CONTRACT OFF), and error-free transforms work.
target_compile_options(bezcore_core PRIVATE -Wall -Wextra -ffp-contract=off -fno-fast-math -fno-math-errno -fopenmp-simd)
if(OpenMP_CXX_FOUND)
  target_link_libraries(bezcore_core PUBLIC OpenMP::OpenMP_CXX)
endif()

# Per-instruction-set copies of the evaluation kernels, chosen at run time.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  target_sources(bezcore_core PRIVATE cpp/src/eval_isa_avx2.cpp cpp/src/eval_isa_avx512.cpp)
  target_compile_definitions(bezcore_core PRIVATE BEZCORE_X86_KERNELS=1)
  set_source_files_properties(cpp/src/eval_isa_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
  set_source_files_properties(cpp/src/eval_isa_avx512.cpp PROPERTIES COMPILE_OPTIONS
    "-mavx512f;-mavx512dq;-mavx512vl;-mavx512bw;-mprefer-vector-width=512")
endif()
# The lighting pass's per-block loops (square roots and divisions under a select) vectorize only
# when the compiler may evaluate a division whose result is then not selected: floating-point
# exception flags are never read, and the values are the same IEEE operations.
set_source_files_properties(cpp/src/render/lighting.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
set_source_files_properties(cpp/src/eval_isa_scalar.cpp PROPERTIES COMPILE_OPTIONS
  "-fno-tree-vectorize;-fno-tree-slp-vectorize")

if(BEZCORE_BUILD_PYTHON)
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core cpp/src/bindings.cpp)
  target_link_libraries(_core PRIVATE bezcore_core)
  target_compile_options(_core PRIVATE -Wall -Wextra)
  target_compile_definitions(_core PRIVATE BEZCORE_VERSION="${PROJECT_VERSION}")
  install(TARGETS _core DESTINATION bezcore)
  install(DIRECTORY kernels/ DESTINATION bezcore/kernels FILES_MATCHING PATTERN "*.cl" PATTERN "*.h")
endif()

if(BEZCORE_BUILD_TESTS)
  enable_testing()
  foreach(name test_bernstein test_decasteljau test_parser test_evaluate test_eval_methods test_raster test_stitch test_diagonal_bound test_net_split test_zero_weights test_triangle_setup test_shadow_lookup test_joined_sides test_triangle_split test_resolve test_pixel_pool)
    add_executable(${name} cpp/tests/${name}.cpp)
    target_link_libraries(${name} PRIVATE bezcore_core)
    target_compile_options(${name} PRIVATE -Wall -Wextra -ffp-contract=off)
    target_compile_definitions(${name} PRIVATE BEZCORE_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../shared/data")
    add_test(NAME ${name} COMMAND ${name})
  endforeach()
  # Only optimised builds inline every library template the kernels use (at -O0 std::max and
  # std::vector::data stay weak functions), so only they can promise no weak functions.
  if(CMAKE_BUILD_TYPE MATCHES "^(Release|RelWithDebInfo|MinSizeRel)$")
    add_test(NAME isa_objects_self_contained
             COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<TARGET_OBJECTS:bezcore_core>"
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_isa_objects.cmake)
  endif()
endif()

if(BEZCORE_BUILD_FUZZERS)
  # libFuzzer needs coverage (and the sanitizers) in the code under test, not only the harness.
  target_compile_options(bezcore_core PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  foreach(name fuzz_bv_parser fuzz_mesh_parsers fuzz_tessellate)
    add_executable(${name} cpp/fuzz/${name}.cpp)
    target_link_libraries(${name} PRIVATE bezcore_core)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
