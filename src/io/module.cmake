# io: files and formats. Third-party links for the io module (append lines; one per need).
target_link_libraries(g2n_io PUBLIC nlohmann_json::nlohmann_json)
target_link_libraries(g2n_io PRIVATE ${OpenCV_LIBS})
target_link_libraries(g2n_io PRIVATE PkgConfig::HTTPLIB)
