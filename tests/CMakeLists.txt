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
add_test(NAME cli_core COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_core.sh $<TARGET_FILE:bemfit>
         ${BEMFIT_TEST_DATA})
