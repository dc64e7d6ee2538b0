/* Single-producer single-consumer ring indices, for the UART, pulse and capture queues.
 *
 * head and tail are free-running 32-bit counters (they wrap; head - tail is the fill level
 * whatever the wrap), the storage array belongs to the user and has a power-of-two size.
 * The producer only writes head, the consumer only writes tail, so an interrupt and the code
 * it interrupts can share a ring without locking; the barrier keeps the compiler from
 * publishing an index before the slot it covers is written or read (single core: a compiler
 * barrier is enough, the Cortex-M4 does not reorder its own accesses to normal memory). */
#ifndef WSP_HAL_COMMON_RING_H
#define WSP_HAL_COMMON_RING_H

#include <stddef.h>
#include <stdint.h>

typedef struct {
    volatile uint32_t head;   /* next slot to write (producer) */
    volatile uint32_t tail;   /* next slot to read (consumer) */
    uint32_t mask;            /* size - 1 */
} hal_ring_t;

#define HAL_RING_BARRIER() __asm__ volatile("" ::: "memory")

/* size must be a power of two. */
static inline void hal_ring_init(hal_ring_t *r, uint32_t size)
{
    r->head = 0;
    r->tail = 0;
    r->mask = size - 1u;
}

static inline uint32_t hal_ring_count(const hal_ring_t *r) { return r->head - r->tail; }
static inline uint32_t hal_ring_space(const hal_ring_t *r)
{
    return r->mask + 1u - (r->head - r->tail);
}
/* Producer: index of the slot to fill, then hal_ring_push() to publish it. */
static inline uint32_t hal_ring_wr(const hal_ring_t *r) { return r->head & r->mask; }
static inline void hal_ring_push(hal_ring_t *r, uint32_t n)
{
    HAL_RING_BARRIER();
    r->head = r->head + n;
}
/* Consumer: index of the oldest slot, then hal_ring_pop() to release it. */
static inline uint32_t hal_ring_rd(const hal_ring_t *r) { return r->tail & r->mask; }
static inline void hal_ring_pop(hal_ring_t *r, uint32_t n)
{
    HAL_RING_BARRIER();
    r->tail = r->tail + n;
}

/* Byte queues on top: all-or-nothing put (a line is never cut), get up to n. */
static inline size_t hal_bytes_put(hal_ring_t *r, uint8_t *buf, const void *data, size_t n)
{
    const uint8_t *src = (const uint8_t *)data;
    if (n == 0u || n > (size_t)hal_ring_space(r)) {
        return 0u;
    }
    uint32_t h = r->head;
    for (size_t i = 0; i < n; i++) {
        buf[(h + (uint32_t)i) & r->mask] = src[i];
    }
    hal_ring_push(r, (uint32_t)n);
    return n;
}

static inline size_t hal_bytes_get(hal_ring_t *r, const uint8_t *buf, void *out, size_t n)
{
    uint8_t *dst = (uint8_t *)out;
    size_t avail = (size_t)hal_ring_count(r);
    if (n > avail) {
        n = avail;
    }
    uint32_t t = r->tail;
    for (size_t i = 0; i < n; i++) {
        dst[i] = buf[(t + (uint32_t)i) & r->mask];
    }
    hal_ring_pop(r, (uint32_t)n);
    return n;
}

#endif
