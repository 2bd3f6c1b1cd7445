find_package(benchmark REQUIRED)
add_executable(imhap_bench motion_bench.cc)
target_link_libraries(imhap_bench PRIVATE imhap_io benchmark::benchmark imhap_warnings)
