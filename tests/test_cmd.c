/* Command language: a table of bad inputs, each answered with its ERR code and leaving the
 * whole parameter set (the `params` listing) exactly as it was; plus the good paths. */
#include <string.h>

#include "firmware/link/cmd.h"
#include "firmware/link/scenario.h"
#include "firmware/link/telemetry.h"
#include "tests/check.h"

#include "tests/capture.h"
static struct sim s;

static const char *exec(const char *line)
{
    outlen = 0;
    outbuf[0] = '\0';
    cmd_exec(&s, line, &out);
    return outbuf;
}

/* A listing's room: `params` and `track` take about 8.4 KB; the QEMU image's 128 KB of RAM
 * holds this test's three struct sim and two of these besides outbuf. */
#define LISTING_MAX 12288
static char snapshot[LISTING_MAX];

/* The whole configuration as text: the parameters and the track profile (a listing that does
 * not fit fails the check and is cut, never written past dst). */
static void take_params(char *dst)
{
    exec("params");
    size_t n = strlen(outbuf);
    CHECK(n < LISTING_MAX);
    snprintf(dst, LISTING_MAX, "%s", outbuf);
    n = strlen(dst);
    exec("track");
    CHECK(n + strlen(outbuf) < LISTING_MAX);
    snprintf(dst + n, LISTING_MAX - n, "%s", outbuf);
}

/* line run as text and, from the same state, as prepared (cmd_exec_prepared): 1 if both give
 * the same code and reply and leave the whole struct sim byte for byte the same. */
static int same_as_text(const char *line, const struct cmd_prepared *p, int *rc)
{
    static struct sim start, after_text; /* static: 7 KB each, QEMU's stack is 8 */
    start = s;
    outlen = 0;
    outbuf[0] = '\0';
    int rc_text = cmd_exec(&s, line, &out);
    char want[256];
    snprintf(want, sizeof want, "%s", outbuf);
    after_text = s;
    s = start;
    outlen = 0;
    outbuf[0] = '\0';
    *rc = cmd_exec_prepared(&s, p, &out);
    int same = *rc == rc_text && strcmp(outbuf, want) == 0 && memcmp(&s, &after_text, sizeof s) == 0;
    if (!same) printf("prepared %s: %d %s vs %d %s", line, *rc, outbuf, rc_text, want);
    return same;
}

struct bad {
    const char *line;
    int code;
};

int main(void)
{
    sim_init(&s);
    static char before[LISTING_MAX];
    static char long_line[300];
    memset(long_line, 'a', sizeof long_line - 1);
    memcpy(long_line, "set train.v0 ", 13);
    static const struct bad table[] = {
        {"", ERR_SYNTAX}, {"   ", ERR_SYNTAX}, {"frobnicate", ERR_UNKNOWN_COMMAND},
        {"SET train.v0 10", ERR_UNKNOWN_COMMAND}, {"set", ERR_SYNTAX}, {"set train.v0", ERR_SYNTAX},
        {"set train.v0 10 20", ERR_SYNTAX}, {"set a b c d", ERR_SYNTAX}, {"get", ERR_SYNTAX},
        {"get a b", ERR_SYNTAX}, {"get nosuch", ERR_UNKNOWN_PARAM}, {"set nosuch 1", ERR_UNKNOWN_PARAM},
        {"set train.v0x 1", ERR_UNKNOWN_PARAM}, {"set TRAIN.V0 1", ERR_UNKNOWN_PARAM},
        {"set train.v0 nan", ERR_BAD_VALUE}, {"set train.v0 NaN", ERR_BAD_VALUE},
        {"set train.v0 inf", ERR_BAD_VALUE}, {"set train.v0 -inf", ERR_BAD_VALUE},
        {"set train.v0 infinity", ERR_BAD_VALUE}, {"set train.v0 0x10", ERR_BAD_VALUE},
        {"set train.v0 1e", ERR_BAD_VALUE}, {"set train.v0 1e+", ERR_BAD_VALUE},
        {"set train.v0 .", ERR_BAD_VALUE}, {"set train.v0 -", ERR_BAD_VALUE},
        {"set train.v0 +", ERR_BAD_VALUE}, {"set train.v0 1.2.3", ERR_BAD_VALUE},
        {"set train.v0 10km/h", ERR_BAD_VALUE}, {"set train.v0 1,5", ERR_BAD_VALUE},
        {"set train.v0 --5", ERR_BAD_VALUE}, {"set train.v0 1e99999", ERR_BAD_VALUE},
        {"set train.v0 1e400", ERR_BAD_VALUE}, {"set train.v0 401", ERR_RANGE},
        {"set train.v0 -1", ERR_RANGE}, {"set train.v0 400.001", ERR_RANGE},
        {"set sim.dt 0", ERR_RANGE}, {"set sim.dt 1", ERR_RANGE}, {"set sim.dt -1e-4", ERR_RANGE},
        {"set axle1.mu 1.5", ERR_RANGE}, {"set axle1.mu -1.5", ERR_RANGE},
        {"set disk.count 2.5", ERR_BAD_VALUE}, {"set disk.count 5", ERR_RANGE},
        {"set disk.count -1", ERR_RANGE}, {"set disk.count 99999999999999", ERR_RANGE},
        {"set brake.mode hard", ERR_BAD_VALUE}, {"set brake.mode EMERGENCY", ERR_BAD_VALUE},
        {"set brake.mode 1", ERR_BAD_VALUE}, {"set contact.model hertz", ERR_BAD_VALUE},
        {"set wsp on", ERR_BAD_VALUE}, {"set brake.step 8", ERR_RANGE},
        {"set brake.step x", ERR_BAD_VALUE}, {"set tooth.count 0", ERR_RANGE},
        {"set tooth.count 1001", ERR_RANGE}, {"run now", ERR_SYNTAX}, {"stop 1", ERR_SYNTAX},
        {"params all", ERR_SYNTAX}, {"help me", ERR_SYNTAX}, {"set train.v0 1\x01", ERR_SYNTAX},
        {"set train.v0 \x7f", ERR_SYNTAX}, {"\x1b[A", ERR_SYNTAX}, {"set tr\xc3\xa9in 1", ERR_SYNTAX},
        {"\xff\xfe\xfd", ERR_SYNTAX}, {long_line, ERR_SYNTAX},
        {"track 10", ERR_SYNTAX}, {"track 10 20", ERR_SYNTAX}, {"track 10 20 0.1 5", ERR_SYNTAX},
        {"track clear now", ERR_SYNTAX}, {"track 20 10 0.1", ERR_RANGE},
        {"track 10 10 0.1", ERR_RANGE}, {"track 0 5000 0.1", ERR_RANGE},
        {"track -2000 10 0.1", ERR_RANGE}, {"track 0 10 1.5", ERR_RANGE},
        {"track 0 10 -0.1", ERR_RANGE}, {"track 0 10 nan", ERR_BAD_VALUE},
        {"track 0 1e9 0.1", ERR_RANGE}, {"track x 10 0.1", ERR_BAD_VALUE},
        {"track 0 100 0.1 50 60", ERR_RANGE}, {"track 0 100 0.1 0 0", ERR_RANGE},
        {"track 0 100 0.1 50 0", ERR_RANGE},
        /* physically impossible combination, refused as a whole at run */
        {NULL, 0},
    };
    take_params(before);
    int kinds = 0;
    for (int i = 0; table[i].line; i++) {
        const char *reply = exec(table[i].line);
        char want[24]; /* "ERR %02d " of any int */
        snprintf(want, sizeof want, "ERR %02d ", -table[i].code);
        int ok = strncmp(reply, want, 7) == 0 && strchr(reply, '\n') == reply + strlen(reply) - 1;
        if (!ok) printf("line %d %.40s -> %s", i, table[i].line, reply);
        CHECK(ok);
        take_params(snapshot);
        CHECK(strcmp(snapshot, before) == 0);
        kinds++;
    }
    printf("%d kinds of bad input, each refused with its code and nothing changed\n", kinds);
    CHECK(kinds >= 50);

    /* Good paths. */
    CHECK(strcmp(exec("set train.v0 50"), "OK train.v0 50\n") == 0);
    CHECK(strcmp(exec("get train.v0"), "OK train.v0 50 km/h\n") == 0);
    CHECK(strcmp(exec("set sim.dt 1e-4"), "OK sim.dt 0.0001\n") == 0);
    CHECK(strcmp(exec("set brake.mode constant"), "OK brake.mode constant\n") == 0);
    CHECK(strcmp(exec("set axle1.mu 0.015"), "OK axle1.mu 0.015\n") == 0);
    CHECK(strcmp(exec("  get\taxle1.mu  "), "OK axle1.mu 0.015 -\n") == 0);
    CHECK(strncmp(exec("version"), "OK wsp-plant", 12) == 0);
    CHECK(strncmp(exec("status"), "OK state=idle", 13) == 0);
    /* The track profile: stretches listed as given, cleared; a full profile is refused. */
    static struct wsp_config saved;
    saved = s.cfg;
    CHECK(strcmp(exec("track 100 160 0.05"), "OK track 100 160 0.05\n") == 0);
    CHECK(strcmp(exec("track 0 1000 0.04 100 50"), "OK track 0 1000 0.04 100 50\n") == 0);
    CHECK(strcmp(exec("track"), "track 100 160 0.05\ntrack 0 1000 0.04 100 50\nOK track 2\n") == 0);
    CHECK(strcmp(exec("track clear"), "OK track clear\n") == 0);
    CHECK(strcmp(exec("track"), "OK track 0\n") == 0);
    for (int k = 0; k < ADH_MAX_STRETCHES; k++) CHECK(strncmp(exec("track 1 2 0.1"), "OK", 2) == 0);
    take_params(before);
    CHECK(strncmp(exec("track 3 4 0.1"), "ERR 07 ", 7) == 0);
    take_params(snapshot);
    CHECK(strcmp(snapshot, before) == 0);
    CHECK(strcmp(exec("defaults"), "OK defaults\n") == 0);
    CHECK(strcmp(exec("track"), "OK track 0\n") == 0);
    /* In a run, an axle with axleN.mu -1 meets the profile, one with a value keeps it. */
    CHECK(strncmp(exec("track 0 1000 0.07"), "OK", 2) == 0);
    CHECK(strncmp(exec("set axle2.mu 0.2"), "OK", 2) == 0);
    CHECK(strcmp(exec("run"), "OK run\n") == 0);
    CHECK(strncmp(exec("track clear"), "ERR 05 ", 7) == 0);
    CHECK(strncmp(exec("track 1 2 0.1"), "ERR 05 ", 7) == 0);
    CHECK(strcmp(exec("track"), "track 0 1000 0.07\nOK track 1\n") == 0);
    for (int k = 0; k < 10; k++) sim_step(&s);
    CHECK(s.in.mu[0] == 0.07f && s.in.mu[1] == 0.2f && s.in.mu[3] == 0.30f);
    CHECK(strncmp(exec("set axle2.mu -1"), "OK", 2) == 0);
    CHECK(s.in.mu[1] == 0.30f); /* wheelset 2 starts 2.5 m behind the patch */
    CHECK(strcmp(exec("stop"), "OK stop\n") == 0);
    s.cfg = saved;
    /* Non-physical set refused at run, nothing starts. */
    CHECK(strcmp(exec("set brake.f_spring 20000"), "OK brake.f_spring 20000\n") == 0);
    CHECK(strncmp(exec("set brake.a_piston 0.0001"), "OK", 2) == 0);
    CHECK(strncmp(exec("run"), "ERR 08 ", 7) == 0);
    CHECK(!s.running);
    CHECK(strncmp(exec("set brake.a_piston 0.0314"), "OK", 2) == 0);
    CHECK(strncmp(exec("set brake.f_spring 1500"), "OK", 2) == 0);
    /* While running: live parameters change, others are refused with a reason. */
    CHECK(strcmp(exec("run"), "OK run\n") == 0);
    CHECK(s.running);
    CHECK(strcmp(exec("run"), "ERR 07 already running\n") == 0);
    CHECK(strncmp(exec("set axle2.mu 0.1"), "OK", 2) == 0);
    CHECK(strncmp(exec("set tooth.count 80"), "ERR 05 ", 7) == 0);
    CHECK(strncmp(exec("set car.m_body 30000"), "ERR 05 ", 7) == 0);
    CHECK(strncmp(exec("status"), "OK state=running", 16) == 0);
    CHECK(strcmp(exec("stop"), "OK stop\n") == 0);
    CHECK(strncmp(exec("set tooth.count 80"), "OK", 2) == 0);

    /* Fault injection commands: syntax, ranges, channel B only when enabled, and effect. */
    CHECK(strcmp(exec("fault 1a open"), "OK fault 1a\n") == 0);
    CHECK(strncmp(exec("fault 1b open"), "ERR 07 ", 7) == 0); /* channel B is off */
    CHECK(strncmp(exec("fault 5a open"), "ERR 03 ", 7) == 0);
    CHECK(strncmp(exec("fault 1a missing 5"), "ERR 06 ", 7) == 0);
    CHECK(strncmp(exec("fault 1a teeth 0"), "ERR 04 ", 7) == 0);
    CHECK(strncmp(exec("fault 1a melt"), "ERR 06 ", 7) == 0);
    CHECK(strcmp(exec("fault 2a missing 3 2"), "OK fault 2a\n") == 0);
    CHECK(strcmp(exec("set tooth.count 100"), "OK tooth.count 100\n") == 0);
    CHECK(strcmp(exec("run"), "OK run\n") == 0);
    for (int k = 0; k < 20000 && s.running; k++) sim_step(&s); /* 2 s at 100 km/h: 20 revs */
    /* Open circuit: axle 1 emits only the one transition to its idle level; axle 3 healthy
     * (50 km/h braking for 2 s: about 10 revolutions, 2 edges per tooth); axle 2 misses two of
     * 100 teeth per revolution, so 2 % fewer edges, within one revolution's 4 edges. */
    uint64_t e1 = tooth_edge_count(&s.tooth, 0), e2 = tooth_edge_count(&s.tooth, 2),
             e3 = tooth_edge_count(&s.tooth, 4);
    printf("fault run: edges axle1 %llu, axle2 %llu, axle3 %llu\n", (unsigned long long)e1,
           (unsigned long long)e2, (unsigned long long)e3);
    CHECK(e1 == 1 && e3 > 1500);
    CHECK(fabs((double)e2 - (double)e3 * 0.98) <= 4.0);
    CHECK((tlm_status(&s) & TLM_FAULT_INJ) != 0);
    CHECK(strcmp(exec("fault clear"), "OK fault clear\n") == 0);
    CHECK((tlm_status(&s) & TLM_FAULT_INJ) == 0);
    CHECK(strcmp(exec("stop"), "OK stop\n") == 0);
    /* Each fault argument at the tooth engine's limits (tooth.h: N 1..TOOTH_TEETH_MAX, missing
     * teeth FIRST below N and COUNT up to N, jitter up to TOOTH_JITTER_MAX ticks, any 31-bit
     * seed; N = 1000 here by a wrong-count fault): the limit is taken, one beyond it refused
     * with ERR 04 and the output's fault left as it was. */
    static const struct {
        const char *ok, *over;
    } limits[] = {
        {"fault 1a teeth 1000", "fault 1a teeth 1001"},
        {"fault 1a teeth 1", "fault 1a teeth 0"},
        {"fault 1a missing 999 1000", "fault 1a missing 1000 1"},
        {"fault 1a missing 0 1000", "fault 1a missing 0 1001"},
        {"fault 1a jitter 16777216", "fault 1a jitter 16777217"},
        {"fault 1a jitter 5 2147483646", "fault 1a jitter 5 2147483647"},
        {"fault 1a jitter 5 0", "fault 1a jitter 5 1e10"},
    };
    for (size_t k = 0; k < sizeof limits / sizeof limits[0]; k++) {
        CHECK(strcmp(exec("fault 1a teeth 1000"), "OK fault 1a\n") == 0);
        int ok = strcmp(exec(limits[k].ok), "OK fault 1a\n") == 0;
        if (!ok) printf("limit refused: %s -> %s", limits[k].ok, outbuf);
        CHECK(ok);
        struct tooth_fault held = s.faults[0];
        int over = strncmp(exec(limits[k].over), "ERR 04 ", 7) == 0;
        if (!over) printf("beyond the limit: %s -> %s", limits[k].over, outbuf);
        CHECK(over && memcmp(&held, &s.faults[0], sizeof held) == 0);
    }
    CHECK(s.faults[0].jitter_seed == 0u && s.faults[0].missing_count == 1000u);
    /* `none` clears every kind on the output at once, the others' faults stay */
    CHECK(strcmp(exec("fault 1a missing 3 2"), "OK fault 1a\n") == 0);
    CHECK(strcmp(exec("fault 1a open"), "OK fault 1a\n") == 0);
    CHECK(strcmp(exec("fault 2a low"), "OK fault 2a\n") == 0);
    CHECK(strcmp(exec("fault 1a none"), "OK fault 1a\n") == 0);
    static const struct tooth_fault healthy;
    CHECK(memcmp(&s.faults[0], &healthy, sizeof healthy) == 0);
    CHECK(s.faults[2].drive == TOOTH_DRIVE_STUCK_LOW);
    CHECK(strcmp(exec("fault clear"), "OK fault clear\n") == 0);
    CHECK(memcmp(&s.faults[2], &healthy, sizeof healthy) == 0);
    /* `fault` alone lists every kind in force as the line that sets it again, and changes
     * nothing: typing the listing back gives the same faults byte for byte. */
    CHECK(strcmp(exec("fault"), "OK fault 0\n") == 0);
    CHECK(strcmp(exec("fault 2a missing 3 2"), "OK fault 2a\n") == 0);
    CHECK(strcmp(exec("fault 2a jitter 40 7"), "OK fault 2a\n") == 0);
    CHECK(strcmp(exec("fault 4a teeth 90"), "OK fault 4a\n") == 0);
    CHECK(strcmp(exec("fault 1a open"), "OK fault 1a\n") == 0);
    CHECK(strcmp(exec("fault 3a high"), "OK fault 3a\n") == 0);
    static struct tooth_fault set_faults[TOOTH_MAX_OUTPUTS];
    memcpy(set_faults, s.faults, sizeof set_faults);
    static char listing[512];
    snprintf(listing, sizeof listing, "%s", exec("fault"));
    CHECK(strcmp(listing, "fault 1a open\nfault 2a missing 3 2\nfault 2a jitter 40 7\n"
                          "fault 3a high\nfault 4a teeth 90\nOK fault 4\n") == 0);
    CHECK(memcmp(set_faults, s.faults, sizeof set_faults) == 0);
    CHECK(strcmp(exec("fault clear"), "OK fault clear\n") == 0);
    for (char *ln = strtok(listing, "\n"); ln && strncmp(ln, "OK", 2) != 0; ln = strtok(NULL, "\n"))
        CHECK(strncmp(exec(ln), "OK fault ", 9) == 0);
    CHECK(memcmp(set_faults, s.faults, sizeof set_faults) == 0);
    CHECK(strcmp(exec("fault clear"), "OK fault clear\n") == 0);
    CHECK(strcmp(exec("fault"), "OK fault 0\n") == 0);
    CHECK(strncmp(exec("fault 1a"), "ERR 06 usage", 12) == 0);
    /* stream: rate limits and off */
    CHECK(strcmp(exec("stream 50"), "OK stream 50\n") == 0);
    CHECK(strncmp(exec("stream 0"), "ERR 04 ", 7) == 0);
    CHECK(strncmp(exec("stream 5000"), "ERR 04 ", 7) == 0);
    CHECK(strncmp(exec("stream fast"), "ERR 03 ", 7) == 0);
    CHECK(strcmp(exec("stream off"), "OK stream off\n") == 0);
    /* save / load round trip through the NVM; load refuses while running */
    CHECK(strcmp(exec("set train.v0 77"), "OK train.v0 77\n") == 0);
    CHECK(strcmp(exec("save"), "OK save\n") == 0);
    CHECK(strcmp(exec("defaults"), "OK defaults\n") == 0);
    CHECK(strcmp(exec("get train.v0"), "OK train.v0 100 km/h\n") == 0);
    CHECK(strcmp(exec("load"), "OK load\n") == 0);
    CHECK(strcmp(exec("get train.v0"), "OK train.v0 77 km/h\n") == 0);
    /* a track profile is not in the NVM record: save says so, and how to restore it */
    CHECK(strncmp(exec("track 10 20 0.05"), "OK", 2) == 0);
    CHECK(strcmp(exec("save"), "# save: the track profile is not stored: after load send its "
                               "track lines again (`track` lists them)\nOK save\n") == 0);
    CHECK(strncmp(exec("track clear"), "OK", 2) == 0);
    CHECK(strcmp(exec("save"), "OK save\n") == 0);

    /* Scenario lines: timed events in time order, bad lines counted and refused. */
    struct scenario sc;
    scenario_init(&sc);
    CHECK(scenario_line(&sc, &s, "# comment", &out) == 0);
    CHECK(scenario_line(&sc, &s, "at 2 set axle1.mu 0.2", &out) == 0);
    CHECK(scenario_line(&sc, &s, "at 1 set axle1.mu 0.1", &out) == 0);
    CHECK(scenario_line(&sc, &s, "at x set axle1.mu 0.1", &out) == ERR_BAD_VALUE);
    CHECK(scenario_line(&sc, &s, "at -1 set axle1.mu 0.1", &out) == ERR_RANGE);
    CHECK(scenario_line(&sc, &s, "at 1", &out) == ERR_SYNTAX);
    CHECK(sc.count == 2 && sc.ev[0].t == 1.0f && sc.ev[1].t == 2.0f && sc.errors == 3);

    /* Timed `set` lines are resolved when loaded; at their time they do exactly what the text
     * would do then: the same reply and value. What the text would refuse in a run is
     * refused when loaded, with the text path's code. */
    static const char *const ev_lines[] = {
        "set axle1.mu 0.015", "set  brake.mode   service", "set brake.step 3",
        "set train.v0 80",    /* not live */
        "set axle1.mu 2",     /* out of range */
        "set axle1.mu",       /* syntax */
        "get axle1.mu",       /* not a command of a run */
    };
    static const int ev_code[] = {0, 0, 0, ERR_BUSY, ERR_RANGE, ERR_SYNTAX, ERR_UNKNOWN_COMMAND};
    for (size_t k = 0; k < sizeof ev_lines / sizeof ev_lines[0]; k++) {
        struct cmd_prepared cs;
        int rc_load = cmd_prepare(ev_lines[k], &cs, &out);
        CHECK(rc_load == ev_code[k]);
        int prepared = rc_load == 0;
        for (int running = 0; running <= 1 && prepared; running++) {
            s.running = running;
            config_defaults(&s.cfg);
            char want[256];
            outlen = 0;
            int rc_text = cmd_exec(&s, ev_lines[k], &out);
            snprintf(want, sizeof want, "%s", outbuf);
            struct wsp_config cfg_text = s.cfg;
            config_defaults(&s.cfg);
            outlen = 0;
            outbuf[0] = '\0';
            int rc_prep = cmd_exec_prepared(&s, &cs, &out);
            CHECK(rc_prep == rc_text);
            CHECK(strcmp(outbuf, want) == 0);
            CHECK(memcmp(&s.cfg, &cfg_text, sizeof cfg_text) == 0);
            CHECK(rc_prep == 0);
            s.running = 0;
        }
    }
    /* Live sets during a run reach the model inputs at once (sim_step does not re-read the
     * configuration), by either path. */
    config_defaults(&s.cfg);
    CHECK(strcmp(exec("set brake.mode service"), "OK brake.mode service\n") == 0);
    CHECK(strcmp(exec("run"), "OK run\n") == 0);
    float p_service = s.in.p_demand;
    CHECK(strcmp(exec("set axle2.mu 0.05"), "OK axle2.mu 0.05\n") == 0);
    CHECK(s.in.mu[1] == 0.05f);
    CHECK(strcmp(exec("set brake.mode emergency"), "OK brake.mode emergency\n") == 0);
    CHECK(s.in.p_demand > p_service && s.in.p_demand == config_brake_demand(&s.cfg, &s.consts));
    struct cmd_prepared live;
    CHECK(cmd_prepare("set axle3.mu 0.07", &live, &out) == 0);
    CHECK(cmd_exec_prepared(&s, &live, &out) == 0 && s.in.mu[2] == 0.07f);
    /* Timed `fault` lines likewise: parsed when loaded, applied at their time onto the fault
     * then in force (kinds combine), with the text's reply, faults and tooth engine; a bad
     * line is left to the text path. Here in a run, on an output that already jitters. */
    static const char *const fault_lines[] = {
        "fault 1a missing 0 2", "fault 1a  jitter 40", "fault 1a jitter 40 9", "fault 1a open",
        "fault 1a none",        "fault 2a teeth 50",   "fault clear",
        "fault 1b low",         /* channel B off: ERR_STATE at its time, by both paths */
        "fault 5a open", "fault 1a missing 0 2000", "fault 1a sideways", "fault 1a", /* bad */
    };
    static const int fault_code[] = {0, 0, 0, 0, 0, 0, 0, 0,
                                     ERR_BAD_VALUE, ERR_RANGE, ERR_SYNTAX, ERR_SYNTAX};
    for (size_t k = 0; k < sizeof fault_lines / sizeof fault_lines[0]; k++) {
        struct cmd_prepared fp;
        int rc_load = cmd_prepare(fault_lines[k], &fp, &out);
        CHECK(rc_load == fault_code[k]);
        int prepared = rc_load == 0;
        if (!prepared) continue;
        CHECK(strcmp(exec("fault 1a jitter 7 3"), "OK fault 1a\n") == 0);
        int rc_prep;
        CHECK(same_as_text(fault_lines[k], &fp, &rc_prep));
        CHECK(rc_prep == (k == 7 ? ERR_STATE : 0));
    }
    CHECK(strcmp(exec("fault clear"), "OK fault clear\n") == 0);
    CHECK(strcmp(exec("stop"), "OK stop\n") == 0);

    scenario_init(&sc);
    config_defaults(&s.cfg);
    CHECK(scenario_line(&sc, &s, "at 0 set axle1.mu 0.015", &out) == 0);
    CHECK(scenario_line(&sc, &s, "at 0 set axle1.mu 7", &out) == ERR_RANGE); /* refused now */
    CHECK(scenario_line(&sc, &s, "at 0 fault 3a missing 4 1", &out) == 0);
    CHECK(sc.count == 2 && sc.ev[0].prep.kind == CMD_PREP_SET &&
          sc.ev[1].prep.kind == CMD_PREP_FAULT);
    outlen = 0;
    scenario_dispatch(&sc, &s, &out);
    CHECK(s.cfg.mu[0] == 0.015f && sc.errors == 1 && sc.next == 2);
    CHECK(s.faults[4].missing_first == 4 && s.faults[4].missing_count == 1);
    CHECK(strncmp(outbuf, "OK axle1.mu 0.015\nOK fault 3a\n", 31) == 0);

    /* Timed lines are checked when loaded, as they would be checked at their time: a
     * parameter that is not live, a bad value, a command a run cannot take. Nothing is
     * queued for them; each reply names the reason. */
    static const struct {
        const char *line;
        int code;
        const char *reason;
    } timed[] = {
        {"at 1.0 set train.v0 50", ERR_BUSY, "at: only live parameters"},
        {"at 1 set axle1.mu x", ERR_BAD_VALUE, "not a decimal number"},
        {"at 1 set nosuch 1", ERR_UNKNOWN_PARAM, "unknown parameter"},
        {"at 1 set axle1.mu", ERR_SYNTAX, "usage: set"},
        {"at 1 status", ERR_UNKNOWN_COMMAND, "at: COMMAND must be"},
        {"at 1 run", ERR_UNKNOWN_COMMAND, "at: COMMAND must be"},
        {"at 1 stream 1e-9", ERR_RANGE, "stream 0.01..1000 Hz"},
        {"at 1 stop now", ERR_SYNTAX, "this command takes no arguments"},
        {"at 1 fault 1a teeth 2.5", ERR_BAD_VALUE, "fault: arguments are whole numbers"},
        {"at 1 fault 9a open", ERR_BAD_VALUE, "output must be 1a..4a or 1b..4b"},
        {"at 1 fault 0a open", ERR_BAD_VALUE, "output must be 1a..4a or 1b..4b"},
        {"at 1 fault 1c open", ERR_BAD_VALUE, "output must be 1a..4a or 1b..4b"},
        {"at 1 fault 1a sideways", ERR_SYNTAX, "KIND: none | open"},
        {"at 1 fault 1a open 3", ERR_SYNTAX, "KIND: none | open"},
        {"at 1 fault 1a missing 0 1001", ERR_RANGE, "fault missing COUNT 0..1000"},
        {"at 1 fault 1a missing 1000 1", ERR_RANGE, "fault missing FIRST 0..999"},
        {"at 1 fault 1a jitter 16777217", ERR_RANGE, "fault jitter TICKS 0..16777216"},
        {"at 1 fault 1a teeth 0", ERR_RANGE, "fault teeth N 1..1000"},
        {"at 1 fault", ERR_SYNTAX, "usage: fault OUT KIND"},
        {"at 1 stream", ERR_SYNTAX, "usage: stream RATE"},
        {"at 1 stream fast", ERR_BAD_VALUE, "not a decimal number"},
        {"at 1e7 stop", ERR_RANGE, "at: T 0..1000000 s"},
        {"at nan stop", ERR_BAD_VALUE, "not a decimal number"},
    };
    scenario_init(&sc);
    for (size_t i = 0; i < sizeof timed / sizeof timed[0]; i++) {
        outlen = 0;
        outbuf[0] = '\0';
        int rc = scenario_line(&sc, &s, timed[i].line, &out);
        char want[24]; /* "ERR %02d " of any int */
        snprintf(want, sizeof want, "ERR %02d ", -timed[i].code);
        int ok = rc == timed[i].code && strncmp(outbuf, want, 7) == 0 &&
                 strncmp(outbuf + 7, timed[i].reason, strlen(timed[i].reason)) == 0;
        if (!ok) printf("timed %s -> %d %s", timed[i].line, rc, outbuf);
        CHECK(ok);
    }
    CHECK(sc.count == 0 && sc.errors == (int)(sizeof timed / sizeof timed[0]));
    CHECK(sc.lines == (int)(sizeof timed / sizeof timed[0]));
    /* What depends on the final configuration: a channel B fault needs tooth.channel_b 1. */
    scenario_init(&sc);
    CHECK(scenario_line(&sc, &s, "# a comment", &out) == 0);
    CHECK(scenario_line(&sc, &s, "at 2 fault 2b open", &out) == 0);
    int bad_line = 0;
    outlen = 0;
    CHECK(scenario_check(&sc, &s, &bad_line, &out) == ERR_STATE && bad_line == 2);
    CHECK(strncmp(outbuf, "ERR 07 channel B is off", 23) == 0);
    s.cfg.channel_b = 1;
    CHECK(scenario_check(&sc, &s, &bad_line, &out) == 0);
    s.cfg.channel_b = 0;

    /* `at T stream` and `at T stop` are parsed when loaded too: at their time the same reply
     * and state as the text, with no parse in the step. */
    static const char *const run_lines[] = {"stream 20", "stream  off", "stream 0.5e3", "stop"};
    for (size_t k = 0; k < sizeof run_lines / sizeof run_lines[0]; k++) {
        struct cmd_prepared pr;
        CHECK(cmd_prepare(run_lines[k], &pr, &out) == 0);
        CHECK(pr.kind == (k < 3 ? CMD_PREP_STREAM : CMD_PREP_STOP));
        sim_init(&s);
        CHECK(strcmp(exec("run"), "OK run\n") == 0);
        int rc_prep;
        CHECK(same_as_text(run_lines[k], &pr, &rc_prep) && rc_prep == 0);
    }
    sim_init(&s);

    /* The link's `at` forms (scenario_line, for the board, QEMU and host-sim --serve): the
     * queue listed, cleared, refused while running; comments answered with nothing. */
    scenario_init(&sc);
    outlen = 0;
    outbuf[0] = '\0';
    CHECK(scenario_line(&sc, &s, "   # a comment with more than eight words: one two three four", &out) == 0);
    CHECK(scenario_line(&sc, &s, "", &out) == 0 && outlen == 0);
    CHECK(scenario_line(&sc, &s, "  at 2.5   stream 10", &out) == 0);
    CHECK(scenario_line(&sc, &s, "at 1 fault 2a jitter 40 9", &out) == 0);
    CHECK(strcmp(outbuf, "OK at 2.5   stream 10\nOK at 1 fault 2a jitter 40 9\n") == 0);
    outlen = 0;
    CHECK(scenario_line(&sc, &s, "at", &out) == 0);
    CHECK(strcmp(outbuf, "at 1 fault 2a jitter 40 9\nat 2.5 stream 10\nOK at 2\n") == 0);
    CHECK(strcmp(exec("run"), "OK run\n") == 0);
    outlen = 0;
    CHECK(scenario_line(&sc, &s, "at 3 stop", &out) == ERR_BUSY && sc.count == 2);
    CHECK(scenario_line(&sc, &s, "at clear", &out) == ERR_BUSY && sc.count == 2);
    CHECK(strncmp(outbuf, "ERR 05 at: timed events are set up before run\n", 46) == 0);
    /* a run's start: the events from the first again, the counters at 0 */
    sc.next = 2;
    sc.errors = 5;
    s.overruns = 4;
    s.losses.rx_lost = 3;
    scenario_run_start(&sc, &s);
    CHECK(sc.next == 0 && sc.errors == 0 && s.overruns == 0 && s.losses.rx_lost == 0);
    for (int k = 0; k < 30000 && s.running; k++) {
        scenario_dispatch(&sc, &s, &out);
        sim_step(&s);
    }
    CHECK(sc.next == 2 && s.stream_hz == 10.0f && s.faults[2].jitter_ticks == 40 &&
          s.faults[2].jitter_seed == 9);
    CHECK(strcmp(exec("stop"), "OK stop\n") == 0);
    outlen = 0;
    CHECK(scenario_line(&sc, &s, "at clear", &out) == 0 && sc.count == 0);
    CHECK(strcmp(outbuf, "OK at clear\n") == 0);
    CHECK(strcmp(exec("fault clear"), "OK fault clear\n") == 0);
    sim_init(&s);

    /* The ERR-only sink: OK replies dropped, an error as one line with where and line. */
    struct cmd_errors errs = {capture, NULL, "scen.wsp", 12};
    const struct cmd_out err_out = {cmd_errors_write, &errs};
    outlen = 0;
    outbuf[0] = '\0';
    CHECK(cmd_exec(&s, "get train.v0", &err_out) == 0 && outlen == 0);
    CHECK(cmd_exec(&s, "set train.v0 999", &err_out) == ERR_RANGE);
    CHECK(strncmp(outbuf, "scen.wsp:12: ERR 04 ", 20) == 0 && outbuf[outlen - 1] == '\n' &&
          strchr(outbuf, '\n') == outbuf + outlen - 1);
    errs.line = 0;
    outlen = 0;
    CHECK(cmd_exec(&s, "frobnicate", &err_out) == ERR_UNKNOWN_COMMAND);
    CHECK(strcmp(outbuf, "scen.wsp: ERR 01 unknown command (try help)\n") == 0);

    /* The integer formatter against the C library's printf, for every length of 64-bit
     * value in both bases, zero padding, and cut text (snprintf's contract: the length it
     * needs, cut at cap - 1 and NUL-ended). */
    uint64_t x = 1;
    for (int k = 0; k < 400; k++) {
        const uint64_t vals[3] = {x, x - 1, x * 0x9E3779B97F4A7C15ull};
        for (int j = 0; j < 3; j++) {
            char mine[48], ref[48];
            unsigned digits = (unsigned)(k % 23);
            size_t cap = k % 5 == 0 ? (size_t)(7 + k % 13) : sizeof mine;
            size_t n = format_uint(mine, cap, 0, vals[j], 10u, digits);
            int rn = snprintf(ref, cap, "%0*llu", (int)digits, (unsigned long long)vals[j]);
            int ok = n == (size_t)rn && strcmp(mine, ref) == 0;
            n = format_uint(mine, cap, 0, vals[j], 16u, digits);
            rn = snprintf(ref, cap, "%0*llX", (int)digits, (unsigned long long)vals[j]);
            ok = ok && n == (size_t)rn && strcmp(mine, ref) == 0;
            if (!ok) printf("format_uint %llu: %s vs %s\n", (unsigned long long)vals[j], mine, ref);
            CHECK(ok);
        }
        x = x * 3u + (uint64_t)k;
    }
    char at_buf[16] = "ab";
    CHECK(format_uint(at_buf, sizeof at_buf, 2, 4294967296ull, 10u, 1u) == 12 &&
          strcmp(at_buf, "ab4294967296") == 0);
    CHECK(format_uint(at_buf, sizeof at_buf, 2, 0xFFFFFFFFFFFFFFFFull, 10u, 1u) == 22 &&
          strcmp(at_buf, "ab1844674407370") == 0);

    /* Numbers: one rule everywhere (config.h). */
    static const struct {
        const char *text;
        int rc;
        float value;
    } nums[] = {
        {"12", NUM_OK, 12.0f}, {"-0.5", NUM_OK, -0.5f}, {".5", NUM_OK, 0.5f}, {"5.", NUM_OK, 5.0f},
        {"1e-4", NUM_OK, 1e-4f}, {"2E+3", NUM_OK, 2000.0f}, {"+7", NUM_OK, 7.0f},
        {"0e999999999999", NUM_OK, 0.0f}, {"1.2e-38", NUM_OK, 1.2e-38f}, {"3.4e38", NUM_OK, 3.4e38f},
        {"1e-40", NUM_RANGE, 0}, {"1e-50", NUM_RANGE, 0}, {"1e-400", NUM_RANGE, 0},
        {"1e39", NUM_RANGE, 0}, {"1e99999999999", NUM_RANGE, 0}, {"-1e-45", NUM_RANGE, 0},
        {"nan", NUM_SYNTAX, 0}, {"inf", NUM_SYNTAX, 0}, {"0x10", NUM_SYNTAX, 0}, {"1e", NUM_SYNTAX, 0},
        {"1,5", NUM_SYNTAX, 0}, {".", NUM_SYNTAX, 0}, {"", NUM_SYNTAX, 0}, {"1 ", NUM_SYNTAX, 0},
        {"e5", NUM_SYNTAX, 0}, {"1e5.5", NUM_SYNTAX, 0},
    };
    for (size_t i = 0; i < sizeof nums / sizeof nums[0]; i++) {
        float v = -1.0f;
        int rc = parse_float(nums[i].text, &v);
        int ok = rc == nums[i].rc && (rc != NUM_OK || v == nums[i].value);
        if (!ok) printf("number '%s' -> %d %g\n", nums[i].text, rc, (double)v);
        CHECK(ok);
    }
    /* Any number of digits: 100 leading zeros, 100 trailing zeros, 100 zeros behind the
     * point then a 5 and an exponent that brings it back; all exactly 50. */
    char many[160];
    float v = 0.0f;
    long iv = 0;
    snprintf(many, sizeof many, "%0102d", 50);
    CHECK(parse_float(many, &v) == NUM_OK && v == 50.0f);
    CHECK(parse_int(many, &iv) == NUM_OK && iv == 50);
    snprintf(many, sizeof many, "50.%0100d", 0);
    CHECK(parse_float(many, &v) == NUM_OK && v == 50.0f);
    CHECK(parse_int(many, &iv) == NUM_OK && iv == 50);
    snprintf(many, sizeof many, "0.%0100d5e102", 0);
    CHECK(parse_float(many, &v) == NUM_OK && v == 50.0f);
    CHECK(parse_int(many, &iv) == NUM_OK && iv == 50);
    snprintf(many, sizeof many, "5%0100de-100", 0);
    CHECK(parse_float(many, &v) == NUM_OK && v == 5.0f);
    CHECK(parse_int(many, &iv) == NUM_OK && iv == 5);
    /* Integers: the same numbers when whole */
    CHECK(parse_int("1e2", &iv) == NUM_OK && iv == 100);
    CHECK(parse_int("100.0", &iv) == NUM_OK && iv == 100);
    CHECK(parse_int("-3", &iv) == NUM_OK && iv == -3);
    CHECK(parse_int("1.5", &iv) == NUM_NOT_WHOLE);
    CHECK(parse_int("15e-1", &iv) == NUM_NOT_WHOLE);
    CHECK(parse_int("1e-40", &iv) == NUM_RANGE);
    CHECK(parse_int("1e20", &iv) == NUM_OK && iv == 2147483647L);
    /* the replies: the range in ERR 04, the same code for the same fault in a set and a
     * fault argument */
    CHECK(strcmp(exec("set train.v0 401"), "ERR 04 train.v0 0..400 km/h\n") == 0);
    CHECK(strcmp(exec("set axle1.mu 2"), "ERR 04 axle1.mu -1..1\n") == 0);
    CHECK(strcmp(exec("set sim.dt 1"), "ERR 04 sim.dt 1e-5..0.001 s\n") == 0);
    CHECK(strcmp(exec("set tooth.count 1.5"), "ERR 03 not a whole number\n") == 0);
    CHECK(strcmp(exec("set tooth.count 1e2"), "OK tooth.count 100\n") == 0);
    CHECK(strcmp(exec("fault 1a teeth 2.5"), "ERR 03 fault: arguments are whole numbers\n") == 0);
    CHECK(strcmp(exec("fault 1a teeth 0"), "ERR 04 fault teeth N 1..1000\n") == 0);
    CHECK(strcmp(exec("set train.v0 1e-40"), "ERR 03 number beyond float32 (nonzero magnitudes "
                                              "1.2e-38 .. 3.4e38)\n") == 0);
    CHECK(strcmp(exec("set brake.mode hard"), "ERR 03 brake.mode takes off | constant | service"
                                               " | emergency\n") == 0);
    CHECK(strcmp(exec("stream 1e-9"), "ERR 04 stream 0.01..1000 Hz (or off)\n") == 0);
    CHECK(strcmp(exec("stream 1001"), "ERR 04 stream 0.01..1000 Hz (or off)\n") == 0);
    CHECK(strcmp(exec("stream 0.01"), "OK stream 0.01\n") == 0);
    CHECK(strcmp(exec("stream off"), "OK stream off\n") == 0);

    /* Conditions between parameters a real car meets: each refused at run with ERR 08
     * naming it, nothing started; the defaults meet them all. */
    static const struct {
        const char *sets[2];
        const char *reason;
    } cars[] = {
        {{"set car.l1 1", "set car.l2 3"}, "the bogies' inner wheelsets overlap"},
        {{"set car.l1 1.6", NULL}, "the bogies' inner wheelsets overlap"}, /* 2 (1.6-1.25) < 0.86 */
        {{"set car.l2 0.5", "set wheel.radius 0.55"}, "a bogie's wheels overlap"},
        {{"set axle3.diameter 1.2", "set car.l2 0.55"}, "a bogie's wheels overlap"},
        {{"set susp.h_as 1.6", NULL}, "car.h_body must be above susp.h_as"},
        {{"set disk.radius 0.45", NULL}, "disk.radius must be below"},
        {{"set wheelset.inertia 300", NULL}, "wheelset.inertia exceeds"},
        {{"set brake.f_spring 20000", "set brake.a_piston 0.0001"}, "brake.f_spring beats"},
    };
    for (size_t i = 0; i < sizeof cars / sizeof cars[0]; i++) {
        sim_init(&s);
        CHECK(strcmp(exec("run"), "OK run\n") == 0);
        CHECK(strcmp(exec("stop"), "OK stop\n") == 0);
        for (int k = 0; k < 2 && cars[i].sets[k]; k++) CHECK(strncmp(exec(cars[i].sets[k]), "OK", 2) == 0);
        const char *r = exec("run");
        int ok = strncmp(r, "ERR 08 ", 7) == 0 && strncmp(r + 7, cars[i].reason, strlen(cars[i].reason)) == 0;
        if (!ok) printf("car %zu -> %s", i, r);
        CHECK(ok && !s.running);
    }

    /* Limits that depend on other parameters are ERR 04 naming the limit (config_check), at
     * run for the pressures and at set for the live brake.force. */
    sim_init(&s);
    CHECK(strncmp(exec("set brake.p_emergency 900"), "OK", 2) == 0);
    CHECK(strcmp(exec("run"), "ERR 04 brake.p_emergency above 450 kPa (brake.p_max)\n") == 0 && !s.running);
    sim_init(&s);
    CHECK(strncmp(exec("set brake.mode constant"), "OK", 2) == 0);
    CHECK(strncmp(exec("set brake.force 40"), "ERR 04 brake.force above ", 25) == 0);
    CHECK(strncmp(exec("run"), "OK run", 6) == 0);

    /* PARAM_UNCOUPLED is true of each parameter marked so: config_check gives the same
     * answer and reason whatever its value, on configurations it accepts and refuses. */
    {
        static const char *const base[][2] = {
            {NULL, NULL},
            {"brake.p_emergency 900", NULL},
            {"brake.mode constant", "brake.force 40"},
            {"brake.mode service", "brake.p_service 900"},
        };
        int marked = 0;
        for (size_t b = 0; b < sizeof base / sizeof base[0]; b++) {
            struct wsp_config ref;
            config_defaults(&ref);
            for (int k = 0; k < 2 && base[b][k]; k++) {
                char name[32];
                const char *sp = strchr(base[b][k], ' ');
                memcpy(name, base[b][k], (size_t)(sp - base[b][k]));
                name[sp - base[b][k]] = '\0';
                const char *why0 = "";
                CHECK(param_set(&ref, name, sp + 1, 0, &why0) == 0);
            }
            const char *why_ref = "";
            int rc_ref = config_check(&ref, &why_ref);
            char reason[160];
            snprintf(reason, sizeof reason, "%s", rc_ref ? why_ref : "");
            CHECK(rc_ref == (b == 0 ? 0 : ERR_RANGE));
            for (size_t i = 0; i < param_count(); i++) {
                const struct param_desc *d = param_at(i);
                if (!(d->flags & PARAM_UNCOUPLED)) continue;
                marked += b == 0;
                for (int e = 0; e < 3; e++) {
                    struct wsp_config c = ref;
                    struct param_value pv = {d, 0.0f, 0};
                    float xv = e == 0 ? d->min : e == 1 ? d->max : 0.5f * (d->min + d->max);
                    pv.f = xv;
                    pv.i = (int32_t)xv;
                    param_store(&c, &pv);
                    const char *why = "";
                    int rc = config_check(&c, &why);
                    CHECK(rc == rc_ref && (rc == 0 || strcmp(why, reason) == 0));
                    const char *why2 = "";
                    CHECK(param_check_combined(&ref, &pv, &why2) == 0);
                }
            }
        }
        CHECK(marked == 5); /* brake.step, axle1..4.mu */
    }

    /* status: the telemetry's status format; before any run the state a run starts from;
     * stop refused when nothing runs; reset clears the run's counters. */
    sim_init(&s);
    CHECK(strcmp(exec("status"), "OK state=idle t=0 v_kmh=100 overruns=0 slips=0 tx_drops=0 "
                                 "reply_drops=0 line_fault_steps=0 stream_hz=0 edges_late=0 "
                                 "edges_dropped=0 capture_dropped=0 overcaptures=0 "
                                 "events_ahead=0 rx_lost=0 rx_errors=0 tx_lost=0 "
                                 "status=0000\n") == 0);
    CHECK(strcmp(exec("stop"), "ERR 07 not running\n") == 0);
    CHECK(strcmp(exec("run"), "OK run\n") == 0);
    s.overruns = 3;
    s.tx_drops = 2;
    s.reply_drops = 1;
    CHECK((tlm_status(&s) & (TLM_OVERRUN | TLM_TX_DROP | TLM_REPLY_DROP)) ==
          (TLM_OVERRUN | TLM_TX_DROP | TLM_REPLY_DROP));
    CHECK(strstr(exec("status"), " status=0249\n") != NULL);
    s.slips = 4;   /* step periods lost: TLM_SLIP, shown in status, cleared by reset */
    CHECK(strstr(exec("status"), " overruns=3 slips=4 ") != NULL);
    CHECK(strstr(exec("status"), " status=0A49\n") != NULL);
    for (int k = 0; k < 100; k++) sim_step(&s);
    CHECK(strcmp(exec("reset"), "OK reset\n") == 0);
    /* reset stops the run and goes back to t = 0 at train.v0 */
    CHECK(!s.running);
    CHECK(strncmp(exec("status"), "OK state=idle t=0 v_kmh=100 overruns=0 slips=0 tx_drops=0 "
                  "reply_drops=1 ", 71) == 0);
    CHECK(strcmp(exec("stop"), "ERR 07 not running\n") == 0);
    return check_report("test_cmd");
}
