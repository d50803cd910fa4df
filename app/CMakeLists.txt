# The `erythro` program: one file per command, each mapping flags to a study's settings and
# calling the study library. CLI11 is linked here and nowhere else.
add_executable(erythro main.cpp cli_params.cpp figures.cpp cmd_demo.cpp cmd_energy.cpp
  cmd_mesh.cpp cmd_moduli.cpp cmd_sphere_bending.cpp cmd_relax.cpp cmd_fig4.cpp cmd_stretch.cpp
  cmd_deflate.cpp cmd_generate.cpp cmd_md.cpp cmd_sweep.cpp cmd_calibrate.cpp)
target_link_libraries(erythro PRIVATE erythro_studies CLI11::CLI11 OpenMP::OpenMP_CXX)
set_target_properties(erythro PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# scripts/plot.py draws the figures: the installed copy beside the program
# (<prefix>/share/erythro/plot.py), else the one in this source tree.
target_compile_definitions(erythro PRIVATE ERYTHRO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  ERYTHRO_DATADIR_FROM_BIN="../${CMAKE_INSTALL_DATADIR}/erythro"
  ERYTHRO_PYTHON_FROM_BIN="../${ERYTHRO_PYTHON_INSTALL_DIR}")
