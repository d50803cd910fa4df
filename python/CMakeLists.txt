# The Python module `erythro` (docs/python.md): a package directory build/python/erythro/ with
# the compiled _erythro extension, the pure-Python __init__.py and data/ (the experiment files it
# names), so that PYTHONPATH=build/python /usr/bin/python3 -c 'import erythro' works without
# installing; `cmake --install` puts the same package under ERYTHRO_PYTHON_INSTALL_DIR.
# Debian's interpreter, which has numpy and scipy (a pyenv python3 first on PATH has not).
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
# For tests/package (another folder), which imports the installed package.
set(ERYTHRO_PYTHON ${Python3_EXECUTABLE} CACHE INTERNAL "the interpreter the module is built for")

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
set_target_properties(_erythro PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_erythro_package})

# The pure-Python part and the data, copied at build time so that an edit shows up after the
# next build.
set(_erythro_package_files ${_erythro_package}/__init__.py ${_erythro_package}/sweep.py
    ${_erythro_package}/data/mills2004_tweezers.csv)
add_custom_command(
  OUTPUT ${_erythro_package_files}
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/erythro/__init__.py
          ${_erythro_package}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/erythro/sweep.py
          ${_erythro_package}/sweep.py
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/studies/data/mills2004_tweezers.csv
          ${_erythro_package}/data/mills2004_tweezers.csv
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/erythro/__init__.py ${CMAKE_CURRENT_SOURCE_DIR}/erythro/sweep.py
          ${PROJECT_SOURCE_DIR}/studies/data/mills2004_tweezers.csv
  COMMENT "Copying the Python package's pure-Python part and data")
add_custom_target(erythro_python_package ALL DEPENDS ${_erythro_package_files})
add_dependencies(_erythro erythro_python_package)

# Installed under ERYTHRO_PYTHON_INSTALL_DIR (the top-level CMakeLists.txt).
install(TARGETS _erythro LIBRARY DESTINATION ${ERYTHRO_PYTHON_INSTALL_DIR}/erythro)
install(FILES erythro/__init__.py erythro/sweep.py DESTINATION ${ERYTHRO_PYTHON_INSTALL_DIR}/erythro)
install(FILES ${PROJECT_SOURCE_DIR}/studies/data/mills2004_tweezers.csv
        DESTINATION ${ERYTHRO_PYTHON_INSTALL_DIR}/erythro/data)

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
