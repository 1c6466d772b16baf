# pipeline: the Graph2Nav facade; yaml-cpp parses run configs (from text; no file I/O here).
target_link_libraries(g2n_pipeline PRIVATE yaml-cpp)
