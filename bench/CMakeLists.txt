# Google Benchmark binaries (docs/performance.md gives the commands and the figures).
add_executable(bench_energy bench_energy.cpp)
target_link_libraries(bench_energy PRIVATE erythro_studies benchmark::benchmark)
add_executable(energy_instructions energy_instructions.cpp)
target_link_libraries(energy_instructions PRIVATE erythro_studies)

add_executable(relax_convergence relax_convergence.cpp)
target_link_libraries(relax_convergence PRIVATE erythro_studies)

add_executable(bench_liquid bench_liquid.cpp)
target_link_libraries(bench_liquid PRIVATE erythro_mesh benchmark::benchmark)

add_executable(bench_cgmd bench_cgmd.cpp)
target_link_libraries(bench_cgmd PRIVATE erythro_studies benchmark::benchmark)

add_executable(runtime_vs_error runtime_vs_error.cpp)
target_link_libraries(runtime_vs_error PRIVATE erythro_studies)

add_executable(stress_study stress_study.cpp)
target_link_libraries(stress_study PRIVATE erythro_studies)

add_executable(newton_paths newton_paths.cpp)
target_link_libraries(newton_paths PRIVATE erythro_studies)
