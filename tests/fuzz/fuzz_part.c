/*
 * libFuzzer harness for the part file parser (bem_part_parse, io/part.h):
 * a part that parses holds exactly the items of its shard, each with its
 * columns, and writes back to the same bytes' meaning (parse of the written
 * part gives the same header and records, bitwise). A failure must come
 * with a one-line message.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bemfit/core/shard.h"
#include "bemfit/io/part.h"

#define FUZZ_HARNESS "fuzz_part"
#include "fuzz.h"
#include "../membuf.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    bem_part p;
    bem_error err = {0};
    if (bem_part_parse("fuzz.part", (const char *)data, size, &p, &err) != BEM_OK) {
        require(err.msg[0] != '\0', "a failure without a message");
        for (const unsigned char *c = (const unsigned char *)err.msg; *c; c++)
            require(*c >= 0x20 && *c != 0x7f, "a control character in a message");
        bem_part_free(&p);
        return 0;
    }
    size_t lo, hi;
    bem_shard_range(p.total, &p.shard, &lo, &hi);
    require(p.lo == lo && p.hi == hi, "a part that does not hold its shard's items");
    require(p.shard.k >= 1 && p.shard.k <= p.shard.n, "a shard outside 1..N");
    require(p.n_cols >= 1 && p.n_cols <= BEM_PART_MAX_COLS, "columns outside 1..max");
    membuf m = {0};
    bem_part q;
    if (bem_part_write(&p, membuf_write, &m, &err) == BEM_OK) {
        require(bem_part_parse("again.part", m.p, m.len, &q, &err) == BEM_OK,
                "a written part that does not parse");
        require(q.total == p.total && q.shard.k == p.shard.k && q.shard.n == p.shard.n &&
                    q.n_args == p.n_args && q.n_inputs == p.n_inputs && q.n_cols == p.n_cols,
                "a written part with another header");
        const size_t nv = (p.hi - p.lo) * (size_t)p.n_cols;
        require(nv == 0 || memcmp(p.rec, q.rec, nv * sizeof *p.rec) == 0,
                "a written part with other records");
        bem_part_free(&q);
    }
    free(m.p);
    bem_part_free(&p);
    return 0;
}
