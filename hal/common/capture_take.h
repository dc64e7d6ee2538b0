/* The drive-line event queue's take, shared by the board driver (hal/stm32f4/capture.c) and
 * the virtual pin bus (hal/common/vpin.c): the consumer's half of hal_capture_take(). Each
 * keeps its queue (HAL_CAPTURE_QUEUE events on a hal_ring_t) and its masked lines; the caller
 * turns those back on once the take has left half the queue free. */
#ifndef WSP_HAL_COMMON_CAPTURE_TAKE_H
#define WSP_HAL_COMMON_CAPTURE_TAKE_H

#include <stdint.h>

#include "hal/common/ring.h"
#include "hal/hal_capture.h"

/* Up to max of the oldest events of queue[] into ev[0..n), their slots released; n (0: none).
 * The head is read once (a capture interrupt may move it meanwhile) and the slots after it,
 * so an interrupt during the copy writes only slots after the ones taken. */
static inline uint32_t hal_capture_queue_take(const hal_capture_event_t *queue, hal_ring_t *ring,
                                              hal_capture_event_t *ev, uint32_t max)
{
    const uint32_t tail = ring->tail;
    uint32_t n = ring->head - tail;
    if (n == 0u) {
        return 0u;
    }
    HAL_RING_BARRIER();                          /* the slots are read after the head */
    ev[0] = queue[tail & (HAL_CAPTURE_QUEUE - 1u)];
    if (n > 1u) {                                /* the usual take has one */
        n = n < max ? n : max;
        for (uint32_t k = 1u; k < n; k++) {
            ev[k] = queue[(tail + k) & (HAL_CAPTURE_QUEUE - 1u)];
        }
    }
    HAL_RING_BARRIER();
    ring->tail = tail + n;
    return n;
}

#endif
