# `cmake --install build --prefix DIR`: the program, the five libraries with their headers under
# include/erythro/, the scenes, data and plotting script under share/erythro/, and the CMake
# package: find_package(erythro) gives erythro::base, erythro::mesh, erythro::core,
# erythro::minimizers and erythro::studies (tests/package is a consumer, built by the test
# Package.FindPackage).
include(CMakePackageConfigHelpers)
install(TARGETS erythro_base erythro_mesh erythro_core erythro_minimizers erythro_studies
  EXPORT erythroTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS erythro RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES scripts/plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/erythro)
install(DIRECTORY studies/scenes studies/data DESTINATION ${CMAKE_INSTALL_DATADIR}/erythro)

set(_erythro_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/erythro)
install(EXPORT erythroTargets NAMESPACE erythro:: DESTINATION ${_erythro_cmake_dir})
configure_package_config_file(cmake/erythroConfig.cmake.in
  ${PROJECT_BINARY_DIR}/erythroConfig.cmake INSTALL_DESTINATION ${_erythro_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/erythroConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/erythroConfig.cmake
  ${PROJECT_BINARY_DIR}/erythroConfigVersion.cmake DESTINATION ${_erythro_cmake_dir})
