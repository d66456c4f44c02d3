/*
 * Data that ships with bemfit, compiled into the library so that the binary
 * needs no installed files: the Eristalis wing shape (data/eristalis_wing.csv)
 * and the standard hovering wingbeat (data/hover.csv).
 */
#ifndef BEMFIT_DEFAULTS_H
#define BEMFIT_DEFAULTS_H

#include "bemfit/core/error.h"
#include "bemfit/kin/wing.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The default wing shape; free with bem_wing_shape_free. */
bem_status bem_wing_shape_default(bem_wing_shape *shape, bem_error *err);

/* Text of data/hover.csv, NUL terminated. */
const char *bem_hover_csv(void);

#ifdef __cplusplus
}
#endif
#endif
