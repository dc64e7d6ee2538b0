/* The board's capture driver (hal/stm32f4/capture.c) on timers in RAM: TIM3 and TIM4 are
 * redirected to two tim_regs_t structures before the driver is included, so its interrupt
 * service and unmask() run on registers the test sets. RAM does not clear CCxIF when CCR is
 * read (RM0090 18.4.5), so the test clears SR itself after each interrupt, as the hardware
 * would. Native only (the fakes below stand in for the pins, the time base and PRIMASK).
 *
 * What it checks: a line whose interrupt is off because its event found the queue full is
 * not serviced when another channel of the same timer interrupts (hal_capture.h: its captures
 * are discarded until unmask()), though its CCxIF is set; unmask() then queues exactly one
 * event for it, stamped now, and counts the capture it discards. Reading it anyway would
 * stamp a capture up to many 65,536-tick extensions late and queue it twice. Then the resync
 * after a flash erase's masked stretch (stm32f4_capture_resync). */
#include "hal/stm32f4/regs.h"

static tim_regs_t fake_tim[2];
#undef TIM3
#undef TIM4
#define TIM3 (&fake_tim[0])
#define TIM4 (&fake_tim[1])
#include "hal/stm32f4/capture.c"

#include "tests/check.h"

static uint64_t fake_now;
static bool fake_level[HAL_CAPTURE_MAX];
const stm32f4_pin_t stm32f4_capture_pins[HAL_CAPTURE_MAX] = {
    {0, 6, 2, 3, 0}, {0, 7, 2, 3, 1}, {1, 0, 2, 3, 2}, {1, 1, 2, 3, 3},
    {1, 6, 2, 4, 0}, {1, 7, 2, 4, 1}, {1, 8, 2, 4, 2}, {1, 9, 2, 4, 3},
};
bool stm32f4_pin_read(const stm32f4_pin_t *p)
{
    return fake_level[(unsigned)(p - stm32f4_capture_pins)];
}
uint64_t stm32f4_timebase_now(void) { return fake_now; }
uint64_t stm32f4_timebase_epoch(void) { return 0u; }
hal_crit_t hal_crit_enter(void) { return 0u; }
void hal_crit_exit(hal_crit_t saved) { (void)saved; }

/* An edge on channel ch of timer t captured at `at` (its low 16 bits in CCR), then the
 * interrupt at fake_now; SR cleared after, as reading CCR would. */
static void edge_irq(unsigned t, uint32_t sr_flags, unsigned ch, uint64_t at)
{
    fake_tim[t].CCR[ch] = (uint16_t)at;
    fake_tim[t].SR = sr_flags;
    service(&fake_tim[t], 4u * t);
    fake_tim[t].SR = 0u;
}

static unsigned queued_for(unsigned line)
{
    unsigned n = 0;
    for (uint32_t i = 0; i < hal_ring_count(&cap.ring); i++) {
        n += cap.queue[(cap.ring.tail + i) & (HAL_CAPTURE_QUEUE - 1u)].line == line;
    }
    return n;
}

int main(void)
{
    hal_ring_init(&cap.ring, HAL_CAPTURE_QUEUE);
    for (unsigned t = 0; t < 2u; t++) {
        fake_tim[t].DIER = TIM_DIER_CCIE(0) | TIM_DIER_CCIE(1) | TIM_DIER_CCIE(2) |
                           TIM_DIER_CCIE(3);
    }
    /* Line 1 fills the queue, one edge every 1000 ticks. */
    for (unsigned i = 0; i < HAL_CAPTURE_QUEUE; i++) {
        fake_now = 1000u * (i + 1u);
        edge_irq(0, TIM_SR_CCIF(1), 1, fake_now - 10u);
    }
    CHECK(hal_ring_count(&cap.ring) == HAL_CAPTURE_QUEUE);
    /* Line 0's edge finds it full: its interrupt off, counted. */
    fake_now += 1000u;
    edge_irq(0, TIM_SR_CCIF(0), 0, fake_now - 10u);
    CHECK((fake_tim[0].DIER & TIM_DIER_CCIE(0)) == 0u);
    CHECK(cap.masked == 1u && cap_stats.masked == 1u && cap_stats.dropped == 1u);
    /* The step takes one event (room for one, less than half: line 0 stays masked). */
    hal_capture_event_t ev;
    CHECK(hal_capture_pop(&ev) && ev.line == 1u);
    CHECK(cap.masked == 1u);
    /* Line 0 keeps toggling with its interrupt off: its CCxIF set, a capture 200,000 ticks
     * old by the time line 1 interrupts. */
    uint64_t stale = fake_now + 10u;
    fake_now = stale + 200000u;
    fake_tim[0].CCR[0] = (uint16_t)stale;
    edge_irq(0, TIM_SR_CCIF(0) | TIM_SR_CCIF(1), 1, fake_now - 10u);
    CHECK(queued_for(0) == 0u);                /* the masked line was not serviced */
    CHECK(queued_for(1) == HAL_CAPTURE_QUEUE); /* line 1's event took the free slot */
    CHECK(cap_stats.masked == 1u);             /* line 0 not masked (and counted) again */
    CHECK((fake_tim[0].DIER & TIM_DIER_CCIE(0)) == 0u);
    /* Line 0's capture is still pending (CCxIF) when the step frees half the queue. */
    fake_tim[0].SR = TIM_SR_CCIF(0);
    fake_level[0] = true;
    fake_now += 5000u;
    for (unsigned i = 0; i < HAL_CAPTURE_QUEUE / 2u; i++) {
        CHECK(hal_capture_pop(&ev) && ev.line == 1u);
    }
    CHECK(cap.masked == 0u && (fake_tim[0].DIER & TIM_DIER_CCIE(0)) != 0u);
    /* One event for line 0, stamped now with its level now; the stale capture discarded. */
    CHECK(queued_for(0) == 1u);
    const hal_capture_event_t *last =
        &cap.queue[(cap.ring.head - 1u) & (HAL_CAPTURE_QUEUE - 1u)];
    CHECK(last->line == 0u && last->tick == fake_now && last->level == 1u);
    CHECK(cap_stats.dropped == 2u && cap_stats.masked == 1u);

    /* A flash erase masked everything for 1.5 s (126,000,000 ticks at 84 MHz): line 2 has
     * a capture pending from its start, far beyond the 16-bit extension. The resync after
     * it discards that capture (counted) and queues line 2's level now; line 3, with nothing
     * pending, gets nothing. Serviced as usual instead, the capture would be stamped some
     * multiple of 65,536 ticks away from its edge. */
    uint32_t before = hal_ring_count(&cap.ring);
    uint64_t erase_start = fake_now;
    fake_now = erase_start + 126000000u;
    fake_tim[0].CCR[2] = (uint16_t)(erase_start + 7u);
    fake_tim[0].SR = TIM_SR_CCIF(2);
    fake_level[2] = true;
    stm32f4_capture_resync();
    CHECK(hal_ring_count(&cap.ring) == before + 1u);
    last = &cap.queue[(cap.ring.head - 1u) & (HAL_CAPTURE_QUEUE - 1u)];
    CHECK(last->line == 2u && last->tick == fake_now && last->level == 1u);
    CHECK(cap_stats.dropped == 3u);

    /* A take: the oldest events in order, at most HAL_CAPTURE_TAKE, the rest left; then the
     * queue is filled by line 1 again, line 3's edge finds it full (masked), and the take that
     * frees half the queue turns line 3 on again with its level now, queued after line 1's. */
    hal_capture_event_t batch[HAL_CAPTURE_TAKE];
    uint32_t count = hal_ring_count(&cap.ring);
    CHECK(count > HAL_CAPTURE_TAKE);
    hal_capture_event_t first = cap.queue[cap.ring.tail & (HAL_CAPTURE_QUEUE - 1u)];
    hal_capture_event_t second = cap.queue[(cap.ring.tail + 1u) & (HAL_CAPTURE_QUEUE - 1u)];
    CHECK(hal_capture_take(batch) == HAL_CAPTURE_TAKE && batch[0].tick == first.tick &&
          batch[0].line == first.line && batch[1].tick == second.tick &&
          batch[1].line == second.line &&
          hal_ring_count(&cap.ring) == count - HAL_CAPTURE_TAKE);
    uint32_t drained = HAL_CAPTURE_TAKE;
    for (unsigned k = hal_capture_take(batch); k != 0u; k = hal_capture_take(batch)) {
        drained += k;
    }
    CHECK(drained == count && hal_ring_count(&cap.ring) == 0u);
    for (unsigned i = 0; i < HAL_CAPTURE_QUEUE; i++) {
        fake_now += 1000u;
        edge_irq(0, TIM_SR_CCIF(1), 1, fake_now - 10u);
    }
    fake_now += 1000u;
    edge_irq(0, TIM_SR_CCIF(3), 3, fake_now - 10u);
    CHECK(cap.masked == (1u << 3) && (fake_tim[0].DIER & TIM_DIER_CCIE(3)) == 0u);
    fake_level[3] = true;
    fake_now += 1000u;
    unsigned taken = 0u;
    while (taken + HAL_CAPTURE_TAKE < HAL_CAPTURE_QUEUE / 2u) {
        taken += hal_capture_take(batch);
    }
    CHECK(cap.masked == (1u << 3));                /* fewer than half free */
    taken += hal_capture_take(batch);
    CHECK(taken == HAL_CAPTURE_QUEUE / 2u && cap.masked == 0u &&
          (fake_tim[0].DIER & TIM_DIER_CCIE(3)) != 0u);
    unsigned n = 0u;
    while (taken < HAL_CAPTURE_QUEUE) {
        n = hal_capture_take(batch);
        taken += n;
    }
    CHECK(taken == HAL_CAPTURE_QUEUE && batch[n - 1u].line == 1u);
    CHECK(hal_capture_take(batch) == 1u && batch[0].line == 3u && batch[0].tick == fake_now &&
          batch[0].level == 1u);
    return check_report("test_hal_capture");
}
