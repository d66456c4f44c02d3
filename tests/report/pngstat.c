/*
 * pngstat: is a screenshot blank? Decodes an 8-bit RGB or RGBA PNG (the
 * formats chromium writes) with zlib and prints its size, the number of
 * distinct colours and the share of pixels that are not the most common
 * colour (the background).
 *
 *   pngstat FILE.png [MIN_COLOURS MIN_INK_PERCENT]
 *
 * With the thresholds, exits 1 when the image has fewer distinct colours or
 * less ink than required: a page that failed to render is one flat colour.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "slurp.h"

static uint32_t be32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

static int paeth(int a, int b, int c)
{
    const int p = a + b - c, pa = abs(p - a), pb = abs(p - b), pc = abs(p - c);
    return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

/* Open-addressing set of 24-bit colours with counts. */
typedef struct {
    uint32_t *key, *count;
    size_t cap, n;
} colour_set;

static void set_add(colour_set *s, uint32_t c)
{
    size_t i = (c * 2654435761u) & (s->cap - 1);
    while (s->key[i] != UINT32_MAX && s->key[i] != c) i = (i + 1) & (s->cap - 1);
    if (s->key[i] == UINT32_MAX) {
        s->key[i] = c;
        s->n++;
    }
    s->count[i]++;
}

int main(int argc, char **argv)
{
    if (argc != 2 && argc != 4) {
        fprintf(stderr, "usage: pngstat FILE.png [MIN_COLOURS MIN_INK_PERCENT]\n");
        return 2;
    }
    size_t file_size;
    unsigned char *png = slurp(argv[1], &file_size);
    if (!png) return 1;
    const long size = (long)file_size;
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (size < 33 || memcmp(png, sig, 8) != 0) {
        fprintf(stderr, "%s: not a PNG\n", argv[1]);
        return 1;
    }
    uint32_t w = 0, h = 0;
    int depth = 0, type = 0, interlace = 0;
    unsigned char *idat = NULL;
    size_t nidat = 0;
    for (long off = 8; off + 12 <= size;) {
        const uint32_t len = be32(png + off);
        const unsigned char *tag = png + off + 4, *data = png + off + 8;
        if (off + 12 + (long)len > size) break;
        if (memcmp(tag, "IHDR", 4) == 0) {
            w = be32(data);
            h = be32(data + 4);
            depth = data[8];
            type = data[9];
            interlace = data[12];
        } else if (memcmp(tag, "IDAT", 4) == 0) {
            idat = realloc(idat, nidat + len);
            memcpy(idat + nidat, data, len);
            nidat += len;
        } else if (memcmp(tag, "IEND", 4) == 0) {
            break;
        }
        off += 12 + (long)len;
    }
    if (depth != 8 || (type != 2 && type != 6) || interlace || !w || !h || !idat) {
        fprintf(stderr, "%s: only 8-bit RGB/RGBA, non-interlaced PNG is supported\n", argv[1]);
        return 1;
    }
    const size_t bpp = type == 6 ? 4 : 3, stride = (size_t)w * bpp;
    uLongf raw_len = (uLongf)((stride + 1) * h);
    unsigned char *raw = malloc(raw_len);
    if (!raw || uncompress(raw, &raw_len, idat, (uLong)nidat) != Z_OK || raw_len != (stride + 1) * h) {
        fprintf(stderr, "%s: corrupt image data\n", argv[1]);
        return 1;
    }
    /* Undo the per-row filters (PNG specification, section 9). */
    unsigned char *prev = calloc(stride, 1), *row;
    colour_set set = {0};
    set.cap = 1u << 22;
    set.key = malloc(set.cap * sizeof *set.key);
    set.count = calloc(set.cap, sizeof *set.count);
    if (!prev || !set.key || !set.count) return 1;
    memset(set.key, 0xff, set.cap * sizeof *set.key);
    for (uint32_t y = 0; y < h; y++) {
        const int filter = raw[y * (stride + 1)];
        row = raw + y * (stride + 1) + 1;
        for (size_t i = 0; i < stride; i++) {
            const int a = i >= bpp ? row[i - bpp] : 0, b = prev[i], c = i >= bpp ? prev[i - bpp] : 0;
            int v = row[i];
            switch (filter) {
            case 1: v += a; break;
            case 2: v += b; break;
            case 3: v += (a + b) / 2; break;
            case 4: v += paeth(a, b, c); break;
            default: break;
            }
            row[i] = (unsigned char)v;
        }
        for (uint32_t x = 0; x < w; x++) {
            const unsigned char *px = row + (size_t)x * bpp;
            set_add(&set, (uint32_t)px[0] << 16 | (uint32_t)px[1] << 8 | px[2]);
        }
        memcpy(prev, row, stride);
    }
    uint32_t top = 0;
    for (size_t i = 0; i < set.cap; i++)
        if (set.key[i] != UINT32_MAX && set.count[i] > top) top = set.count[i];
    const double ink = 100.0 * (1.0 - (double)top / ((double)w * (double)h));
    printf("%s: %ux%u, %zu colours, %.1f %% ink\n", argv[1], w, h, set.n, ink);
    int rc = 0;
    if (argc == 4 && ((double)set.n < atof(argv[2]) || ink < atof(argv[3]))) {
        fprintf(stderr, "%s: looks blank (need at least %s colours and %s %% ink)\n", argv[1],
                argv[2], argv[3]);
        rc = 1;
    }
    free(png);
    free(idat);
    free(raw);
    free(prev);
    free(set.key);
    free(set.count);
    return rc;
}
