# the playback controller and imhap render's pictures
imhap_test(playback_tests view/playback_test.cc)
target_link_libraries(playback_tests PRIVATE imhap_view nlohmann_json::nlohmann_json)
target_compile_definitions(playback_tests PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# the pictures are decoded with Cairo and the SVG read with pugixml, independently of the renderer
imhap_test(render_tests view/render_test.cc view/norms_test.cc)
target_link_libraries(render_tests PRIVATE imhap_view PkgConfig::CAIRO pugixml::pugixml nlohmann_json::nlohmann_json)
target_compile_definitions(render_tests PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                IMHAP_ARTIFACT_DIR="${CMAKE_CURRENT_BINARY_DIR}/render-artifacts")
