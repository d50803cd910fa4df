# erythro::minimizers: solvers over a core::Energy, through the Problem interface.
add_library(erythro_minimizers
  problem.cpp
  solver.cpp
  hessian_factor.cpp
  newton.cpp
  lbfgs.cpp
  stability.cpp
  certify.cpp
  sensitivity.cpp
  cgmd.cpp
  fire.cpp)
erythro_library(minimizers)
target_include_directories(erythro_minimizers SYSTEM PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(erythro_minimizers PUBLIC erythro_core
  PRIVATE ${CHOLMOD_LIBRARY} NLopt::nlopt OpenMP::OpenMP_CXX)
