/*
 * The wing shape table of FORMAT.md ("Wing shape table"), read and checked
 * into a bem_wing_shape (kin/wing.h); free it with bem_wing_shape_free.
 */
#ifndef BEMFIT_IO_WING_TABLE_H
#define BEMFIT_IO_WING_TABLE_H

#include <stddef.h>
#include "bemfit/kin/wing.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Read a shape table (FORMAT.md "Wing shape table") from path ("-" is stdin,
 * gzip is detected from content) and check it. */
bem_status bem_wing_shape_load(const char *path, bem_wing_shape *shape, bem_error *err);

/* Load a shape table from memory (`name` is used in messages). */
bem_status bem_wing_shape_load_mem(const char *name, const char *text, size_t len,
                                   bem_wing_shape *shape, bem_error *err);

#ifdef __cplusplus
}
#endif
#endif
