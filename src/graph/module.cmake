# graph: scene graph, builder, relations, regions. fmt for text output (prompt descriptions).
target_link_libraries(g2n_graph PRIVATE fmt::fmt)
