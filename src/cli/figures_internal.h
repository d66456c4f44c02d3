/* What the files of figures (figures.c, fig_data.c, fig_robustness.c,
 * fig_wingbeat.c) share and nothing else includes: the names and colours
 * of the body axes and force parts, and the pieces of their panels. */
#ifndef BEMFIT_CLI_FIGURES_INTERNAL_H
#define BEMFIT_CLI_FIGURES_INTERNAL_H

#include "figures.h"
#include "bemfit/analysis/ablate.h"
#include "bemfit/analysis/chordscan.h"
#include "bemfit/analysis/convergence.h"
#include "bemfit/analysis/covariates.h"
#include "bemfit/analysis/describe.h"
#include "bemfit/analysis/hover.h"
#include "bemfit/analysis/polar.h"
#include "bemfit/core/array.h"
#include "bemfit/fit/lsq.h"

extern const char *const fig_body_axis[3];              /* x_b, y_b, z_b as axis labels */
extern const char *const fig_part_name[BEM_NPART];      /* lift, drag, added mass, total */
extern const int fig_part_colour[BEM_NPART];

/* v with prec decimals and a typographic minus; "-0.00" becomes "0.00". */
const char *fig_num(char buf[32], double v, int prec);
/* Histogram of x (stride) over lo..hi (NAN: the robust range) as bars in
 * panel i, with "mean ± s.d." noted. */
void hist_panel_range(bem_plot *p, int i, const char *name, size_t n, const double *x,
                      size_t stride, double lo, double hi, int colour, const char *unit, int prec);
/* hist_panel_range over the robust range. */
void hist_panel(bem_plot *p, int i, const char *name, size_t n, const double *x, size_t stride,
                int colour, const char *unit, int prec);
/* A new figure and n doubles of scratch for its numbers in *v; NULL, with
 * nothing left allocated, when either cannot be had. */
bem_plot *new_figure(const char *id, const char *title, int rows, int cols, size_t n, double **v);

#endif
