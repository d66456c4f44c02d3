/*
 * bemfit error reporting.
 *
 * Every library function that can fail returns a bem_status and, when it is
 * not BEM_OK, fills the caller's bem_error with a one-line message that
 * locates the problem (file:line:column where it comes from input).  The
 * library never prints and never exits: the front end decides what to do.
 * The message lives in the caller's struct, not in a global, so concurrent
 * callers cannot overwrite each other's messages.
 */
#ifndef BEMFIT_ERROR_H
#define BEMFIT_ERROR_H

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    BEM_OK = 0,
    BEM_ERR_NOMEM,   /* allocation failed */
    BEM_ERR_IO,      /* a file could not be opened, read or written */
    BEM_ERR_FORMAT,  /* input does not follow FORMAT.md */
    BEM_ERR_RANGE,   /* a value or option is outside its valid range */
    BEM_ERR_NUMERIC, /* a computation produced a non-finite value */
    BEM_ERR_RANK     /* a least-squares problem is rank deficient */
} bem_status;

#define BEM_ERROR_MSG_MAX 1024

typedef struct {
    bem_status code;
    char msg[BEM_ERROR_MSG_MAX];
} bem_error;

/* Name of a status code, e.g. "format error". Never NULL. */
const char *bem_strerror(bem_status code);

/* Record an error in err (err may be NULL) and return code. */
bem_status bem_error_set(bem_error *err, bem_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Put a context before the message err holds: fmt's text, ": ", then the
 * message, as in "chord scan: wingbeat 3: ..."; the code becomes code. err
 * may be NULL. Returns code. */
bem_status bem_error_prefix(bem_error *err, bem_status code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

#ifdef __cplusplus
}
#endif
#endif
