/*
 * Located errors (core/error.h): a context put before a message reads as
 * the one snprintf of "context: message" would, truncation included.
 */
#include <stdio.h>
#include <string.h>

#include "bemfit/core/error.h"
#include "check.h"

int main(void)
{
    bem_error e = {0};
    bem_error_set(&e, BEM_ERR_RANK, "the regressors are collinear");
    CHECK(bem_error_prefix(&e, BEM_ERR_NUMERIC, "term '%s'", "lev") == BEM_ERR_NUMERIC, "status");
    CHECK(e.code == BEM_ERR_NUMERIC, "code %d", (int)e.code);
    CHECK(!strcmp(e.msg, "term 'lev': the regressors are collinear"), "message '%s'", e.msg);
    CHECK(bem_error_prefix(NULL, BEM_ERR_IO, "x") == BEM_ERR_IO, "NULL error");

    /* At the size limit: the message as one snprintf cuts it. */
    char long_msg[BEM_ERROR_MSG_MAX + 16], want[2 * BEM_ERROR_MSG_MAX + 32];
    for (int lens = 0; lens < 3; lens++) {
        const size_t n_ctx = lens == 0 ? 10 : lens == 1 ? BEM_ERROR_MSG_MAX - 3 : BEM_ERROR_MSG_MAX + 5;
        memset(long_msg, 'c', n_ctx);
        long_msg[n_ctx] = '\0';
        bem_error_set(&e, BEM_ERR_FORMAT, "%0*d", BEM_ERROR_MSG_MAX - 20, 7);
        snprintf(want, sizeof want, "%s: %s", long_msg, e.msg);
        want[BEM_ERROR_MSG_MAX - 1] = '\0'; /* what a buffer of BEM_ERROR_MSG_MAX keeps */
        bem_error_prefix(&e, BEM_ERR_FORMAT, "%s", long_msg);
        CHECK(!strcmp(e.msg, want), "context of %zu characters: '%.40s...'", n_ctx, e.msg);
    }
    return check_summary("test_error");
}
