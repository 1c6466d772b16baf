# eval: metrics and baselines. JSON for observations.jsonl and the report; fmt for tables.
target_link_libraries(g2n_eval PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(g2n_eval PRIVATE fmt::fmt)
