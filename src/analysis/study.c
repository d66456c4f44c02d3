/* A data set with its kinematics, read twice from one file (study.h). */
#include <string.h>

#include "bemfit/analysis/study.h"

bem_status bem_study_load(const char *path, bem_engine *eng, bem_log_fn warn, void *warn_ctx,
                          bem_progress_fn progress, void *progress_ctx, bem_dataset *ds,
                          bem_wingbeat_set *set, bem_error *err)
{
    memset(set, 0, sizeof *set);
    bem_status st = bem_dataset_load(path, eng, warn, warn_ctx, progress, progress_ctx, ds, err);
    if (st != BEM_OK || ds->kind == BEM_INPUT_SUMS) return st;
    /* The second reading warns of nothing the first has not said. */
    st = bem_wingbeat_set_load(path, NULL, NULL, set, err);
    if (st == BEM_OK && set->n != ds->n)
        st = bem_error_set(err, BEM_ERR_FORMAT, "%s: changed while being read (%zu rows, then %zu)",
                           path, ds->n, set->n);
    if (st != BEM_OK) {
        bem_wingbeat_set_free(set);
        bem_dataset_free(ds);
    }
    return st;
}
