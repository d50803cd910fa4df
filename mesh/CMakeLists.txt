# erythro::mesh: topology and geometry of closed triangulated surfaces. CGAL is confined to
# delaunay.cpp, closest_point.cpp and cgal_io.cpp (it is slow to compile).
add_library(erythro_mesh
  surface.cpp
  io.cpp
  cgal_io.cpp
  vtk_io.cpp
  network_stats.cpp
  generators.cpp
  liquid.cpp
  liquefy.cpp
  delaunay.cpp
  flips.cpp
  closest_point.cpp)
erythro_library(mesh)
target_link_libraries(erythro_mesh PUBLIC erythro_base Eigen3::Eigen PRIVATE CGAL::CGAL OpenMP::OpenMP_CXX)
