# erythro::mesh: topology and geometry of closed triangulated surfaces. CGAL is confined to
# delaunay.cpp (one translation unit: it is slow to compile).
add_library(erythro_mesh
  surface.cpp
  atomic_file.cpp
  io.cpp
  generators.cpp
  delaunay.cpp)
target_include_directories(erythro_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(erythro_mesh PUBLIC Eigen3::Eigen PRIVATE CGAL::CGAL)
