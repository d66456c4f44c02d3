# Unit tests: small programs over the bem library, each ending with the line
# "N passed, M failed"; data under tests/data (copies of shared/golden).
set(BEMFIT_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)

function(bemfit_unit_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE bem bemfit_options)
  add_test(NAME ${name} COMMAND ${name} ${ARGN})
endfunction()

bemfit_unit_test(test_golden ${BEMFIT_TEST_DATA})
bemfit_unit_test(test_kinematics)
bemfit_unit_test(test_model)
bemfit_unit_test(test_table)
bemfit_unit_test(test_expr)
# Statistical proof on simulated data sets; long under the sanitizers, so labelled.
bemfit_unit_test(test_diagnose)
set_tests_properties(test_diagnose PROPERTIES LABELS slow)
add_test(NAME cli_core COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_core.sh $<TARGET_FILE:bemfit>
         ${BEMFIT_TEST_DATA})

# Issue 7: bad input gets a clear error and nothing is lost (tests/cli), and
# every input the fuzzers once crashed on, with the seed corpus, replayed
# through the harnesses by the normal compiler (tests/fuzz; run.sh fuzzes).
add_test(NAME cli_bad_input COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/run.sh $<TARGET_FILE:bemfit>)
foreach(harness fuzz_table fuzz_wing fuzz_expr)
  add_executable(${harness}_replay fuzz/${harness}.c fuzz/replay.c)
  target_link_libraries(${harness}_replay PRIVATE bem bemfit_options)
  add_test(NAME ${harness}_regressions COMMAND ${harness}_replay
           ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${harness}
           ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${harness})
endforeach()

# Issue 3: the hidden-effect catalogue and the simulator (bemfit simulate,
# bemfit power): exact truth, reproducibility, realism, effect signatures.
bemfit_unit_test(test_effects)
bemfit_unit_test(test_simulate)
add_test(NAME cli_simulate COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_simulate.sh $<TARGET_FILE:bemfit>)
