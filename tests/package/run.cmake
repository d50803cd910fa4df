# Test Package.FindPackage: installs the build tree into a fresh prefix, builds the consumer
# beside it with find_package(erythro), and runs it.
# With -DPYTHON=<python3> (when the build has the Python module), it also imports the installed
# Python package from outside the tree and computes an energy with it.
# cmake -DBUILD=<erythro build> -DSOURCE=<this folder> -DWORK=<scratch> [-DPYTHON=...] -P run.cmake
file(REMOVE_RECURSE ${WORK})
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}")
  endif()
endfunction()
step(${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix)
foreach(f include/erythro/core/energy.hpp lib/cmake/erythro/erythroConfig.cmake
    share/erythro/plot.py share/erythro/scenes/fig8.toml bin/erythro)
  if(NOT EXISTS ${WORK}/prefix/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
step(${CMAKE_COMMAND} -S ${SOURCE} -B ${WORK}/build -G Ninja -DCMAKE_BUILD_TYPE=Release
  -DCMAKE_PREFIX_PATH=${WORK}/prefix)
step(${CMAKE_COMMAND} --build ${WORK}/build)
step(${WORK}/build/consumer)
if(PYTHON)
  set(site ${WORK}/prefix/lib/python3/dist-packages)
  # From an empty folder, so that nothing of the build or source tree is on the path.
  file(MAKE_DIRECTORY ${WORK}/python)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site} ${PYTHON} -c [=[
import os, sys, erythro
assert erythro.__file__.startswith(sys.argv[1]), erythro.__file__
assert os.path.isfile(erythro.MILLS2004), erythro.MILLS2004
assert len(erythro.read_experiment()) > 5
e = erythro.energy(erythro.sphere_network(level=2, vertices=150), reference="per_link")
assert e["energy_pN_nm"]["total"] >= 0 and e["counts"]["vertices"] == 150, e
print("installed Python package:", erythro.__file__)
]=] ${site} WORKING_DIRECTORY ${WORK}/python RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "the installed Python package failed (${rc})")
  endif()
  # The installed program hands `sweep` over to the installed package's driver, with nothing on
  # PYTHONPATH: one point in the driver's process.
  file(WRITE ${WORK}/python/sweep.toml [=[
study = "sweep"
[sweep]
study = "stretch"
workers = 0
[settings]
level = 2
vertices = 150
steps = 1
force_max_pN = 20.0
accuracy = 1e-3
]=])
  step(${CMAKE_COMMAND} -E env --unset=PYTHONPATH ${WORK}/prefix/bin/erythro sweep --quiet
       --scene ${WORK}/python/sweep.toml --out ${WORK}/python/sweep)
  file(STRINGS ${WORK}/python/sweep/results.csv rows)
  list(GET rows 1 row)
  if(NOT row MATCHES "^p000,ok,")
    message(FATAL_ERROR "the installed erythro sweep: ${row}")
  endif()
endif()
