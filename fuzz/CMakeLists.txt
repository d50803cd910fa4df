# libFuzzer targets for the readers of user input (scripts/fuzz.sh builds and runs them):
#   fuzz_off    mesh::parse_off + validated_surface (corpus/off)
#   fuzz_ply    mesh::parse_ply + validated_surface (corpus/ply: ascii and both binary encodings)
#   fuzz_obj    mesh::parse_obj (CGAL's OBJ reader) + validated_surface (corpus/obj)
#   fuzz_stl    mesh::parse_stl (CGAL's STL parsers) + validated_surface (corpus/stl)
#   fuzz_vtk    mesh::parse_vtk, or parse_vtp for input starting with '<', + validated_surface
#               (corpus/vtk: legacy ASCII and BINARY, VTP in every uncompressed encoding)
#   fuzz_scene  studies::Scene::parse + lookups   (corpus/scene)
# Each links only the translation units its reader needs (the mesh readers: CGAL's OBJ and STL
# readers in cgal_io.cpp, its self-intersection check in closest_point.cpp; no solvers). An
# erythro::Error is the correct outcome for bad input; anything else (crash, sanitizer report,
# hang, another exception type, escaping as an uncaught exception) is a finding.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ERYTHRO_FUZZ=ON needs clang++ (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh does)")
endif()

set(ERYTHRO_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
                       -fno-omit-frame-pointer -g)

function(erythro_fuzz_flags target)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${target} PRIVATE ${ERYTHRO_FUZZ_FLAGS})
  target_link_options(${target} PRIVATE ${ERYTHRO_FUZZ_FLAGS})
  target_link_libraries(${target} PRIVATE Eigen3::Eigen)
endfunction()

# The mesh readers and make_surface, compiled once for the mesh targets.
add_library(fuzz_mesh_io OBJECT
  ${PROJECT_SOURCE_DIR}/mesh/io.cpp
  ${PROJECT_SOURCE_DIR}/mesh/cgal_io.cpp
  ${PROJECT_SOURCE_DIR}/mesh/vtk_io.cpp
  ${PROJECT_SOURCE_DIR}/mesh/surface.cpp
  ${PROJECT_SOURCE_DIR}/base/atomic_file.cpp
  ${PROJECT_SOURCE_DIR}/mesh/network_stats.cpp
  ${PROJECT_SOURCE_DIR}/mesh/closest_point.cpp)
erythro_fuzz_flags(fuzz_mesh_io)
target_link_libraries(fuzz_mesh_io PRIVATE CGAL::CGAL)

add_executable(fuzz_scene fuzz_scene.cpp ${PROJECT_SOURCE_DIR}/studies/scene.cpp)
erythro_fuzz_flags(fuzz_scene)
foreach(target fuzz_off fuzz_ply fuzz_obj fuzz_stl fuzz_vtk)
  add_executable(${target} ${target}.cpp $<TARGET_OBJECTS:fuzz_mesh_io>)
  erythro_fuzz_flags(${target})
  target_link_libraries(${target} PRIVATE CGAL::CGAL)
endforeach()
# toml++ header-only here (Debian's package otherwise links its prebuilt libtomlplusplus.so), so
# the TOML parser itself is instrumented: coverage guides the fuzzer through it, ASan checks it
# (its headers are in /usr/include, found without an include directory).
target_compile_definitions(fuzz_scene PRIVATE TOML_HEADER_ONLY=1)
target_compile_options(fuzz_scene PRIVATE -include ${CMAKE_CURRENT_SOURCE_DIR}/toml_asserts.hpp)
