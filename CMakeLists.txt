cmake_minimum_required(VERSION 3.25)
# C is enabled because PCL's VTK config (peer benchmarks) needs MPI::MPI_C.
project(graph2nav VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(G2N_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(G2N_BUILD_TESTS "Build the GoogleTest suite" ON)
option(G2N_BUILD_BENCH "Build g2n_bench (Google Benchmark)" ON)
option(G2N_PEER_BENCH "Also benchmark PCL peers in g2n_bench (needs libpcl-dev)" OFF)
option(G2N_WITH_TORCH "Build the TorchScript PSG backend when LibTorch is found" ON)

# Each binary loads only the shared libraries it uses: without this every test process would load
# LibTorch (about a second each, hundreds of test processes under ctest).
add_link_options("LINKER:--as-needed")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(G2N_CCACHE ccache)
if(G2N_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${G2N_CCACHE})
endif()

include(cmake/G2nWarnings.cmake)
include(cmake/G2nDependencies.cmake)
include(cmake/G2nModules.cmake)

enable_testing()

# Library modules, in dependency order (DESIGN.md §2): a module links only modules above it.
g2n_add_module(core)
g2n_add_module(mapping DEPS core)
g2n_add_module(graph DEPS core mapping)
g2n_add_module(pipeline DEPS core mapping graph)
g2n_add_module(io DEPS core graph)
g2n_add_module(perception DEPS core io)
g2n_add_module(sim DEPS core io)
g2n_add_module(eval DEPS core graph io)
g2n_add_module(planning DEPS core graph)
g2n_add_module(experiments DEPS sim perception pipeline eval planning)

# The whole library as one target for users.
add_library(graph2nav INTERFACE)
target_link_libraries(graph2nav INTERFACE ${G2N_MODULE_TARGETS})
add_library(g2n::graph2nav ALIAS graph2nav)

add_subdirectory(apps)

if(G2N_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(G2N_BUILD_BENCH)
  add_subdirectory(bench)
endif()
