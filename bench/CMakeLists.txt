add_executable(bench_energy bench_energy.cpp)
target_link_libraries(bench_energy PRIVATE erythro_core benchmark::benchmark)
