/* Ring indices and byte queues (hal/common/ring.h): fill levels stay right across the 2^32
 * wrap of the free-running indices, puts are all-or-nothing, gets take what is there. */
#include <string.h>

#include "hal/common/ring.h"
#include "tests/check.h"

int main(void)
{
    hal_ring_t r;
    uint8_t buf[16];
    uint8_t out[32];

    hal_ring_init(&r, 16u);
    CHECK(hal_ring_count(&r) == 0u && hal_ring_space(&r) == 16u);
    CHECK(hal_bytes_put(&r, buf, "hello", 5u) == 5u);
    CHECK(hal_ring_count(&r) == 5u && hal_ring_space(&r) == 11u);
    CHECK(hal_bytes_put(&r, buf, "0123456789AB", 12u) == 0u);   /* 12 > 11: nothing */
    CHECK(hal_ring_count(&r) == 5u);
    CHECK(hal_bytes_put(&r, buf, "0123456789A", 11u) == 11u);   /* exactly full */
    CHECK(hal_ring_space(&r) == 0u);
    CHECK(hal_bytes_put(&r, buf, "x", 1u) == 0u);
    CHECK(hal_bytes_put(&r, buf, "", 0u) == 0u);
    CHECK(hal_bytes_get(&r, buf, out, 3u) == 3u && memcmp(out, "hel", 3u) == 0);
    CHECK(hal_bytes_get(&r, buf, out, 32u) == 13u && memcmp(out, "lo0123456789A", 13u) == 0);
    CHECK(hal_bytes_get(&r, buf, out, 4u) == 0u);

    /* Indices just below the 32-bit wrap: the arithmetic must not care. */
    r.head = r.tail = 0xFFFFFFF8u;
    for (unsigned round = 0; round < 40u; round++) {
        char msg[7];
        for (unsigned k = 0; k < 7u; k++) {
            msg[k] = (char)('a' + (round + k) % 26u);
        }
        CHECK(hal_bytes_put(&r, buf, msg, 7u) == 7u);
        CHECK(hal_ring_count(&r) == 7u);
        CHECK(hal_bytes_get(&r, buf, out, 7u) == 7u && memcmp(out, msg, 7u) == 0);
    }
    CHECK(r.head == r.tail && r.head < 0xFFFFFFF8u);   /* did wrap */

    /* Element rings: slot index then publish. */
    hal_ring_t q;
    uint32_t slots[4];
    hal_ring_init(&q, 4u);
    for (uint32_t i = 0; i < 4u; i++) {
        slots[hal_ring_wr(&q)] = 100u + i;
        hal_ring_push(&q, 1u);
    }
    CHECK(hal_ring_space(&q) == 0u);
    CHECK(slots[hal_ring_rd(&q)] == 100u);
    hal_ring_pop(&q, 1u);
    slots[hal_ring_wr(&q)] = 104u;
    hal_ring_push(&q, 1u);
    uint32_t expect = 101u;
    while (hal_ring_count(&q) != 0u) {
        CHECK(slots[hal_ring_rd(&q)] == expect);
        expect++;
        hal_ring_pop(&q, 1u);
    }
    CHECK(expect == 105u);
    return check_report("test_hal_ring");
}
