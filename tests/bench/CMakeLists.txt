find_package(benchmark REQUIRED)
add_executable(gads_bench_front_end front_end_bench.cc)
gads_target_defaults(gads_bench_front_end)
target_link_libraries(gads_bench_front_end PRIVATE gads::core benchmark::benchmark)
target_compile_definitions(gads_bench_front_end PRIVATE GADS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(gads_bench_planner planner_bench.cc)
gads_target_defaults(gads_bench_planner)
target_link_libraries(gads_bench_planner PRIVATE gads::core benchmark::benchmark)

add_executable(gads_bench_real_frames real_frame_bench.cc)
gads_target_defaults(gads_bench_real_frames)
target_link_libraries(gads_bench_real_frames PRIVATE gads::core gads::yaml benchmark::benchmark opencv_imgproc)
target_compile_definitions(gads_bench_real_frames PRIVATE GADS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
