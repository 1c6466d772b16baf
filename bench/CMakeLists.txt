# g2n_bench: every Google Benchmark in bench/*.cpp; PCL peers from bench/peer/*.cpp when enabled.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(G2N_PEER_BENCH)
  file(GLOB peer_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/peer/*.cpp)
  list(APPEND bench_srcs ${peer_srcs})
endif()
add_executable(g2n_bench ${bench_srcs})
target_include_directories(g2n_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(g2n_bench PRIVATE graph2nav benchmark::benchmark benchmark::benchmark_main
                                        nlohmann_json::nlohmann_json g2n_warnings)
target_compile_definitions(g2n_bench PRIVATE G2N_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             G2N_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
if(G2N_PEER_BENCH)
  target_link_libraries(g2n_bench PRIVATE ${PCL_LIBRARIES})
  target_include_directories(g2n_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(g2n_bench PRIVATE G2N_PEER_BENCH=1 ${PCL_DEFINITIONS})
endif()
