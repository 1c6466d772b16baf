# The simulator ray-casts with Embree 3 and reads world specs with yaml-cpp.
target_link_libraries(g2n_sim PRIVATE embree yaml-cpp TBB::tbb nlohmann_json::nlohmann_json)
