# The Python module `erythro` (docs/python.md): a package directory build/python/erythro/ with
# the compiled _erythro extension and the pure-Python __init__.py, so that
# PYTHONPATH=build/python /usr/bin/python3 -c 'import erythro' works without installing.
# Debian's interpreter, which has numpy and scipy (a pyenv python3 first on PATH has not).
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(_erythro_package ${PROJECT_BINARY_DIR}/python/erythro)
# NO_EXTRAS: no link-time optimization (the libraries are not built with it; it only slows
# the link).
pybind11_add_module(_erythro MODULE NO_EXTRAS
  src/module.cpp
  src/convert.cpp
  src/inputs.cpp
  src/energy.cpp
  src/studies.cpp)
target_link_libraries(_erythro PRIVATE erythro_studies)
target_include_directories(_erythro PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(_erythro PRIVATE ERYTHRO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(_erythro PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_erythro_package})

# The pure-Python part, copied at build time so that an edit shows up after the next build.
add_custom_command(
  OUTPUT ${_erythro_package}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/erythro/__init__.py
          ${_erythro_package}/__init__.py
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/erythro/__init__.py
  COMMENT "Copying python/erythro/__init__.py")
add_custom_target(erythro_python_package ALL DEPENDS ${_erythro_package}/__init__.py)
add_dependencies(_erythro erythro_python_package)

if(ERYTHRO_BUILD_TESTS)
  enable_testing()  # this folder comes before the top level's tests/
  add_test(NAME Python.pytest
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(Python.pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ERYTHRO_BINARY=$<TARGET_FILE:erythro>"
    LABELS python
    TIMEOUT 300)
endif()
