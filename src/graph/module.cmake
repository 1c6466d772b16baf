# graph: scene graph, builder, relations, regions. fmt for text output (prompt descriptions).
target_link_libraries(g2n_graph PRIVATE fmt::fmt)
# Class-size priors of the amodal centroid estimate: config/graph/class_sizes.yaml, compiled in
# (parsed with yaml-cpp from text; no file I/O in the graph module).
target_link_libraries(g2n_graph PRIVATE yaml-cpp)
file(READ ${PROJECT_SOURCE_DIR}/config/graph/class_sizes.yaml G2N_CLASS_SIZES_YAML_TEXT)
configure_file(${PROJECT_SOURCE_DIR}/src/graph/default_class_sizes.cpp.in
               ${CMAKE_BINARY_DIR}/generated/default_class_sizes.cpp @ONLY)
target_sources(g2n_graph PRIVATE ${CMAKE_BINARY_DIR}/generated/default_class_sizes.cpp)
set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/config/graph/class_sizes.yaml)
