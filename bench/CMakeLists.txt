find_package(benchmark REQUIRED)
add_executable(imhap_bench motion_bench.cc scene_bench.cc plan_bench.cc format_bench.cc render_bench.cc zmp_bench.cc)
target_link_libraries(imhap_bench PRIVATE imhap_view imhap_io benchmark::benchmark imhap_warnings)
target_compile_definitions(imhap_bench PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# the web app's server in process (a parameter change: request -> regenerated frames)
add_executable(serve_bench serve_bench.cc)
target_link_libraries(serve_bench PRIVATE imhap_view benchmark::benchmark imhap_warnings)
target_compile_definitions(serve_bench PRIVATE IMHAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
