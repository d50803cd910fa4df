# erythro::studies: the paper's studies as library calls (the program is app/).
add_library(erythro_studies
  calibration.cpp
  checkpoint.cpp
  demo.cpp
  continuation.cpp
  deflation.cpp
  experiment.cpp
  fig4.cpp
  generate.cpp
  interrupt.cpp
  md.cpp
  md_check.cpp
  md_study.cpp
  mesh_units.cpp
  network.cpp
  observables.cpp
  parameter_settings.cpp
  relax.cpp
  relax_study.cpp
  report.cpp
  scene.cpp
  sphere_bending.cpp
  stretch.cpp
  tweezers.cpp)
erythro_library(studies)
target_link_libraries(erythro_studies PUBLIC erythro_minimizers nlohmann_json::nlohmann_json
  PRIVATE OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus
  -Wl,--push-state,--no-as-needed,-lblas,--pop-state Ceres::ceres
  NLopt::nlopt)
