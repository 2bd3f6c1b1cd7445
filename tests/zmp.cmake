# dynamic balance in imhap check and normative bands in imhap render, through the binary
imhap_test(zmp_cli_tests cli/zmp_cli_test.cc)
target_link_libraries(zmp_cli_tests PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(zmp_cli_tests PRIVATE IMHAP_CLI="$<TARGET_FILE:imhap>" IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(zmp_cli_tests imhap)
