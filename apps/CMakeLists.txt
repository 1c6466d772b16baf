# The graph2nav CLI: one file per subcommand (cmd_*.cpp), each registers itself.
file(GLOB g2n_cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/graph2nav/*.cpp)
add_executable(graph2nav_cli ${g2n_cli_srcs})
set_target_properties(graph2nav_cli PROPERTIES OUTPUT_NAME graph2nav)
target_link_libraries(graph2nav_cli PRIVATE graph2nav CLI11::CLI11 nlohmann_json::nlohmann_json
                                            fmt::fmt g2n_warnings)
target_compile_definitions(graph2nav_cli PRIVATE G2N_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 G2N_VERSION="${PROJECT_VERSION}")
