# planning: prompt text, plan parsing, planners, grid paths, and the LLM client. Only
# src/planning/openai_client.cpp talks to the network (libcurl).
target_link_libraries(g2n_planning PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(g2n_planning PRIVATE CURL::libcurl yaml-cpp)
# The prior table ships as config/planning/priors.yaml and is compiled in as the default.
file(READ ${PROJECT_SOURCE_DIR}/config/planning/priors.yaml G2N_PRIORS_YAML_TEXT)
configure_file(${PROJECT_SOURCE_DIR}/src/planning/default_priors.cpp.in
               ${CMAKE_BINARY_DIR}/generated/default_priors.cpp @ONLY)
target_sources(g2n_planning PRIVATE ${CMAKE_BINARY_DIR}/generated/default_priors.cpp)
set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
             ${PROJECT_SOURCE_DIR}/config/planning/priors.yaml)
