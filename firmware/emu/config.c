#include "firmware/emu/config.h"

#include <math.h>
#include <string.h>

static const char *const brake_modes[] = {"off", "constant", "service", "emergency", NULL};
static const char *const contact_models[] = {"kalker", "polach", NULL};
static const char *const polach_sets[] = {"dry", "wet", NULL};
static const char *const wsp_modes[] = {"off", "ref", NULL};
/* The virtual ASCU's variants, in the order of enum vascu_variant (firmware/vascu/vascu.h). */
static const char *const wsp_variants[] = {"ref",          "fixed_slope",   "timer_reset",
                                           "dump_only",    "oversensitive", "no_plausibility",
                                           NULL};
static const char *const spring_models[] = {"seed", "threshold", NULL};

/* Type and offset of a registry field. The registry reads and writes exactly a float or an
 * int32_t at the offset, so each field's type is checked here at compile time: an int or an
 * enum would have another size on one of the targets (arm-none-eabi's ABI uses the smallest
 * type that holds an enum's values, 1 byte for enum contact_model; x86 uses int). */
#define FIELD_AT(type, field) \
    _Generic(((struct wsp_config *)0)->field, type: offsetof(struct wsp_config, field))
#define FLOAT_AT(field) PARAM_FLOAT, FIELD_AT(float, field)
#define INT_AT(field) PARAM_INT, FIELD_AT(int32_t, field)
#define ENUM_AT(field) PARAM_ENUM, FIELD_AT(int32_t, field)
_Static_assert(sizeof(float) == 4 && sizeof(int32_t) == 4, "registry fields are 4 bytes");

/* The registry: one line per parameter. Ranges are physical plausibility limits for a
 * trailer car and what the integrator is proven stable for (tests/test_plant.c). */
static const struct param_desc params[] = {
    /* Run and scenario */
    {"train.v0", FLOAT_AT(v0_kmh), "km/h", 0.0f, CONFIG_V_MAX_KMH, NULL, 0, "initial train speed"},
    {"brake.mode", ENUM_AT(brake_mode), "-", 0, 0, brake_modes, PARAM_LIVE,
     "brake demand: off | constant (brake.force per disk) | service (brake.step) | emergency"},
    {"brake.force", FLOAT_AT(brake_force_kn), "kN", 0.0f, 40.0f, NULL, PARAM_LIVE,
     "friction force per disk in constant mode, at most what brake.p_max reaches"},
    {"brake.step", INT_AT(brake_step), "-", 0, 7, NULL, PARAM_LIVE | PARAM_UNCOUPLED,
     "service brake step, 0 = released, 7 = full service"},
    {"brake.p_service", FLOAT_AT(p_service_kpa), "kPa", 0.0f, 1000.0f, NULL, 0,
     "cylinder pressure at full service (step 7), at most brake.p_max; steps are linear"},
    {"brake.p_emergency", FLOAT_AT(p_emergency_kpa), "kPa", 0.0f, 1000.0f, NULL, 0,
     "cylinder pressure in emergency, at most brake.p_max"},
    {"axle1.mu", FLOAT_AT(mu[0]), "-", -1.0f, 1.0f, NULL, PARAM_LIVE | PARAM_UNCOUPLED,
     "friction coefficient at wheelset 1 (Polach: mu0); negative = the track's under it"},
    {"axle2.mu", FLOAT_AT(mu[1]), "-", -1.0f, 1.0f, NULL, PARAM_LIVE | PARAM_UNCOUPLED,
     "friction coefficient at wheelset 2; negative = the track's under it"},
    {"axle3.mu", FLOAT_AT(mu[2]), "-", -1.0f, 1.0f, NULL, PARAM_LIVE | PARAM_UNCOUPLED,
     "friction coefficient at wheelset 3; negative = the track's under it"},
    {"axle4.mu", FLOAT_AT(mu[3]), "-", -1.0f, 1.0f, NULL, PARAM_LIVE | PARAM_UNCOUPLED,
     "friction coefficient at wheelset 4; negative = the track's under it"},
    {"track.mu", FLOAT_AT(adh.mu_clean), "-", 0.0f, 1.0f, NULL, 0,
     "friction coefficient of clean rail, outside the stretches of `track` (and once cleaned)"},
    {"track.cell", FLOAT_AT(adh.cell), "m", 0.1f, 10.0f, NULL, 0,
     "cell length of the track profile (4096 cells from one car length behind the start)"},
    {"adhesion.recovery", INT_AT(adh.recovery), "-", 0, 1, NULL, 0,
     "1: energy dissipated by sliding wheels cleans the rail for those behind; 0: plain cells"},
    {"adhesion.e_clean", FLOAT_AT(adh.e_clean), "J/m", 1.0f, 1e7f, NULL, 0,
     "energy per metre of rail leaving 1/e of the contamination (chosen: model/adhesion.h)"},
    {"adhesion.own", INT_AT(plant.contact.own), "-", 0, 1, NULL, 0,
     "1: each wheel's own contact recovers with the energy it dissipates (Florence model)"},
    {"adhesion.tau", FLOAT_AT(plant.contact.tau_own), "m^2/N", 0.0f, 1e-3f, NULL, 0,
     "own contact: lambda = e^(-tau W), W in N/m^2 (chosen: model/adhesion.h)"},
    {"adhesion.t_w", FLOAT_AT(plant.contact.t_own), "s", 0.001f, 100.0f, NULL, 0,
     "own contact: time constant of the specific energy W (chosen: model/adhesion.h)"},
    {"adhesion.r_rec", FLOAT_AT(plant.contact.r_own), "-", 1.0f, 20.0f, NULL, 0,
     "own contact: recovered over degraded friction, at most track.mu (chosen: model/adhesion.h)"},
    {"contact.model", ENUM_AT(plant.contact.model), "-", 0, 0, contact_models, 0,
     "creep force law: kalker (linear, saturated at mu N) | polach (falling friction)"},
    {"contact.polach", ENUM_AT(polach), "-", 0, 0, polach_sets, 0,
     "Polach parameter set (Polach 2005): dry kA=1 kS=0.4 A=0.4 B=0.6 | wet kA=0.3 kS=0.1 A=0.4 B=0.2"},
    {"contact.e", FLOAT_AT(plant.contact.e_young), "Pa", 1e9f, 1e12f, NULL, 0,
     "Young's modulus of wheel and rail"},
    {"contact.poisson", FLOAT_AT(plant.contact.poisson), "-", 0.0f, 0.49f, NULL, 0,
     "Poisson's ratio"},
    {"contact.c11", FLOAT_AT(plant.contact.c11), "-", 0.1f, 20.0f, NULL, 0,
     "Kalker's longitudinal creep coefficient C11"},
    {"contact.v_reg", FLOAT_AT(plant.contact.v_reg), "m/s", 0.001f, 5.0f, NULL, 0,
     "creepage regularisation speed (viscous below it)"},
    {"sim.dt", FLOAT_AT(plant.dt), "s", 1e-5f, 1e-3f, NULL, 0,
     "integration step (the range tests/test_plant.c proves stable through the stop)"},
    {"sim.slow_div", INT_AT(plant.slow_div), "-", 1, PLANT_SLOW_DIV_MAX, NULL, 0,
     "multi-rate step: suspension forces refreshed every N steps, one group share a step, held "
     "between (model/README.md); 1 = every step"},
    {"sim.t_end", FLOAT_AT(t_end), "s", 0.001f, 36000.0f, NULL, 0,
     "end of the run if the car has not stopped"},
    {"sim.v_stop", FLOAT_AT(v_stop_kmh), "km/h", 0.0001f, 5.0f, NULL, 0,
     "train speed below which the car counts as stopped"},
    {"sim.stop_at_rest", INT_AT(stop_at_rest), "-", 0, 1, NULL, 0,
     "1: end the run when the car stops; 0: run on to sim.t_end"},
    {"log.rate", FLOAT_AT(log_rate), "Hz", 0.01f, 100000.0f, NULL, 0,
     "CSV time series rate"},
    {"link.baud", INT_AT(link_baud), "baud", 9600, 2000000, NULL, 0,
     "serial link speed 8N1, from the reply on (rates the UART misses by over 2 % refused)"},
    {"wsp", ENUM_AT(wsp), "-", 0, 0, wsp_modes, 0,
     "WSP controller acting on the dump valves: off (valves stay in fill) | ref"},
    {"wsp.variant", ENUM_AT(wsp_variant), "-", 0, 0, wsp_variants, 0,
     "virtual ASCU with `wsp ref`: the reference or a defective unit (firmware/vascu/README.md)"},
    {"tooth.count", INT_AT(teeth), "-", 1, 1000, NULL, 0,
     "tooth-wheel teeth per revolution (every axle)"},
    {"tooth.channel_b", INT_AT(channel_b), "-", 0, 1, NULL, 0,
     "1: emit a second channel per axle, 90 degrees behind (8 outputs)"},
    {"axle1.diameter", FLOAT_AT(diameter[0]), "m", 0.0f, 1.4f, NULL, 0,
     "wheel diameter of wheelset 1; 0 = 2 * wheel.radius"},
    {"axle2.diameter", FLOAT_AT(diameter[1]), "m", 0.0f, 1.4f, NULL, 0,
     "wheel diameter of wheelset 2; 0 = 2 * wheel.radius"},
    {"axle3.diameter", FLOAT_AT(diameter[2]), "m", 0.0f, 1.4f, NULL, 0,
     "wheel diameter of wheelset 3; 0 = 2 * wheel.radius"},
    {"axle4.diameter", FLOAT_AT(diameter[3]), "m", 0.0f, 1.4f, NULL, 0,
     "wheel diameter of wheelset 4; 0 = 2 * wheel.radius"},
    /* Car body and running gear */
    {"car.m_body", FLOAT_AT(plant.m_body), "kg", 1000.0f, 100000.0f, NULL, 0, "carbody mass"},
    {"car.i_body", FLOAT_AT(plant.i_body), "kg m^2", 1e4f, 1e8f, NULL, 0,
     "carbody pitch inertia"},
    {"car.m_bogie", FLOAT_AT(plant.m_bogie), "kg", 100.0f, 20000.0f, NULL, 0,
     "bogie frame mass"},
    {"car.i_bogie", FLOAT_AT(plant.i_bogie), "kg m^2", 10.0f, 1e5f, NULL, 0,
     "bogie pitch inertia"},
    {"car.m_wheelset", FLOAT_AT(plant.m_ws), "kg", 100.0f, 5000.0f, NULL, 0,
     "wheelset mass with disks"},
    {"wheelset.inertia", FLOAT_AT(plant.i_ws), "kg m^2", 1.0f, 1000.0f, NULL, 0,
     "wheelset spin inertia with disks"},
    {"wheel.radius", FLOAT_AT(wheel_radius), "m", 0.2f, 0.7f, NULL, 0,
     "nominal rolling radius"},
    {"car.l1", FLOAT_AT(plant.l1), "m", 1.0f, 20.0f, NULL, 0,
     "half distance between bogie centres"},
    {"car.l2", FLOAT_AT(plant.l2), "m", 0.5f, 3.0f, NULL, 0, "half bogie wheelbase"},
    {"car.h_body", FLOAT_AT(plant.h_body), "m", 0.5f, 3.0f, NULL, 0,
     "carbody CG height above rail"},
    {"car.h_bogie", FLOAT_AT(plant.h_bogie), "m", 0.2f, 1.5f, NULL, 0,
     "bogie CG height above rail"},
    {"susp.h_as", FLOAT_AT(plant.h_as), "m", 0.2f, 2.0f, NULL, 0, "air spring height"},
    {"susp.h_yd", FLOAT_AT(plant.h_yd), "m", 0.2f, 2.0f, NULL, 0, "yaw damper height"},
    {"susp.h_tl", FLOAT_AT(plant.h_tl), "m", 0.2f, 2.0f, NULL, 0, "traction link height"},
    {"susp.kx_as", FLOAT_AT(plant.kx_as), "N/m", 0.0f, 1e8f, NULL, 0,
     "air spring longitudinal stiffness, per spring"},
    {"susp.cx_as", FLOAT_AT(plant.cx_as), "N s/m", 0.0f, 1e7f, NULL, 0,
     "air spring longitudinal damping, per spring"},
    {"susp.kz_as", FLOAT_AT(plant.kz_as), "N/m", 1e3f, 1e8f, NULL, 0,
     "air spring vertical stiffness, per spring"},
    {"susp.cz_as", FLOAT_AT(plant.cz_as), "N s/m", 0.0f, 1e7f, NULL, 0,
     "air spring vertical damping, per spring"},
    {"susp.cx_yd", FLOAT_AT(plant.cx_yd), "N s/m", 0.0f, 1e7f, NULL, 0,
     "yaw damper longitudinal damping, per damper"},
    {"susp.kx_tl", FLOAT_AT(plant.kx_tl), "N/m", 0.0f, 1e9f, NULL, 0,
     "traction link stiffness, per bogie"},
    {"susp.kx_ps", FLOAT_AT(plant.kx_ps), "N/m", 1e4f, 1e9f, NULL, 0,
     "primary longitudinal stiffness, per axle box"},
    {"susp.cx_ps", FLOAT_AT(plant.cx_ps), "N s/m", 0.0f, 1e7f, NULL, 0,
     "primary longitudinal damping, per axle box"},
    {"susp.kz_ps", FLOAT_AT(plant.kz_ps), "N/m", 1e4f, 1e9f, NULL, 0,
     "primary vertical stiffness, per axle box"},
    {"susp.cz_ps", FLOAT_AT(plant.cz_ps), "N s/m", 0.0f, 1e7f, NULL, 0,
     "primary vertical damping, per axle box"},
    /* Brake */
    {"disk.radius", FLOAT_AT(plant.brake.r_disk), "m", 0.05f, 0.5f, NULL, 0,
     "disk friction radius"},
    {"disk.count", INT_AT(plant.brake.n_disk), "-", 0, 4, NULL, 0, "disks per wheelset"},
    {"brake.mu_pad", FLOAT_AT(plant.brake.mu_pad), "-", 0.05f, 1.0f, NULL, 0,
     "pad/disk friction coefficient"},
    {"brake.a_piston", FLOAT_AT(plant.brake.a_piston), "m^2", 1e-4f, 0.2f, NULL, 0,
     "brake cylinder effective piston area"},
    {"brake.f_spring", FLOAT_AT(plant.brake.f_spring), "N", 0.0f, 20000.0f, NULL, 0,
     "cylinder return spring force at p_max (threshold model: at every stroke)"},
    {"brake.spring_model", ENUM_AT(plant.brake.spring_model), "-", 0, 0, spring_models, 0,
     "return spring: seed (F_spring P/P_max, no threshold) | threshold (F_spring constant)"},
    {"brake.p_max", FLOAT_AT(p_max_kpa), "kPa", 50.0f, 1500.0f, NULL, 0,
     "maximum cylinder pressure"},
    {"brake.v_cyl", FLOAT_AT(v_cyl_l), "L", 0.1f, 100.0f, NULL, 0,
     "air volume of the cylinders one dump valve serves (air-use figures only)"},
    {"brake.lever", FLOAT_AT(plant.brake.lever), "-", 0.1f, 20.0f, NULL, 0,
     "caliper lever ratio"},
    {"brake.eta", FLOAT_AT(plant.brake.eta), "-", 0.1f, 1.0f, NULL, 0,
     "brake rigging efficiency"},
    {"brake.tau_fill", FLOAT_AT(plant.brake.tau_fill), "s", 0.01f, 10.0f, NULL, 0,
     "cylinder fill time constant"},
    {"brake.t_dead", FLOAT_AT(plant.brake.t_dead), "s", 0.0f, 2.0f, NULL, 0,
     "dead time of the brake demand"},
    {"brake.tau_vent", FLOAT_AT(plant.brake.tau_vent), "s", 0.01f, 10.0f, NULL, 0,
     "cylinder vent time constant through the dump valve"},
    {"brake.per_axle", INT_AT(plant.brake.per_axle), "-", 0, 1, NULL, 0,
     "0: one cylinder and dump valve per bogie; 1: per axle"},
    {"air.supply", INT_AT(plant.brake.supply), "-", 0, 1, NULL, 0,
     "1: cylinders fill from the brake supply reservoir (air.*); 0: unlimited supply"},
    {"air.v_res", FLOAT_AT(air_v_res_l), "L", 1.0f, 2000.0f, NULL, 0,
     "brake supply reservoir volume (stated, not measured: model/README.md)"},
    {"air.p_res", FLOAT_AT(air_p_res_kpa), "kPa", 50.0f, 1500.0f, NULL, 0,
     "brake supply reservoir charge pressure"},
    {"air.feed", FLOAT_AT(air_feed_nls), "NL/s", 0.0f, 1000.0f, NULL, 0,
     "feed capacity into the reservoir, litres of free air per second"},
    {"brake.ideal", INT_AT(plant.brake.ideal), "-", 0, 1, NULL, 0,
     "1: ideal brake in the plant, each wheel held at the peak of its adhesion curve (s_ref)"},
};

void config_defaults(struct wsp_config *cfg)
{
    *cfg = (struct wsp_config){0};
    plant_params_default(&cfg->plant);
    cfg->v0_kmh = 100.0f;
    cfg->brake_mode = BRAKE_EMERGENCY;
    cfg->brake_force_kn = 6.0f;
    cfg->brake_step = 7;
    cfg->brake_steps = 7;
    cfg->p_service_kpa = 350.0f;
    cfg->p_emergency_kpa = 400.0f;
    cfg->p_max_kpa = cfg->plant.brake.p_max / 1000.0f;
    for (int i = 0; i < PLANT_AXLES; i++) {
        cfg->mu[i] = -1.0f; /* the track's */
    }
    cfg->adh.mu_clean = 0.30f; /* dry rail braking adhesion */
    cfg->adh.cell = 1.0f;
    cfg->adh.recovery = 1;
    cfg->adh.e_clean = 10000.0f; /* chosen, not published: model/adhesion.h */
    /* Per bogie four brake units of about 1.5 L (8" cylinder, 40 mm stroke, dead volume):
     * an estimate, not a measured figure. */
    cfg->v_cyl_l = 6.0f;
    /* Supply reservoir: stated values for a passenger coach (model/README.md), not sourced. */
    cfg->air_v_res_l = 150.0f;
    cfg->air_p_res_kpa = 800.0f;
    cfg->air_feed_nls = 2.0f;
    cfg->wheel_radius = cfg->plant.r_wheel[0];
    cfg->polach = POLACH_DRY;
    cfg->t_end = 300.0f;
    cfg->v_stop_kmh = 0.01f;
    cfg->stop_at_rest = 1;
    cfg->log_rate = 100.0f;
    cfg->link_baud = 115200;
    cfg->wsp = WSP_OFF;
    cfg->teeth = 100;
    cfg->channel_b = 0;
}

float config_axle_diameter(const struct wsp_config *cfg, int i)
{
    return cfg->diameter[i] > 0.0f ? cfg->diameter[i] : 2.0f * cfg->wheel_radius;
}

size_t param_count(void) { return sizeof params / sizeof params[0]; }

const struct param_desc *param_at(size_t i) { return i < param_count() ? &params[i] : NULL; }

const struct param_desc *param_find(const char *name)
{
    for (size_t i = 0; i < param_count(); i++) {
        if (strcmp(params[i].name, name) == 0) {
            return &params[i];
        }
    }
    return NULL;
}

/* The one number rule (config.h): a decimal read exactly into mant * 10^exp10 with the first
 * 19 significant digits (the rest only move the exponent or, behind the point, are
 * dropped: they cannot change a float32), then scaled in double and rounded to float32. */
#define NUM_F32_MAX 3.4028234663852886e38  /* FLT_MAX */
#define NUM_F32_MIN 1.1754943508222875e-38 /* FLT_MIN, the smallest normal float32 */
#define NUM_EXP_CAP 100000L                /* exponents beyond this saturate */

static int is_digit(char c) { return c >= '0' && c <= '9'; }

static int parse_decimal(const char *s, double *out, int *whole)
{
    const char *p = s;
    int neg = 0;
    if (*p == '+' || *p == '-') {
        neg = *p == '-';
        p++;
    }
    unsigned long long mant = 0;
    int kept = 0, any = 0, nonzero = 0;
    long exp10 = 0;     /* value = mant * 10^exp10 */
    long low = 0;       /* decimal position of the lowest nonzero digit (before the exponent) */
    long int_trail = 0; /* integer digits after the last nonzero one */
    for (; is_digit(*p); p++) {
        any = 1;
        unsigned d = (unsigned)(*p - '0');
        if (d) {
            nonzero = 1;
            int_trail = 0;
        } else {
            int_trail++;
        }
        if (kept < 19 && (mant || d)) {
            mant = mant * 10u + d;
            kept++;
        } else if (mant) {
            exp10++; /* an integer digit beyond the 19th: one decade more */
        }
    }
    low = int_trail;
    if (*p == '.') {
        p++;
        for (long k = 1; is_digit(*p); p++, k++) {
            any = 1;
            unsigned d = (unsigned)(*p - '0');
            if (d) {
                nonzero = 1;
                low = -k;
            }
            if (kept < 19 && (mant || d)) {
                mant = mant * 10u + d;
                kept++;
                exp10--;
            } else if (!mant) {
                exp10--; /* a leading zero behind the point */
            }
        }
    }
    if (!any) return NUM_SYNTAX;
    if (*p == 'e' || *p == 'E') {
        p++;
        int eneg = 0;
        if (*p == '+' || *p == '-') {
            eneg = *p == '-';
            p++;
        }
        if (!is_digit(*p)) return NUM_SYNTAX;
        long e = 0;
        for (; is_digit(*p); p++) {
            if (e < NUM_EXP_CAP) e = e * 10 + (*p - '0');
        }
        exp10 += eneg ? -e : e;
        low += eneg ? -e : e;
    }
    if (*p != '\0') return NUM_SYNTAX;
    *whole = !nonzero || low >= 0;
    if (!nonzero) {
        *out = neg ? -0.0 : 0.0;
        return NUM_OK;
    }
    /* mant has `kept` digits: the value is about 10^(kept - 1 + exp10) */
    long mag = kept - 1 + exp10;
    if (mag > 38 || mag < -38) return NUM_RANGE;
    double v = (double)mant;
    while (exp10 > 0) {
        int k = exp10 > 22 ? 22 : (int)exp10;
        double pw = 1.0;
        for (int i = 0; i < k; i++) pw *= 10.0; /* powers of ten up to 1e22 are exact */
        v *= pw;
        exp10 -= k;
    }
    while (exp10 < 0) {
        int k = -exp10 > 22 ? 22 : (int)-exp10;
        double pw = 1.0;
        for (int i = 0; i < k; i++) pw *= 10.0;
        v /= pw;
        exp10 += k;
    }
    if (v > NUM_F32_MAX || v < NUM_F32_MIN) return NUM_RANGE;
    *out = neg ? -v : v;
    return NUM_OK;
}

int parse_float(const char *s, float *out)
{
    double v;
    int whole;
    int rc = parse_decimal(s, &v, &whole);
    if (rc == NUM_OK) *out = (float)v;
    return rc;
}

int parse_int(const char *s, long *out)
{
    double v;
    int whole;
    int rc = parse_decimal(s, &v, &whole);
    if (rc != NUM_OK) return rc;
    if (!whole) return NUM_NOT_WHOLE;
    /* Whole values beyond 31 bits saturate (see config.h). */
    *out = v > 2147483647.0 ? 2147483647L : v < -2147483647.0 ? -2147483647L : (long)v;
    return NUM_OK;
}

const char *num_error(int rc)
{
    switch (rc) {
    case NUM_RANGE: return "number beyond float32 (nonzero magnitudes 1.2e-38 .. 3.4e38)";
    case NUM_NOT_WHOLE: return "not a whole number";
    default: return "not a decimal number";
    }
}

static size_t put_str(char *buf, size_t cap, size_t at, const char *s)
{
    while (*s) {
        if (at + 1 < cap) {
            buf[at] = *s;
        }
        at++;
        s++;
    }
    if (cap) {
        buf[at < cap ? at : cap - 1] = '\0';
    }
    return at;
}

size_t format_float(float v, char *buf, size_t cap)
{
    /* Seven significant digits, trailing zeros dropped: fixed point for 1e-4 <= |v| < 1e7,
     * exponent form otherwise. Integer arithmetic on a double copy: same text everywhere. */
    size_t at = 0;
    if (cap) buf[0] = '\0';
    if (v != v) return put_str(buf, cap, 0, "nan");
    double d = (double)v;
    if (d < 0.0) {
        at = put_str(buf, cap, at, "-");
        d = -d;
    }
    if (d == 0.0) return put_str(buf, cap, at, "0");
    if (d > 3.5e38) return put_str(buf, cap, at, "inf");
    int e10 = 0;
    while (d >= 10.0) { d /= 10.0; e10++; }
    while (d < 1.0) { d *= 10.0; e10--; }
    unsigned long long m = (unsigned long long)(d * 1e6 + 0.5); /* 7 digits: 1000000..9999999 */
    if (m >= 10000000ull) { m /= 10u; e10++; }
    if (e10 >= -4 && e10 < 7) {
        /* digits d0..d6 with the decimal point after position e10 */
        char dig[8];
        for (int i = 6; i >= 0; i--) { dig[i] = (char)('0' + m % 10u); m /= 10u; }
        dig[7] = '\0';
        int last = 6;
        while (last > 0 && dig[last] == '0' && last > e10) last--;
        char out[24];
        int n = 0;
        if (e10 < 0) {
            out[n++] = '0';
            out[n++] = '.';
            for (int i = 0; i < -e10 - 1; i++) out[n++] = '0';
            for (int i = 0; i <= last; i++) out[n++] = dig[i];
        } else {
            for (int i = 0; i <= last || i <= e10; i++) {
                if (i == e10 + 1) out[n++] = '.';
                out[n++] = i <= 6 ? dig[i] : '0';
            }
        }
        out[n] = '\0';
        return put_str(buf, cap, at, out);
    }
    unsigned long long ip = m / 1000000ull, fp = m % 1000000ull;
    at = format_uint(buf, cap, at, ip, 10u, 1u);
    if (fp) {
        int width = 6;
        while (fp % 10u == 0) { fp /= 10u; width--; }
        at = put_str(buf, cap, at, ".");
        at = format_uint(buf, cap, at, fp, 10u, (unsigned)width);
    }
    at = put_str(buf, cap, at, "e");
    if (e10 < 0) {
        at = put_str(buf, cap, at, "-");
        e10 = -e10;
    }
    return format_uint(buf, cap, at, (uint64_t)e10, 10u, 1u);
}

int param_writable(const struct param_desc *d, int running, const char **why)
{
    if (running && !(d->flags & PARAM_LIVE)) {
        *why = "cannot change while running: stop first";
        return ERR_BUSY;
    }
    return 0;
}

/* "NAME MIN..MAX UNIT", the reason of an ERR 04 (one buffer: replies are made one at a time). */
static const char *range_reason(const struct param_desc *d)
{
    static char why[96];
    char lo[24], hi[24];
    format_float(d->min, lo, sizeof lo);
    format_float(d->max, hi, sizeof hi);
    size_t at = put_str(why, sizeof why, 0, d->name);
    at = put_str(why, sizeof why, at, " ");
    at = put_str(why, sizeof why, at, lo);
    at = put_str(why, sizeof why, at, "..");
    at = put_str(why, sizeof why, at, hi);
    if (strcmp(d->unit, "-") != 0) {
        at = put_str(why, sizeof why, at, " ");
        (void)put_str(why, sizeof why, at, d->unit);
    }
    return why;
}

/* "NAME: a | b | c", the reason of an ERR 03 for a name that is not one of the choices. */
static const char *choices_reason(const struct param_desc *d)
{
    static char why[96];
    size_t at = put_str(why, sizeof why, 0, d->name);
    at = put_str(why, sizeof why, at, " takes");
    for (int i = 0; d->choices[i]; i++) {
        at = put_str(why, sizeof why, at, i ? " | " : " ");
        at = put_str(why, sizeof why, at, d->choices[i]);
    }
    return why;
}

int param_parse(const struct param_desc *d, const char *value, struct param_value *pv,
                const char **why)
{
    pv->d = d;
    switch (d->type) {
    case PARAM_FLOAT: {
        float v;
        int rc = parse_float(value, &v);
        if (rc != NUM_OK) {
            *why = num_error(rc);
            return ERR_BAD_VALUE;
        }
        if (v < d->min || v > d->max) {
            *why = range_reason(d);
            return ERR_RANGE;
        }
        pv->f = v;
        return 0;
    }
    case PARAM_INT: {
        long v;
        int rc = parse_int(value, &v);
        if (rc != NUM_OK) {
            *why = num_error(rc);
            return ERR_BAD_VALUE;
        }
        if ((float)v < d->min || (float)v > d->max) {
            *why = range_reason(d);
            return ERR_RANGE;
        }
        pv->i = (int32_t)v;
        return 0;
    }
    case PARAM_ENUM:
        for (int i = 0; d->choices[i]; i++) {
            if (strcmp(d->choices[i], value) == 0) {
                pv->i = i;
                return 0;
            }
        }
        *why = choices_reason(d);
        return ERR_BAD_VALUE;
    }
    *why = "internal: bad parameter type";
    return ERR_INVALID;
}

void param_store(struct wsp_config *cfg, const struct param_value *pv)
{
    char *field = (char *)cfg + pv->d->offset;
    if (pv->d->type == PARAM_FLOAT) {
        memcpy(field, &pv->f, sizeof pv->f);
    } else {
        memcpy(field, &pv->i, sizeof pv->i);
    }
}

/* Edit distance (insertions, deletions, substitutions) of a and b, both cut at 40 bytes. */
static unsigned edit_distance(const char *a, const char *b)
{
    enum { MAXLEN = 40 };
    unsigned row[MAXLEN + 1];
    size_t lb = strlen(b), la = strlen(a);
    lb = lb > MAXLEN ? MAXLEN : lb;
    la = la > MAXLEN ? MAXLEN : la;
    for (size_t j = 0; j <= lb; j++) row[j] = (unsigned)j;
    for (size_t i = 1; i <= la; i++) {
        unsigned diag = row[0];
        row[0] = (unsigned)i;
        for (size_t j = 1; j <= lb; j++) {
            unsigned up = row[j];
            unsigned best = diag + (a[i - 1] == b[j - 1] ? 0u : 1u);
            if (up + 1u < best) best = up + 1u;
            if (row[j - 1] + 1u < best) best = row[j - 1] + 1u;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

const char *param_unknown_reason(const char *name)
{
    static char why[112];
    const char *best = NULL;
    unsigned best_d = ~0u;
    for (size_t i = 0; i < param_count(); i++) {
        unsigned d = edit_distance(name, params[i].name);
        if (d < best_d) {
            best_d = d;
            best = params[i].name;
        }
    }
    char shown[41];
    size_t n = 0;
    for (; name[n] && n < sizeof shown - 1; n++) shown[n] = name[n];
    shown[n] = '\0';
    size_t at = put_str(why, sizeof why, 0, "unknown parameter '");
    at = put_str(why, sizeof why, at, shown);
    at = put_str(why, sizeof why, at, "' (nearest: ");
    at = put_str(why, sizeof why, at, best ? best : "-");
    (void)put_str(why, sizeof why, at, "; params lists them)");
    return why;
}

int param_resolve(const char *name, const char *value, int running, struct param_value *pv,
                  const char **why)
{
    const struct param_desc *d = param_find(name);
    if (!d) {
        *why = param_unknown_reason(name);
        return ERR_UNKNOWN_PARAM;
    }
    int rc = param_writable(d, running, why);
    return rc ? rc : param_parse(d, value, pv, why);
}

int param_set(struct wsp_config *cfg, const char *name, const char *value, int running,
              const char **why)
{
    struct param_value pv;
    int rc = param_resolve(name, value, running, &pv, why);
    if (rc == 0) param_store(cfg, &pv);
    return rc;
}

size_t param_format(const struct wsp_config *cfg, const struct param_desc *d, char *buf,
                    size_t cap)
{
    const char *field = (const char *)cfg + d->offset;
    int32_t iv;
    float fv;
    switch (d->type) {
    case PARAM_FLOAT:
        memcpy(&fv, field, sizeof fv);
        return format_float(fv, buf, cap);
    case PARAM_INT:
        memcpy(&iv, field, sizeof iv);
        if (iv < 0) {
            size_t at = put_str(buf, cap, 0, "-");
            return format_uint(buf, cap, at, (uint64_t)(-(int64_t)iv), 10u, 1u);
        }
        return format_uint(buf, cap, 0, (uint64_t)iv, 10u, 1u);
    case PARAM_ENUM:
        memcpy(&iv, field, sizeof iv);
        return put_str(buf, cap, 0, d->choices[iv]);
    }
    return put_str(buf, cap, 0, "?");
}

/* Reasons naming a limit: built here, valid until the next check (one caller at a time). */
static char check_reason[80];

static int refuse_above(const char *what, const char *limit, float value, const char *unit)
{
    char num[32];
    size_t at = put_str(check_reason, sizeof check_reason, 0, what);
    at = put_str(check_reason, sizeof check_reason, at, " above ");
    format_float(value, num, sizeof num);
    at = put_str(check_reason, sizeof check_reason, at, num);
    at = put_str(check_reason, sizeof check_reason, at, unit);
    (void)put_str(check_reason, sizeof check_reason, at, limit);
    return ERR_RANGE;
}

int config_check(const struct wsp_config *cfg, const char **why)
{
    struct plant_params p;
    config_to_plant(cfg, &p);
    struct brake_consts bc;
    if (brake_prepare(&p.brake, p.dt, &bc) != 0) {
        return 0; /* not a physical brake at all: sim_start refuses it (ERR 08) */
    }
    int rc = 0;
    /* A relative margin of 1e-6: the reachable maximum as printed is accepted. */
    if (cfg->brake_mode == BRAKE_CONSTANT &&
        cfg->brake_force_kn * 1000.0f > bc.force_max * 1.000001f) {
        rc = refuse_above("brake.force", " kN, the most brake.p_max reaches", bc.force_max / 1000.0f,
                          "");
    } else if (cfg->brake_mode == BRAKE_EMERGENCY && cfg->p_emergency_kpa > cfg->p_max_kpa) {
        rc = refuse_above("brake.p_emergency", " kPa (brake.p_max)", cfg->p_max_kpa, "");
    } else if (cfg->brake_mode == BRAKE_SERVICE && cfg->p_service_kpa > cfg->p_max_kpa) {
        rc = refuse_above("brake.p_service", " kPa (brake.p_max)", cfg->p_max_kpa, "");
    }
    if (rc) *why = check_reason;
    return rc;
}

int param_check_combined(const struct wsp_config *cfg, const struct param_value *pv,
                         const char **why)
{
    if (!(pv->d->flags & PARAM_LIVE) || (pv->d->flags & PARAM_UNCOUPLED)) return 0;
    struct wsp_config tmp = *cfg;
    param_store(&tmp, pv);
    return config_check(&tmp, why);
}

void config_to_plant(const struct wsp_config *cfg, struct plant_params *p)
{
    *p = cfg->plant;
    for (int i = 0; i < PLANT_AXLES; i++) {
        p->r_wheel[i] = 0.5f * config_axle_diameter(cfg, i);
    }
    p->brake.p_max = cfg->p_max_kpa * 1000.0f;
    p->contact.mu_clean = cfg->adh.mu_clean;
    p->brake.v_res = cfg->air_v_res_l * 1e-3f;
    p->brake.p_charge = cfg->air_p_res_kpa * 1000.0f;
    p->brake.q_feed = cfg->air_feed_nls * 1e-3f;
    p->brake.v_cyl = cfg->v_cyl_l * 1e-3f;
    if (cfg->polach == POLACH_WET) {
        contact_polach_wet(&p->contact);
    } else {
        contact_polach_dry(&p->contact);
    }
}

float config_brake_demand(const struct wsp_config *cfg, const struct plant_consts *c)
{
    switch (cfg->brake_mode) {
    case BRAKE_CONSTANT:
        return brake_pressure_for_force(&c->p.brake, &c->brake, cfg->brake_force_kn * 1000.0f);
    case BRAKE_SERVICE:
        return cfg->p_service_kpa * 1000.0f * (float)cfg->brake_step / (float)cfg->brake_steps;
    case BRAKE_EMERGENCY:
        return cfg->p_emergency_kpa * 1000.0f;
    default:
        return 0.0f;
    }
}

size_t config_serialize(const struct wsp_config *cfg, char *buf, size_t cap)
{
    size_t n = 0;
    char val[32];
    for (size_t i = 0; i < param_count(); i++) {
        const struct param_desc *d = param_at(i);
        size_t nl = strlen(d->name);
        size_t vl = param_format(cfg, d, val, sizeof val);
        if (n + nl + vl + 2 > cap) return 0;
        memcpy(buf + n, d->name, nl);
        n += nl;
        buf[n++] = ' ';
        memcpy(buf + n, val, vl);
        n += vl;
        buf[n++] = '\n';
    }
    return n;
}

int config_deserialize(struct wsp_config *cfg, const char *text, size_t len, const char **why)
{
    struct wsp_config tmp = *cfg;
    size_t i = 0;
    while (i < len) {
        char line[96];
        size_t n = 0;
        while (i < len && text[i] != '\n') {
            if (n + 1 >= sizeof line) {
                *why = "stored configuration: line too long";
                return ERR_INVALID;
            }
            line[n++] = text[i++];
        }
        i++;
        line[n] = '\0';
        if (n == 0) continue;
        char *sp = strchr(line, ' ');
        if (!sp) {
            *why = "stored configuration: malformed line";
            return ERR_INVALID;
        }
        *sp = '\0';
        /* A name this version does not know is skipped (stored by a newer or older build). */
        if (!param_find(line)) continue;
        int rc = param_set(&tmp, line, sp + 1, 0, why);
        if (rc) return rc;
    }
    *cfg = tmp;
    return 0;
}

/* ---- the suspension against the step (config_check_step) -------------------------------
 * model/plant.c integrates every suspension element with symplectic Euler and the element's
 * damping taken at the step's start: per step h, v+ = v - h M^-1 (K x + C v), x+ = x + h v+.
 * On one mode of stiffness k, damping c and mass m (a = h c / m, b = h^2 k / m) the step is
 *   [x+, h v+] = [[1 - b, 1 - a], [-b, 1 - a]] [x, h v],  trace 2 - a - b, determinant 1 - a,
 * whose eigenvalues stay inside the unit circle (Jury) exactly while a < 2 and 2 a + b < 4:
 *   h^2 k/m + 2 h c/m < 4,   i.e.   h < 4 / (c/m + sqrt((c/m)^2 + 4 k/m)).
 * k/m and c/m of the car's fastest modes are the largest eigenvalues lambda_K, lambda_C of
 * M^-1/2 K M^-1/2 and M^-1/2 C M^-1/2 over the 13 suspended coordinates (carbody x z theta,
 * each bogie's x z theta, each wheelset's x), K and C summed from the elements exactly as
 * plant.c connects them. With both maxima in one mode the bound holds with equality: it is
 * the stability limit when the stiffest and the most damped mode are one, and on the safe
 * side otherwise. The wheel/rail contact and the pads are implicit (no limit on h), and a
 * wheelset's rolling inertia only adds mass, so neither enters; a 10 % margin on h keeps
 * the modes near the limit from ringing. */
enum { STAB_N = 13, STAB_ELEMS = 16, STAB_CAR = 0, STAB_BOGIE = 3, STAB_WS = 9 };

struct stab_elem {
    float j[STAB_N]; /* relative displacement of the element = j . q */
    float k, c;
    const char *k_name, *c_name; /* the registry parameters behind k and c */
};

static void stab_elem_set(struct stab_elem *e, float k, float c, const char *kn, const char *cn)
{
    for (int i = 0; i < STAB_N; i++) e->j[i] = 0.0f;
    e->k = k;
    e->c = c;
    e->k_name = kn;
    e->c_name = cn;
}

/* The elements of model/plant.c (plant_prepare's connector groups), coordinate by
 * coordinate: a point at (ax, az) from a CG moves by x + az theta, z - ax theta. */
static int stab_elements(const struct plant_params *p, struct stab_elem *e)
{
    int n = 0;
    for (int b = 0; b < PLANT_BOGIES; b++) {
        const int bx = STAB_BOGIE + 3 * b, bz = bx + 1, bt = bx + 2;
        const float ax = (b == 0 ? 1.0f : -1.0f) * p->l1;
        const float h[3] = {p->h_as, p->h_yd, p->h_tl};
        const float k[3] = {2.0f * p->kx_as, 0.0f, p->kx_tl};
        const float c[3] = {2.0f * p->cx_as, 2.0f * p->cx_yd, 0.0f};
        static const char *const kn[3] = {"susp.kx_as", NULL, "susp.kx_tl"};
        static const char *const cn[3] = {"susp.cx_as", "susp.cx_yd", NULL};
        for (int m = 0; m < 3; m++, n++) {
            stab_elem_set(&e[n], k[m], c[m], kn[m], cn[m]);
            e[n].j[STAB_CAR] = 1.0f;
            e[n].j[STAB_CAR + 2] = p->h_body - h[m];
            e[n].j[bx] = -1.0f;
            e[n].j[bt] = -(p->h_bogie - h[m]);
        }
        stab_elem_set(&e[n], 2.0f * p->kz_as, 2.0f * p->cz_as, "susp.kz_as", "susp.cz_as");
        e[n].j[STAB_CAR + 1] = 1.0f;
        e[n].j[STAB_CAR + 2] = -ax;
        e[n].j[bz] = -1.0f;
        n++;
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        const int bx = STAB_BOGIE + 3 * (i / 2), bz = bx + 1, bt = bx + 2;
        const float ax = (i % 2 == 0 ? 1.0f : -1.0f) * p->l2;
        stab_elem_set(&e[n], 2.0f * p->kx_ps, 2.0f * p->cx_ps, "susp.kx_ps", "susp.cx_ps");
        e[n].j[bx] = 1.0f;
        e[n].j[bt] = p->h_bogie - p->r_wheel[i];
        e[n].j[STAB_WS + i] = -1.0f;
        n++;
        stab_elem_set(&e[n], 2.0f * p->kz_ps, 2.0f * p->cz_ps, "susp.kz_ps", "susp.cz_ps");
        e[n].j[bz] = 1.0f;
        e[n].j[bt] = -ax;
        n++;
    }
    return n;
}

/* Largest eigenvalue of the symmetric a (destroyed) by cyclic Jacobi rotations, and its
 * eigenvector in u. */
static float stab_eig_max(float a[STAB_N][STAB_N], float u[STAB_N])
{
    static float v[STAB_N][STAB_N];
    for (int p = 0; p < STAB_N; p++) {
        for (int q = 0; q < STAB_N; q++) v[p][q] = p == q ? 1.0f : 0.0f;
    }
    for (int sweep = 0; sweep < 50; sweep++) {
        float off = 0.0f, diag = 0.0f;
        for (int p = 0; p < STAB_N; p++) {
            diag += a[p][p] * a[p][p];
            for (int q = p + 1; q < STAB_N; q++) off += a[p][q] * a[p][q];
        }
        if (off <= 1e-14f * diag) break;
        for (int p = 0; p < STAB_N; p++) {
            for (int q = p + 1; q < STAB_N; q++) {
                float apq = a[p][q];
                if (apq == 0.0f) continue;
                float theta = (a[q][q] - a[p][p]) / (2.0f * apq);
                float t = 1.0f / (fabsf(theta) + sqrtf(theta * theta + 1.0f));
                if (fabsf(theta) > 1e15f) t = 0.5f / fabsf(theta); /* theta^2 would overflow */
                if (theta < 0.0f) t = -t;
                float c = 1.0f / sqrtf(t * t + 1.0f), s = t * c;
                for (int k = 0; k < STAB_N; k++) {
                    float akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < STAB_N; k++) {
                    float apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < STAB_N; k++) {
                    float vkp = v[k][p], vkq = v[k][q];
                    v[k][p] = c * vkp - s * vkq;
                    v[k][q] = s * vkp + c * vkq;
                }
            }
        }
    }
    int top = 0;
    for (int p = 1; p < STAB_N; p++) top = a[p][p] > a[top][top] ? p : top;
    for (int k = 0; k < STAB_N; k++) u[k] = v[k][top];
    return a[top][top] > 0.0f ? a[top][top] : 0.0f;
}

/* lambda_max of M^-1/2 (sum w_e j_e j_e^T) M^-1/2 (w = k, or c with damping set), and the
 * element that carries most of that mode (its parameter's name in *name). */
static float stab_mode(const struct stab_elem *e, int n, const float *inv_sqrt_m, int damping,
                       const char **name)
{
    static float a[STAB_N][STAB_N];
    float u[STAB_N];
    for (int p = 0; p < STAB_N; p++) {
        for (int q = 0; q < STAB_N; q++) a[p][q] = 0.0f;
    }
    for (int m = 0; m < n; m++) {
        float w = damping ? e[m].c : e[m].k;
        if (w == 0.0f) continue;
        for (int p = 0; p < STAB_N; p++) {
            if (e[m].j[p] == 0.0f) continue;
            for (int q = 0; q < STAB_N; q++) {
                a[p][q] += w * e[m].j[p] * e[m].j[q] * inv_sqrt_m[p] * inv_sqrt_m[q];
            }
        }
    }
    float lambda = stab_eig_max(a, u);
    float best = -1.0f;
    *name = NULL;
    for (int m = 0; m < n; m++) {
        float w = damping ? e[m].c : e[m].k;
        float d = 0.0f;
        for (int p = 0; p < STAB_N; p++) d += e[m].j[p] * inv_sqrt_m[p] * u[p];
        if (w * d * d > best) {
            best = w * d * d;
            *name = damping ? e[m].c_name : e[m].k_name;
        }
    }
    return lambda;
}

float config_step_limit(const struct wsp_config *cfg, const char **name)
{
    struct plant_params p;
    config_to_plant(cfg, &p);
    static struct stab_elem e[STAB_ELEMS];
    int n = stab_elements(&p, e);
    float inv_sqrt_m[STAB_N];
    const float m[STAB_N] = {p.m_body, p.m_body, p.i_body, p.m_bogie, p.m_bogie, p.i_bogie,
                             p.m_bogie, p.m_bogie, p.i_bogie, p.m_ws, p.m_ws, p.m_ws, p.m_ws};
    for (int i = 0; i < STAB_N; i++) inv_sqrt_m[i] = 1.0f / sqrtf(m[i]);
    const char *kn, *cn;
    float lk = stab_mode(e, n, inv_sqrt_m, 0, &kn);
    float lc = stab_mode(e, n, inv_sqrt_m, 1, &cn);
    float h_lim = 4.0f / (lc + sqrtf(lc * lc + 4.0f * lk));
    /* the term that dominates at the limit names the parameter */
    *name = h_lim * h_lim * lk >= 2.0f * h_lim * lc ? kn : cn;
    return h_lim;
}

/* x rounded down to three significant digits (for a reason's text). */
static float round3_down(float x)
{
    float scale = 1.0f;
    while (x * scale < 100.0f) scale *= 10.0f;
    while (x * scale >= 1000.0f) scale /= 10.0f;
    return (float)(int32_t)(x * scale) / scale;
}

int config_check_step(const struct wsp_config *cfg, const char **why)
{
    static char reason[176];
    const char *name = NULL;
    float h_lim = config_step_limit(cfg, &name);
    float h_ok = CONFIG_STEP_MARGIN * h_lim;
    float dt = cfg->plant.dt;
    /* A force held over sim.slow_div steps: the cycle's map obeys the bound at the cycle's
     * length N h (a damper's held force changes v by -N h c / m v per cycle, the bound's 2 h c
     * / m at N h; a spring's gives h_eff^2 = N (N + 1) h^2 / 2, below (N h)^2). */
    float h_cycle = dt * (float)cfg->plant.slow_div;
    if (dt <= h_ok && h_cycle > h_ok) {
        char a[24], b[24];
        format_float(h_cycle, a, sizeof a);
        format_float(round3_down(h_ok), b, sizeof b);
        size_t at = put_str(reason, sizeof reason, 0, "sim.dt x sim.slow_div ");
        at = put_str(reason, sizeof reason, at, a);
        at = put_str(reason, sizeof reason, at, " s above the suspension's stable step ");
        at = put_str(reason, sizeof reason, at, b);
        (void)put_str(reason, sizeof reason, at, " s (10 % margin): lower sim.slow_div");
        *why = reason;
        return ERR_INVALID;
    }
    if (dt <= h_ok) return 0;
    /* the largest 1, 2 or 5 x 10^n at or below h_ok: a whole number of ticks at every
     * timer clock of host-sim --timer-hz */
    float sugg = 1e-3f;
    static const float steps[] = {1e-3f, 5e-4f, 2e-4f, 1e-4f, 5e-5f, 2e-5f, 1e-5f};
    int found = 0;
    for (size_t i = 0; i < sizeof steps / sizeof steps[0]; i++) {
        if (steps[i] <= h_ok) {
            sugg = steps[i];
            found = 1;
            break;
        }
    }
    const struct param_desc *d = name ? param_find(name) : NULL;
    char v[24], a[24], b[24];
    size_t at = 0;
    if (d) {
        param_format(cfg, d, v, sizeof v);
        at = put_str(reason, sizeof reason, at, d->name);
        at = put_str(reason, sizeof reason, at, " ");
        at = put_str(reason, sizeof reason, at, v);
        at = put_str(reason, sizeof reason, at, " ");
        at = put_str(reason, sizeof reason, at, d->unit);
        at = put_str(reason, sizeof reason, at, ": ");
    }
    format_float(dt, a, sizeof a);
    format_float(round3_down(h_ok), b, sizeof b);
    at = put_str(reason, sizeof reason, at, "sim.dt ");
    at = put_str(reason, sizeof reason, at, a);
    at = put_str(reason, sizeof reason, at, " s above the suspension's stable step ");
    at = put_str(reason, sizeof reason, at, b);
    at = put_str(reason, sizeof reason, at, " s (h^2 k/m + 2 h c/m < 4, 10 % margin); ");
    if (found) {
        format_float(sugg, v, sizeof v);
        at = put_str(reason, sizeof reason, at, "sim.dt ");
        at = put_str(reason, sizeof reason, at, v);
        (void)put_str(reason, sizeof reason, at, " takes it");
    } else {
        (void)put_str(reason, sizeof reason, at, "no sim.dt from 1e-05 takes it: lower it");
    }
    *why = reason;
    return ERR_INVALID;
}
