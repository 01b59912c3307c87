# Benchmarks (docs/PERFORMANCE.md): built with the project, run by hand, never by ctest.
add_executable(frame_bench frame_bench.cpp)
target_link_libraries(frame_bench PRIVATE vergence_runtime vergence_test_support nlohmann_json::nlohmann_json
                      vergence_warnings)
add_dependencies(frame_bench vergence)
add_executable(cpu_bench cpu_bench.cpp)
target_link_libraries(cpu_bench PRIVATE vergence_sims benchmark::benchmark vergence_warnings)
add_executable(device_bench device_bench.cpp)
target_link_libraries(device_bench PRIVATE vergence_sims vergence_test_support vergence_warnings)
add_dependencies(device_bench vergence)
add_executable(hid_bench hid_bench.cpp)
target_link_libraries(hid_bench PRIVATE vergence_runtime vergence_devices vergence_test_support vergence_warnings)
add_executable(lane_bench lane_bench.cpp)
target_link_libraries(lane_bench PRIVATE vergence_sims vergence_warnings)
