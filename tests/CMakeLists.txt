# Tests: one folder per module (unit tests link the module library, never the executable), plus integration
# tests that start the real processes. Labels: kind (unit, integration, fuzz, regression, stability) and
# component (common, protocol, coupler, fluid, solid).

# pfsi_add_gtest(NAME SOURCES... LIBS ... LABELS ...): one GoogleTest executable, tests discovered at build time.
function(pfsi_add_gtest name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main pfsi_warnings)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  gtest_discover_tests(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} DISCOVERY_TIMEOUT 60)
  # LABELS is a list ("unit;protocol"), which gtest_discover_tests' PROPERTIES would split into separate
  # properties: set it at ctest time on the discovered list instead (runs after the discovery include).
  set(labelsFile ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${labelsFile} "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${ARG_LABELS}\")\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labelsFile})
endfunction()

# pfsi_add_python_tests(SCRIPTS name:kind ... LABELS extra-labels TIMEOUT s): one ctest test <kind>.<name> per
# Python unittest script test_<name>.py in the calling folder, run by /usr/bin/python3 (Debian's numpy/matplotlib/
# zmq), labelled <kind> + LABELS, with PFSI_BIN_DIR pointing the launcher at this build's executables.
function(pfsi_add_python_tests)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SCRIPTS;LABELS" ${ARGN})
  foreach(script ${ARG_SCRIPTS})
    string(REPLACE ":" ";" script "${script}")
    list(GET script 0 name)
    list(GET script 1 kind)
    add_test(NAME ${kind}.${name} COMMAND /usr/bin/python3 -m unittest -v test_${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(${kind}.${name} PROPERTIES LABELS "${kind};${ARG_LABELS}" TIMEOUT ${ARG_TIMEOUT}
      ENVIRONMENT "PFSI_BIN_DIR=${CMAKE_BINARY_DIR}/bin;PFSI_TEST_OUT=${CMAKE_CURRENT_BINARY_DIR}/out;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endfunction()

foreach(pair common:common common:docs protocol:protocol coupler:coupler fluid_pfem:fluid fluid_pfem:conservation solid_fem:solid integration:integration integration:swap integration:regression integration:study integration:birds integration:stability integration:fuzz)
  string(REPLACE ":" ";" pair "${pair}")
  list(GET pair 0 module)
  list(GET pair 1 folder)
  pfsi_wants(${module} wanted)
  if(wanted)
    add_subdirectory(${folder})
  endif()
endforeach()
