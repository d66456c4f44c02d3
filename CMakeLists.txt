cmake_minimum_required(VERSION 3.18)
project(bemfit VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 17)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BEMFIT_WERROR "Treat warnings as errors" OFF)
option(BEMFIT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke lapack)
# MATLAB files (v5, v7, v7.3 through its HDF5 support): src/io/matfile.c.
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(Threads REQUIRED)

set(BEMFIT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion
    -Wstrict-prototypes -Wmissing-prototypes -Wcast-qual -Wformat=2 -Wvla)

add_library(bemfit_options INTERFACE)
target_compile_options(bemfit_options INTERFACE ${BEMFIT_WARNINGS})
target_compile_definitions(bemfit_options INTERFACE _POSIX_C_SOURCE=200809L
  BEMFIT_VERSION="${PROJECT_VERSION}")
if(BEMFIT_WERROR)
  target_compile_options(bemfit_options INTERFACE -Werror)
endif()
# The sanitizers instrument every access at any optimisation level; -O1 (after
# the build type's flags, so also in a Debug build, whose assertions stay on)
# keeps every check, and with the frame pointer the reports' stacks, and runs
# the suite 2-3 times faster than -O0 (scripts/check's time limit).
if(BEMFIT_SANITIZE)
  target_compile_options(bemfit_options INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
  target_link_options(bemfit_options INTERFACE -fsanitize=address,undefined)
endif()

# Default data compiled into the library, so that the binary runs anywhere.
function(bemfit_embed input symbol)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/embed_${symbol}.c)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/${input} -DOUT=${out}
            -DNAME=${symbol} -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/embed.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${input} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/embed.cmake
    VERBATIM)
  set(BEMFIT_EMBEDDED ${BEMFIT_EMBEDDED} ${out} PARENT_SCOPE)
endfunction()
bemfit_embed(data/eristalis_wing.csv bem_data_eristalis_wing)
bemfit_embed(data/hover.csv bem_data_hover)

add_library(bem STATIC
  src/core/array.c src/core/distributions.c src/core/error.c src/core/numbers.c src/core/parallel.c src/core/quote.c src/core/rng.c src/core/shard.c src/core/vecmath.c
  src/kin/harmonic.c src/kin/kinematics.c src/kin/project.c src/kin/segment.c src/kin/rotation.c src/kin/wing.c src/kin/wingbeat.c
  src/engine/batch.c src/engine/chord_sweep.c src/engine/effects.c src/engine/engine.c src/engine/expr.c src/engine/history.c src/engine/kernel_fast.c src/engine/kernel_reference.c src/engine/span.c src/engine/steps.c src/engine/sums.c src/engine/kept.c src/engine/element_sums.c src/engine/terms.c
  src/io/csv.c src/io/dataset.c src/io/frames.c src/io/matfile.c src/io/matv5.c src/io/part.c src/io/shipped.c src/io/steps.c src/io/table.c src/io/table_schema.c src/io/table_write.c src/io/trdata.c src/io/wbset.c src/io/wing_table.c
  src/fit/design.c src/fit/ivqd.c src/fit/lsq.c src/fit/model.c src/fit/normeq.c
  src/fit/stream.c
  src/analysis/ablate.c src/analysis/alternatives.c src/analysis/chordscan.c src/analysis/convergence.c src/analysis/covariates.c src/analysis/describe.c src/analysis/diagnose.c src/analysis/groups.c src/analysis/harmonics.c src/analysis/hover.c src/analysis/hoverbuild.c src/analysis/profile.c src/analysis/polar.c src/analysis/study.c src/analysis/subsample.c src/analysis/calibrate.c
  src/sim/flight.c src/sim/frames.c src/sim/insects.c src/sim/params.c src/sim/power.c src/sim/random.c src/sim/simulate.c src/sim/stats.c src/sim/steps.c src/sim/sums.c src/sim/table.c src/sim/truth.c src/sim/wingbeat.c
  src/plot/axes.c src/plot/buffer.c src/plot/csv.c src/plot/draw.c src/plot/hist.c src/plot/place.c src/plot/plot.c src/plot/svg.c
  ${BEMFIT_EMBEDDED})
target_include_directories(bem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(bem PUBLIC PkgConfig::LAPACKE PkgConfig::MATIO ZLIB::ZLIB Threads::Threads m PRIVATE bemfit_options)
# The library never reads errno after a math call; without this, every sqrt
# in the blade-element loops keeps a branch to the errno-setting libm call
# and the loops cannot be vectorised. Values are unchanged.
# No fused multiply-add contraction (Clang contracts by default, GCC in GNU
# mode): the chord scan's loop is compiled for several instruction sets and
# must round the same in each, and results should not depend on the machine.
target_compile_options(bem PRIVATE $<$<C_COMPILER_ID:GNU,Clang>:-fno-math-errno -ffp-contract=off>)

add_executable(bemfit
  src/cli/main.c src/cli/messages.c src/cli/options.c src/cli/model_opts.c src/cli/outfile.c
  src/cli/output.c src/cli/progress.c src/cli/forces.c src/cli/groups.c src/cli/single.c src/cli/cmd_sums.c src/cli/cmd_fit.c src/cli/cmd_predict.c src/cli/terms_cli.c src/cli/cmd_diagnose.c src/cli/diagnosis.c src/cli/fig_profile.c src/cli/cmd_compare.c src/cli/cmd_terms.c
  src/cli/study.c src/cli/source.c src/cli/figures.c src/cli/fig_data.c src/cli/fig_robustness.c src/cli/fig_wingbeat.c src/cli/cmd_subsample.c src/cli/cmd_calibrate.c src/cli/cmd_ablate.c
  src/cli/cmd_chordscan.c src/cli/cmd_converge.c src/cli/cmd_hover.c src/cli/cmd_polar.c
  src/cli/cmd_plot.c src/cli/cmd_report.c src/cli/report_page.c src/cli/report_run.c
  src/cli/cmd_simulate.c src/cli/cmd_power.c src/cli/cmd_harmonics.c src/cli/sim_opts.c
  src/cli/shard.c src/cli/cmd_merge.c)
target_link_libraries(bemfit PRIVATE bem bemfit_options)

# The statistical study behind docs/statistics.md (scripts/study), built with
# everything else so that it keeps compiling against the library it measures.
# A research program, not part of bemfit: the product's stricter warning set
# (bemfit_options) is not imposed on it.
add_executable(bemfit_study scripts/study/study.c)
target_compile_options(bemfit_study PRIVATE -Wall -Wextra)
target_compile_definitions(bemfit_study PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(bemfit_study PRIVATE bem)
# The selection study of docs/diagnose.md (issue 13): many simulated sets.
add_executable(bemfit_discover scripts/discover/discover.c)
target_compile_options(bemfit_discover PRIVATE -Wall -Wextra)
target_compile_definitions(bemfit_discover PRIVATE _POSIX_C_SOURCE=200809L)
target_link_libraries(bemfit_discover PRIVATE bem)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
