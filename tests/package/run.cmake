# Test Package.FindPackage: installs the build tree into a fresh prefix, builds the consumer
# beside it with find_package(erythro), and runs it.
# cmake -DBUILD=<erythro build> -DSOURCE=<this folder> -DWORK=<scratch> -P run.cmake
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
