/*
 * The element structure of a v5/v7 MAT-file checked before libmatio reads
 * it, private to src/io (matfile.c). libmatio allocates and fills whatever
 * a tag, a dimension or a name length declares before it meets the end of
 * the data, so a few damaged bytes cost gigabytes and minutes; here every
 * declared size is held to the bytes that can contain it, and the file is
 * refused, with the variable and byte named, before libmatio sees it.
 */
#ifndef BEMFIT_IO_MATV5_H
#define BEMFIT_IO_MATV5_H

#include "bemfit/core/error.h"

/* Check path (name for messages) when its 128-byte header says v5 or v7
 * (version 0x0100; v7.3 is HDF5, which checks its own structure). BEM_OK,
 * or the first damage found with err set. */
bem_status bem_matv5_check(const char *path, const char *name, bem_error *err);

#endif
