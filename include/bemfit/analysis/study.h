/*
 * What the analyses of a whole data set start from: its sums and, for a
 * wingbeat table, the kinematics of the same rows (the chord scan and the
 * kinematic ablations recompute sums from them).
 */
#ifndef BEMFIT_ANALYSIS_STUDY_H
#define BEMFIT_ANALYSIS_STUDY_H

#include "bemfit/core/error.h"
#include "bemfit/engine/blade.h"
#include "bemfit/io/dataset.h"
#include "bemfit/io/table.h"
#include "bemfit/io/wbset.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The sums of the table at path (bem_dataset_load with eng, warnings and
 * progress as there) and, for a wingbeat table, its kinematics read a second
 * time, row for row (set->n == ds->n; a sums table leaves *set zeroed).
 * path is read twice, so it must name a file, not standard input. On error
 * nothing is left to free. */
bem_status bem_study_load(const char *path, bem_engine *eng, bem_log_fn warn, void *warn_ctx,
                          bem_progress_fn progress, void *progress_ctx, bem_dataset *ds,
                          bem_wingbeat_set *set, bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
