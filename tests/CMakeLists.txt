# GoogleTest, one folder per library folder and one executable per test file (so a file builds
# and runs on its own); every test is discovered into ctest, labelled by its folder.
include(GoogleTest)
function(erythro_tests folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  foreach(source ${sources})
    get_filename_component(stem ${source} NAME_WE)
    set(target ${folder}_${stem})
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest_main GTest::gmock)
    add_dependencies(${target} erythro)  # end-to-end tests run the program
    target_compile_definitions(${target} PRIVATE
      ERYTHRO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      ERYTHRO_BINARY="$<TARGET_FILE:erythro>")
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
  endforeach()
endfunction()

erythro_tests(base erythro_base)
erythro_tests(mesh erythro_mesh OpenMP::OpenMP_CXX)
erythro_tests(core erythro_core)
erythro_tests(minimizers erythro_minimizers)
erythro_tests(studies erythro_studies)

# The installed CMake package, used from outside the tree (tests/package). Not in sanitizer
# builds: the consumer is built without the sanitizers the libraries were built with.
if(NOT ERYTHRO_SANITIZE)
  add_test(NAME Package.FindPackage COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
    -DSOURCE=${PROJECT_SOURCE_DIR}/tests/package -DWORK=${CMAKE_CURRENT_BINARY_DIR}/package
    $<$<TARGET_EXISTS:_erythro>:-DPYTHON=${ERYTHRO_PYTHON}>
    -P ${PROJECT_SOURCE_DIR}/tests/package/run.cmake)
  set_tests_properties(Package.FindPackage PROPERTIES LABELS package TIMEOUT 600)
endif()
