# Test support: temp dirs, shared-data lookup, running the CLI.
add_library(g2n_test_support STATIC support/test_support.cpp)
target_include_directories(g2n_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(g2n_test_support PUBLIC GTest::gtest g2n_sanitize)
target_compile_definitions(g2n_test_support PRIVATE
  G2N_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  G2N_CLI_PATH="$<TARGET_FILE:graph2nav_cli>")

# One binary per module: tests/<module>/*.cpp, linked with its own module (and so the modules it
# builds on) only, so that a test process loads LibTorch only where the module needs it.
foreach(module core mapping graph pipeline io perception sim eval planning experiments)
  g2n_add_test_module(${module} LIBS nlohmann_json::nlohmann_json)
endforeach()

# pipeline tests also read the shipped config file.
if(TARGET test_pipeline)
  target_link_libraries(test_pipeline PRIVATE g2n_io)
endif()

# CLI tests run the built binary.
file(GLOB cli_test_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(cli_test_srcs)
  add_executable(test_cli ${cli_test_srcs})
  target_link_libraries(test_cli PRIVATE g2n_test_support graph2nav nlohmann_json::nlohmann_json
                                         GTest::gtest GTest::gtest_main g2n_warnings)
  add_dependencies(test_cli graph2nav_cli)
  include(GoogleTest)
  gtest_discover_tests(test_cli DISCOVERY_TIMEOUT 60 PROPERTIES LABELS cli)
endif()

# planning tests run a local OpenAI-compatible test server (cpp-httplib) on 127.0.0.1.
if(TARGET test_planning)
  target_link_libraries(test_planning PRIVATE PkgConfig::HTTPLIB)
endif()

# Viewer tests (node; the browser ones label `browser`).
add_subdirectory(viewer)
