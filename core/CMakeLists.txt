# erythro::core: the physics of Eq. 1 (element kernels, the summed Energy, homogenized moduli).
add_library(erythro_core
  parameters.cpp
  link_laws.cpp
  link_table.cpp
  energy.cpp
  hessian.cpp
  moduli.cpp
  parameter_derivatives.cpp)
erythro_library(core)
target_link_libraries(erythro_core PUBLIC erythro_mesh Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
