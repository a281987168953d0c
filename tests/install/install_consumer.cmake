# ctest tagforge_install_consumer: installs the current build into a fresh prefix, checks the
# installed layout, then configures, builds and runs examples/consumer against that prefix only.
# cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DGENERATOR=... [-DCXX=...] [-DLAUNCHER=...]
#       [-DPYTHON=... -DPYTHON_DIR=...] -P install_consumer.cmake
foreach(v BUILD_DIR SOURCE_DIR WORK_DIR GENERATOR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "install_consumer.cmake needs -D${v}=...")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${ARGN}\n--- stdout\n${out}\n--- stderr\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})

# The layout consumers rely on.
foreach(f bin/tagforge include/core/error.h include/geometry/mesh.h include/em/sweep.h include/em/rcs_map.h
          include/readout/slant/slant.h include/design/design.h include/tagforge/version.h)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()
file(GLOB cfg ${prefix}/lib*/cmake/tagforge/tagforgeConfig.cmake)
file(GLOB cfgv ${prefix}/lib*/cmake/tagforge/tagforgeConfigVersion.cmake)
file(GLOB libem ${prefix}/lib*/libtagforge_em.a)
if(NOT cfg OR NOT cfgv OR NOT libem)
  message(FATAL_ERROR "package config, version file or libtagforge_em.a missing under ${prefix}/lib*")
endif()

# The installed CLI runs and reports the project's version.
run("installed tagforge --version" ${prefix}/bin/tagforge --version)
file(STRINGS ${SOURCE_DIR}/CMakeLists.txt proj REGEX "^project\\(tagforge VERSION")
string(REGEX MATCH "VERSION ([0-9.]+)" _ "${proj}")
if(NOT run_out MATCHES "${CMAKE_MATCH_1}")
  message(FATAL_ERROR "installed tagforge --version printed '${run_out}', expected ${CMAKE_MATCH_1}")
endif()

# The consumer sees only the prefix (and the system), never the source or build tree.
set(cfg_args -S ${SOURCE_DIR}/examples/consumer -B ${WORK_DIR}/build -G ${GENERATOR}
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
if(CXX)
  list(APPEND cfg_args -DCMAKE_CXX_COMPILER=${CXX})
endif()
if(LAUNCHER)
  list(APPEND cfg_args -DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER})
endif()
run("configure the consumer" ${CMAKE_COMMAND} ${cfg_args})
file(STRINGS ${WORK_DIR}/build/CMakeCache.txt dir_line REGEX "^tagforge_DIR:")
string(FIND "${dir_line}" "${prefix}" at)
if(at EQUAL -1)
  message(FATAL_ERROR "the consumer found tagforge outside the prefix: ${dir_line}")
endif()
run("build the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run("run the consumer" ${WORK_DIR}/build/plate_rcs)
message(STATUS "${run_out}")

# The installed Python module imports from its install folder alone.
if(PYTHON AND PYTHON_DIR)
  set(ENV{PYTHONPATH} ${prefix}/${PYTHON_DIR})
  run("import the installed Python module" ${PYTHON} -c
      "import tagforge\nassert tagforge.__file__.startswith('${prefix}'), tagforge.__file__\nprint(tagforge.__version__)")
  message(STATUS "installed Python module: tagforge ${run_out}")
endif()
file(REMOVE_RECURSE ${WORK_DIR})
