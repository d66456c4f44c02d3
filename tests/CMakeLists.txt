# Unit tests: small programs over the bem library, each ending with the line
# "N passed, M failed"; data under tests/data (copies of shared/golden).
set(BEMFIT_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
# Every command-line test is a case file under tests/cli/cases, run by one
# runner (tests/cli/run.sh BEMFIT PATTERN CASES) with one set of checks.
set(BEMFIT_CLI_CASES ${CMAKE_CURRENT_SOURCE_DIR}/cli/run.sh $<TARGET_FILE:bemfit>)

function(bemfit_unit_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE bem bemfit_options)
  add_test(NAME ${name} COMMAND ${name} ${ARGN})
endfunction()

bemfit_unit_test(test_golden ${BEMFIT_TEST_DATA})
bemfit_unit_test(test_kinematics)
# The selection of order statistics against qsort.
bemfit_unit_test(test_array)
# The fast kernel's sine and cosine against long double, and its symmetries.
bemfit_unit_test(test_vecmath)
bemfit_unit_test(test_model)
bemfit_unit_test(test_model_spec)
bemfit_unit_test(test_table)
bemfit_unit_test(test_expr)
bemfit_unit_test(test_terms)
# Issue 15: per-step terms and aerodynamic moments (MODEL.md §9).
bemfit_unit_test(test_moments)
add_test(NAME cli_timeres COMMAND ${BEMFIT_CLI_CASES} "" timeres.sh)
# Recovery of hidden effects and coverage of the clustered intervals over 100
# noise draws of simulated step tables.
bemfit_unit_test(test_timeres)
set_tests_properties(test_timeres PROPERTIES LABELS slow)
bemfit_unit_test(test_wings)
bemfit_unit_test(test_groups)
bemfit_unit_test(test_distributions)
bemfit_unit_test(test_error)
# The corrected estimator against its definition written out row by row.
bemfit_unit_test(test_ivqd)
# Statistical proof on simulated data sets; long under the sanitizers, so labelled.
bemfit_unit_test(test_calibrate)
bemfit_unit_test(test_diagnose)
set_tests_properties(test_diagnose PROPERTIES LABELS slow)
bemfit_unit_test(test_discover)
set_tests_properties(test_discover PROPERTIES LABELS slow)
add_test(NAME cli_core COMMAND ${BEMFIT_CLI_CASES} "" core.sh)

# Issue 7: bad input gets a clear error and nothing is lost (tests/cli), and
# every input the fuzzers once crashed on, with the seed corpus, replayed
# through the harnesses by the normal compiler (tests/fuzz; run.sh fuzzes).
add_test(NAME cli_bad_input COMMAND ${BEMFIT_CLI_CASES} "" "[0-9]*.sh")
foreach(harness fuzz_table fuzz_wing fuzz_expr fuzz_profile fuzz_frames fuzz_mat fuzz_steps fuzz_part fuzz_json)
  add_executable(${harness}_replay fuzz/${harness}.c fuzz/replay.c)
  target_link_libraries(${harness}_replay PRIVATE bem bemfit_options)
  add_test(NAME ${harness}_regressions COMMAND ${harness}_replay
           ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${harness}
           ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${harness})
endforeach()
# libmatio allocates what a damaged MAT-file's header claims (49 GB for one
# fuzzer input) and handles the NULL that glibc returns for such a request;
# ASan aborts instead unless told to return NULL as glibc does.
set_tests_properties(fuzz_mat_regressions PROPERTIES ENVIRONMENT
                     "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1")

# Issue 3: the hidden-effect catalogue and the simulator (bemfit simulate,
# bemfit power): exact truth, reproducibility, realism, effect signatures.
bemfit_unit_test(test_effects)
bemfit_unit_test(test_simulate)
set_tests_properties(test_simulate PROPERTIES LABELS slow)
add_test(NAME cli_simulate COMMAND ${BEMFIT_CLI_CASES} "" simulate.sh)
add_test(NAME cli_calibrate COMMAND ${BEMFIT_CLI_CASES} "" calibrate.sh)
# Issue 18: --shard K/N and bemfit merge give the whole run's output bitwise;
# the GNU parallel pipeline is skipped (77) where parallel is not installed.
add_test(NAME cli_shard COMMAND ${BEMFIT_CLI_CASES} "" shard.sh)
add_test(NAME cli_shard_parallel COMMAND ${BEMFIT_CLI_CASES} "" shard_parallel.sh)
set_tests_properties(cli_shard_parallel PROPERTIES SKIP_RETURN_CODE 77)

# Issue 5: the analyses (subsampling, ablations, chord scan, hover, polars,
# convergence), their figures and `bemfit report`, on synthetic data with a
# known truth (tests/analysis/synth.h). The report is rendered by chromium
# when it is installed; without it that test is skipped (exit 77).
add_executable(test_analysis analysis/test_analysis.c)
target_link_libraries(test_analysis PRIVATE bem bemfit_options)
add_test(NAME test_analysis COMMAND test_analysis)
add_executable(bemfit_synth analysis/synth_main.c)
add_executable(xmlcheck report/xmlcheck.c)
add_executable(pngstat report/pngstat.c)
target_link_libraries(bemfit_synth PRIVATE bem bemfit_options)
target_link_libraries(xmlcheck PRIVATE bemfit_options)
target_link_libraries(pngstat PRIVATE ZLIB::ZLIB bemfit_options)
add_test(NAME cli_analysis COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/analysis/cli_analysis.sh
         $<TARGET_FILE:bemfit> $<TARGET_FILE:bemfit_synth> $<TARGET_FILE:xmlcheck>)
set(BEMFIT_REPORT_WORK ${CMAKE_CURRENT_BINARY_DIR}/report-test)
add_test(NAME report_build COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.sh build
         ${BEMFIT_REPORT_WORK} $<TARGET_FILE:bemfit> $<TARGET_FILE:bemfit_synth>)
add_test(NAME report_svg COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.sh svg
         ${BEMFIT_REPORT_WORK} $<TARGET_FILE:xmlcheck>)
add_test(NAME report_render COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.sh render
         ${BEMFIT_REPORT_WORK} ${CMAKE_CURRENT_SOURCE_DIR}/report/render.sh $<TARGET_FILE:pngstat>)
add_test(NAME report_layout COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report/test_report.sh layout
         ${BEMFIT_REPORT_WORK} ${CMAKE_CURRENT_SOURCE_DIR}/report/render.sh)
set_tests_properties(report_build PROPERTIES FIXTURES_SETUP bemfit_report)
set_tests_properties(report_svg report_render report_layout PROPERTIES FIXTURES_REQUIRED bemfit_report)
set_tests_properties(report_render report_layout PROPERTIES SKIP_RETURN_CODE 77)

# Issue 6 (speed): the fast kernel against the reference kernel, batches on
# 1..7 threads bitwise against one wingbeat at a time, the number parser and
# formatter bitwise against strtod and printf, and the CLI's output identical
# for any --threads.
bemfit_unit_test(test_speed ${BEMFIT_TEST_DATA})
bemfit_unit_test(test_numbers)
add_test(NAME cli_threads COMMAND ${BEMFIT_CLI_CASES} "" threads.sh)

# Issue 14: tracked frames to harmonics (projection, segmentation, the frame
# reader, the simulator's frames back to its table), and the CLI's cases
# (tests/cli/cases/45_frames.sh, part of cli_bad_input).
bemfit_unit_test(test_frames)
# Issue 14 item 6: MAT-files wherever a table is read (tests/cli/cases/47_mat.sh);
# Issue 16: one JSON vocabulary across commands (docs/json.md): every
# command's --json on the shipped data validated against docs/json-schema.json
# by json_check, which needs no JSON Schema package.
add_executable(json_check json_check.c json_value.c)
target_link_libraries(json_check PRIVATE bemfit_options)
add_test(NAME cli_json COMMAND ${BEMFIT_CLI_CASES} "" json.sh)

# csv2mat writes the fixtures through libmatio.
add_executable(csv2mat mat/csv2mat.c)
target_link_libraries(csv2mat PRIVATE bem)

# Issue 11: the include graph points downward only (docs/ARCHITECTURE.md).
add_test(NAME layers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layers.sh ${PROJECT_SOURCE_DIR})

# Issue 12: the corrected estimator's 95 % intervals cover C_Pa and C_D0 in
# 92-98 % of 200 simulated sets, white and AR 0.5 noise (minutes: slow).
bemfit_unit_test(test_coverage)
# About 0.6 CPU-seconds a set, 2 minutes on 2 free cores; the timeout leaves
# room for a shared machine.
set_tests_properties(test_coverage PROPERTIES LABELS slow TIMEOUT 3600)

# Issue 14: the grouped fit's permutation test rejects at most 10 % of 100
# null sets at 0.05 (white and AR 0.5 noise), the chi-square reference far
# more, and a true between-insect s.d. is found (tens of seconds: slow).
bemfit_unit_test(test_groups_null)
set_tests_properties(test_groups_null PROPERTIES LABELS slow TIMEOUT 1800)

# ctest -j starts the most costly tests first, so that the long ones run from
# the start and the short ones fill the cores around them. A fresh clone (CI)
# has no Testing/Temporary/CTestCostData.txt yet, so the order comes from
# these costs: seconds measured by scripts/check on 2 cores, the sanitizer
# build's where it differs (its long tests are others: the statistical ones
# are not run there, and every process start costs more).
if(BEMFIT_SANITIZE)
  set(BEMFIT_TEST_COSTS cli_bad_input 250 test_analysis 150 cli_json 67 test_calibrate 63
      cli_simulate 55 cli_calibrate 47 cli_threads 45 cli_analysis 43 report_build 43
      cli_shard 42 cli_timeres 28 test_speed 14 report_render 13 cli_core 12
      report_layout 12 fuzz_mat_regressions 11)
else()
  set(BEMFIT_TEST_COSTS test_coverage 210 test_discover 133 test_groups_null 79
      cli_bad_input 79 test_diagnose 55 test_simulate 22 cli_timeres 18 report_layout 17
      cli_shard 16 report_render 16 cli_json 14 cli_simulate 13 cli_calibrate 11
      cli_threads 10)
endif()
while(BEMFIT_TEST_COSTS)
  list(POP_FRONT BEMFIT_TEST_COSTS test cost)
  set_tests_properties(${test} PROPERTIES COST ${cost})
endwhile()
