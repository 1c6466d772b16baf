# The PSG label lists ship as text in config/labels/; they are compiled in so the core needs no file I/O.
file(READ ${PROJECT_SOURCE_DIR}/config/labels/psg_classes.txt G2N_PSG_CLASSES_TEXT)
file(READ ${PROJECT_SOURCE_DIR}/config/labels/psg_predicates.txt G2N_PSG_PREDICATES_TEXT)
file(STRINGS ${PROJECT_SOURCE_DIR}/config/labels/psg_num_thing_classes.txt G2N_PSG_NUM_THINGS LIMIT_COUNT 1)
configure_file(${PROJECT_SOURCE_DIR}/src/core/psg_lists.cpp.in
               ${CMAKE_BINARY_DIR}/generated/psg_lists.cpp @ONLY)
target_sources(g2n_core PRIVATE ${CMAKE_BINARY_DIR}/generated/psg_lists.cpp)
set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/config/labels/psg_classes.txt
             ${PROJECT_SOURCE_DIR}/config/labels/psg_predicates.txt
             ${PROJECT_SOURCE_DIR}/config/labels/psg_num_thing_classes.txt)
