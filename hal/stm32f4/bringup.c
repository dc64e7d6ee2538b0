/* Board bring-up image (make fw-bringup): the HAL alone on real hardware, before the
 * application exists, and the link check of the board HAL. Not run under QEMU.
 *
 * On the serial link (115200 8N1, the pinout's USART) it prints the clock source, reset
 * causes and any fault record, then runs the 10 kHz step, which drives pulse output i with a
 * square wave of period (i + 1) ms (edges at exact multiples of the step: a scope shows the
 * timing), and prints every captured drive-line edge. Loop a pulse output back to a capture
 * input to measure the end-to-end constant: "capture - expected" should read the same few
 * ticks every time (input filter 8 ticks + timer synchronisation).
 * Keys: e = echo test, o/c = open/close output 0 (its connect line goes low / high: the
 * interface's series switch opens / closes), w = start a 2 s watchdog (then stop kicking
 * with k), n = NVM save/load round trip (stops the step ~1-2 s), f = UsageFault,
 * r = reset. */
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "hal/common/format.h"
#include "hal/hal_board.h"
#include "hal/hal_capture.h"
#include "hal/hal_fault.h"
#include "hal/hal_nvm.h"
#include "hal/hal_pulse.h"
#include "hal/hal_status.h"
#include "hal/hal_time.h"
#include "hal/hal_uart.h"
#include "hal/hal_wdg.h"

static void put(const char *s) { (void)hal_uart_write(s, strlen(s)); }

static void put_u(uint64_t v)
{
    char buf[21];
    (void)format_uint(buf, sizeof buf, 0u, v, 10u, 1u);
    put(buf);
}

static void put_x(uint32_t v)
{
    char buf[11] = "0x";
    (void)format_uint(buf, sizeof buf, 2u, v, 16u, 8u);
    put(buf);
}

static volatile uint32_t step_max_cycles;
static volatile bool kick = true;

/* Output i toggles every (i + 1) * 5 steps: a (i + 1) ms square wave at 10 kHz. */
void app_step_irq(void)
{
    uint32_t t0 = hal_cycles();
    uint32_t k = hal_step_count() - 1u;           /* this step covers [k P, (k + 1) P) */
    uint64_t start = (uint64_t)k * hal_step_period_ticks();
    for (unsigned i = 0; i < hal_pulse_count(); i++) {
        uint32_t half = 5u * (i + 1u);
        if (k % half == 0u) {
            (void)hal_pulse_push(i, start, ((k / half) & 1u) == 0u);
        }
    }
    if (kick) {
        hal_wdg_kick();
    }
    uint32_t d = hal_cycles() - t0;
    if (d > step_max_cycles) {
        step_max_cycles = d;
    }
}

static void report_fault(void)
{
    hal_fault_record_t r;
    if (!hal_fault_last(&r)) {
        put("no fault record\r\n");
        return;
    }
    put("last fault: ");
    put(hal_fault_name(r.vector));
    put(" pc=");
    put_x(r.pc);
    put(" lr=");
    put_x(r.lr);
    put(" cfsr=");
    put_x(r.cfsr);
    put(" hfsr=");
    put_x(r.hfsr);
    put(" bfar=");
    put_x(r.bfar);
    put(" count=");
    put_u(r.count);
    put("\r\n");
    hal_fault_clear();
}

static void nvm_round_trip(void)
{
    static uint8_t blob[256], back[256];
    for (unsigned i = 0; i < sizeof blob; i++) {
        blob[i] = (uint8_t)(i * 31u + 7u);
    }
    hal_step_stop();
    uint32_t t0 = hal_cycles();
    int rc = hal_nvm_save(blob, sizeof blob);
    uint32_t ms = (hal_cycles() - t0) / (hal_cycles_hz() / 1000u);
    size_t len = 0u;
    int rl = hal_nvm_load(back, sizeof back, &len);
    put("nvm save rc=");
    put_u((uint64_t)(rc < 0 ? -rc : rc));
    put(" in ");
    put_u(ms);
    put(" ms, load rc=");
    put_u((uint64_t)(rl < 0 ? -rl : rl));
    put(memcmp(blob, back, sizeof blob) == 0 && len == sizeof blob ? " match\r\n" : " MISMATCH\r\n");
    hal_pulse_reset();
    (void)hal_step_start(HAL_STEP_RATE_DEFAULT_HZ);
}

int main(void)
{
    int rc = hal_init();
    const hal_clock_info_t *ci = hal_clock_info();
    static const char *const source[] = { "HSE+PLL", "HSI+PLL (HSE failed)", "HSI only (PLL failed)",
                                          "qemu", "host" };
    put("\r\nwsp-plant bring-up on ");
    put(hal_platform());
    put(": clock ");
    put(source[ci->source]);
    put(", sysclk ");
    put_u(ci->sysclk_hz);
    put(" Hz, reset flags ");
    put_x(hal_reset_flags());
    put(rc == HAL_OK ? "\r\n" : " (degraded clock: no step)\r\n");
    report_fault();
    int started = hal_step_start(HAL_STEP_RATE_DEFAULT_HZ);
    uint32_t period = hal_step_period_ticks();
    put(started == HAL_OK ? "step period " : "step refused, period ");
    put_u(period);
    put(" ticks, pulse latency ");
    put_u(hal_pulse_latency_ticks());
    put(" ticks, outputs ");
    put_u(hal_pulse_count());
    put("\r\n");

    uint32_t last_report = 0u;
    for (;;) {
        hal_capture_event_t ev;
        while (hal_capture_pop(&ev)) {
            uint64_t half = 5u * (uint64_t)period;       /* output 0's edge spacing */
            uint64_t expected = (ev.tick - hal_pulse_latency_ticks()) / half * half +
                                hal_pulse_latency_ticks();
            put("cap line ");
            put_u(ev.line);
            put(ev.level ? " high at " : " low at ");
            put_u(ev.tick);
            put(" (loopback from out 0: +");
            put_u(ev.tick - expected);
            put(" ticks)\r\n");
        }
        char ch;
        if (hal_uart_read(&ch, 1u) == 1u) {
            switch (ch) {
            case 'e': put("echo ok\r\n"); break;
            case 'o': hal_pulse_set_open(0u, true); put("out 0 open\r\n"); break;
            case 'c': hal_pulse_set_open(0u, false); put("out 0 driven\r\n"); break;
            case 'w': (void)hal_wdg_start(2000u); put("watchdog 2 s\r\n"); break;
            case 'k': kick = false; put("not kicking: reset within ~1.4-3.8 s\r\n"); break;
            case 'n': nvm_round_trip(); break;
            case 'f': __asm__ volatile("udf #1"); break;
            case 'r': (void)hal_uart_flush(100u); hal_reset();
            default: break;
            }
        }
        if (hal_step_count() - last_report >= 10000u) {     /* once a second */
            last_report = hal_step_count();
            put("steps ");
            put_u(last_report);
            put(", overruns ");
            put_u(hal_step_overruns());
            put(", max step ");
            put_u(step_max_cycles);
            put(" cycles");
            hal_pulse_stats_t ps;
            hal_pulse_stats(0u, &ps);
            put(", out 0: late ");
            put_u(ps.late);
            put(" forced ");
            put_u(ps.forced);
            put(" arm path max ");
            put_u(ps.arm_ticks_max);
            put(" ticks (margin ");
            put_u(HAL_PULSE_LATE_MARGIN);
            put(")\r\n");
        }
        hal_idle();
    }
}
