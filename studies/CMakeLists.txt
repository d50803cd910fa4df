# erythro::studies: the paper's studies as library code, and the `erythro` program.
add_library(erythro_studies
  checkpoint.cpp
  cli_params.cpp
  deflation.cpp
  experiment.cpp
  figures.cpp
  generate.cpp
  interrupt.cpp
  md.cpp
  md_check.cpp
  mesh_units.cpp
  network.cpp
  observables.cpp
  relax.cpp
  report.cpp
  scene.cpp
  sphere_bending.cpp
  tweezers.cpp)
target_include_directories(erythro_studies PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(erythro_studies PUBLIC erythro_minimizers nlohmann_json::nlohmann_json CLI11::CLI11
  PRIVATE OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus)
target_compile_definitions(erythro_studies PRIVATE ERYTHRO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(erythro main.cpp cmd_demo.cpp cmd_energy.cpp cmd_mesh.cpp cmd_moduli.cpp
  cmd_sphere_bending.cpp cmd_relax.cpp cmd_fig4.cpp cmd_stretch.cpp cmd_deflate.cpp cmd_generate.cpp
  cmd_md.cpp)
target_link_libraries(erythro PRIVATE erythro_studies OpenMP::OpenMP_CXX)
set_target_properties(erythro PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
