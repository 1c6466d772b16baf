# perception: PsgModel backends. LibTorch only when CMake found it (cmake/G2nDependencies.cmake).
target_link_libraries(g2n_perception PRIVATE nlohmann_json::nlohmann_json)
if(G2N_HAVE_TORCH)
  target_link_libraries(g2n_perception PUBLIC ${TORCH_LIBRARIES})
  target_compile_definitions(g2n_perception PUBLIC G2N_HAVE_TORCH=1)
endif()
