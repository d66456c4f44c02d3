/* User text made safe for a one-line message (quote.h). */
#include <stdio.h>
#include <string.h>

#include "bemfit/core/quote.h"

const char *bem_quote(const char *s, size_t len, char *out)
{
    size_t o = 0, i = 0;
    for (; i < len && i < 40; i++) {
        unsigned char ch = (unsigned char)s[i];
        if (ch < 0x20 || ch == 0x7f) o += (size_t)snprintf(out + o, 5, "\\x%02x", ch);
        else out[o++] = (char)ch;
    }
    if (i < len) {
        /* Drop a multi-byte character the cut went through. */
        size_t k = o;
        while (k > 0 && ((unsigned char)out[k - 1] & 0xC0) == 0x80) k--;
        if (k > 0 && (unsigned char)out[k - 1] >= 0xC0) {
            unsigned char lead = (unsigned char)out[k - 1];
            size_t need = lead >= 0xF0 ? 4 : lead >= 0xE0 ? 3 : 2;
            if (o - (k - 1) < need) o = k - 1;
        }
        memcpy(out + o, "...", 3);
        o += 3;
    }
    out[o] = '\0';
    return out;
}
