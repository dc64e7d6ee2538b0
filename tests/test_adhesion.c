/* Track adhesion with recovery (model/adhesion.h), driven by a synthetic plant state: the car
 * moves at constant speed over a patch, each wheel with the creep force and wheel speed the
 * test gives it, so every expectation is a closed form of the model's definition. */
#include "model/adhesion.h"
#include "tests/check.h"

#include <string.h>

static struct adh_track track; /* 20 KB: not on the stack */

struct drive {
    struct plant_params pp;
    struct adh_params ap;
    struct adh_consts c;
    struct adh_axles a;
    struct plant_state s;
};

/* Default car, patch of mu_d from 100 m to 160 m on mu_c 0.3 rail. */
static void setup(struct drive *d, float mu_d, int recovery, float cell)
{
    memset(d, 0, sizeof *d);
    plant_params_default(&d->pp);
    d->ap.cell = cell;
    d->ap.mu_clean = 0.30f;
    d->ap.e_clean = 2000.0f;
    d->ap.recovery = recovery;
    d->ap.n_stretch = 1;
    d->ap.stretch[0] = (struct adh_stretch){100.0f, 160.0f, mu_d, 0.0f, 0.0f};
    const char *why = "";
    CHECK(adhesion_prepare(&d->ap, &d->pp, &d->c, &why) == 0);
    adhesion_reset(&d->c, &d->ap, &track, &d->a);
}

/* One step at speed v; wheel i has creep force f[i] per wheel and peripheral speed vw[i]. */
static void step(struct drive *d, float v, const float *f, const float *vw)
{
    d->s.v_body = v;
    for (int i = 0; i < PLANT_AXLES; i++) {
        d->s.out[i].f_creep = f[i];
        d->s.out[i].v_wheel = vw[i];
    }
    adhesion_step(&d->c, &track, &d->a, &d->s);
    d->s.x_pos += (int64_t)((double)v * (double)d->pp.dt * (double)PLANT_POS_ONE_M);
    d->s.step++;
}

static double behind(const struct plant_params *pp, int k)
{
    return (k & 1 ? 2.0 * pp->l2 : 0.0) + (k & 2 ? 2.0 * pp->l1 : 0.0);
}

/* The cell axle j of the car at x is in, -1 off the cells (adhesion.h's definition). */
static int32_t ref_cell_at(const struct adh_consts *c, int j, int64_t x)
{
    const int64_t rel = x - c->origin - c->behind[j];
    if (rel < 0) return -1;
    const int64_t k = rel / c->cell_units;
    return k < c->n_cells ? (int32_t)k : -1;
}

/* 5. Which axle enters which cell in which step, against the definition: in each step the
 * lowest-numbered axle that is not in the cell it has takes the cell it is in, one axle a
 * step. A walk of steps up to an eighth of a cell with reversals, off both ends of the cells,
 * on the default car and on one whose four axles cross their bounds together (l2, l1 whole
 * cells); after a step without an entry and no cell left for its lam[] slot the nearest
 * bounds are the axles' (exact). The wheels dissipate a random energy every step, so the
 * cells' energies change between a slot's filling and the next entry (reversals): every
 * entered cell's mu is the one adhesion_cell_mu works out, and *hits counts the entries that
 * took 1 - lambda from a slot. Returns the steps that differed. */
static int walk_cases(float l1, float l2, float cell, int *hits)
{
    static struct drive d;
    memset(&d, 0, sizeof d);
    plant_params_default(&d.pp);
    if (l1 > 0.0f) {
        d.pp.l1 = l1;
        d.pp.l2 = l2;
    }
    d.ap = (struct adh_params){cell, 0.30f, 2000.0f, 1, 1, {{0.0f, 900.0f, 0.05f, 0.0f, 0.0f}}};
    const char *why = "";
    CHECK(adhesion_prepare(&d.ap, &d.pp, &d.c, &why) == 0);
    adhesion_reset(&d.c, &d.ap, &track, &d.a);
    int32_t ref[PLANT_AXLES];
    for (int j = 0; j < PLANT_AXLES; j++) ref[j] = d.a.cell[j];
    uint32_t rnd = 2024u;
    int bad = 0, entered = 0, reversals = 0, last_dir = 1;
    const long n = 4 * (long)ADH_MAX_CELLS * 10;
    for (long k = 0; k < n; k++) {
        rnd = rnd * 1103515245u + 12345u;
        /* drifting back over the first tenth (off the start), then forward off the far end */
        const int64_t drift = k < n / 10 ? -200 : 300;
        const int64_t dx = ((int64_t)((rnd >> 8) % 2501u) - 1250 + drift) * d.c.cell_units / 10000;
        d.s.x_pos += dx;
        const int dir = dx >= 0 ? 1 : -1;
        reversals += dir != last_dir;
        last_dir = dir;
        d.s.v_body = 1.0f; /* the wheels at rest: |f_creep| dt each */
        for (int j = 0; j < PLANT_AXLES; j++) {
            rnd = rnd * 1103515245u + 12345u;
            d.s.out[j].f_creep = (float)(rnd >> 20); /* 0 .. 4095 N */
        }
        int pending = 0;
        for (int j = 0; j < PLANT_AXLES; j++) pending |= d.a.pend[j] != 0;
        const int got = adhesion_step(&d.c, &track, &d.a, &d.s);
        int want = -1;
        for (int j = 0; j < PLANT_AXLES && want < 0; j++) {
            if (ref_cell_at(&d.c, j, d.s.x_pos) != ref[j]) want = j;
        }
        if (want >= 0) {
            ref[want] = ref_cell_at(&d.c, want, d.s.x_pos);
            entered++;
        }
        int same = got == want;
        for (int j = 0; j < PLANT_AXLES; j++) same = same && d.a.cell[j] == ref[j];
        if (want >= 0) {
            same = same && d.a.mu[want] == adhesion_cell_mu(&d.c, &track, ref[want]);
            const int32_t kw = ref[want];
            if (kw >= 0 && track.stretch[kw] != 0u && track.energy[kw] != 0.0f &&
                track.lam[(uint32_t)kw % ADH_LAM_SLOTS].e_bits == fm_float_to_bits(track.energy[kw])) {
                (*hits)++;
            }
        }
        if (got < 0 && pending == 0) {
            /* a step without an entry leaves the nearest bounds exact (adhesion_step's test) */
            int64_t lo_max = d.a.lo[0], hi_min = d.a.hi[0];
            for (int j = 1; j < PLANT_AXLES; j++) {
                lo_max = d.a.lo[j] > lo_max ? d.a.lo[j] : lo_max;
                hi_min = d.a.hi[j] < hi_min ? d.a.hi[j] : hi_min;
            }
            same = same && d.a.lo_max == lo_max && d.a.hi_min == hi_min;
        }
        if (!same && bad++ < 5) {
            printf("walk: step %ld, x %lld: axle %d entered, %d by the definition\n", k,
                   (long long)d.s.x_pos, got, want);
        }
    }
    printf("walk (l1 %.3f, l2 %.3f, cell %.3f m): %ld steps, %d cells entered, %d reversals, "
           "%d differ\n", (double)d.pp.l1, (double)d.pp.l2, (double)cell, n, entered,
           reversals, bad);
    return bad;
}

int main(void)
{
    static struct drive d;
    /* 1/512 m per step: a whole number of steps per cell, so each cell gets exactly the
     * energy of the steps its wheel spent in it (at other speeds +-1 step in 300). */
    const float v = 19.53125f;
    const float n_wheel = 47823.75f; /* default car's static wheel load, N */

    /* 1. A patch entered at speed V is met by wheelset k (axle spacing) / V after wheelset 1:
     * record the step each axle first meets mu_d. Tolerance: one cell entry is at most one
     * step late (one axle per step) plus one step of quantisation. */
    setup(&d, 0.05f, 0, 1.0f);
    float f0[4] = {0, 0, 0, 0}, vw[4] = {v, v, v, v};
    long first[4] = {-1, -1, -1, -1};
    for (long n = 0; n < 120000 && first[3] < 0; n++) {
        step(&d, v, f0, vw);
        for (int i = 0; i < 4; i++) {
            if (first[i] < 0 && d.a.mu[i] == 0.05f) first[i] = n;
        }
    }
    CHECK_NEAR(first[0] * 1e-4, 100.0 / v, 2e-4);
    for (int k = 1; k < 4; k++) {
        CHECK_NEAR((first[k] - first[0]) * 1e-4, behind(&d.pp, k) / v, 2e-4);
    }

    /* 2. A wheel that does not slide does not clean: wheel 1 rolling with no creep force
     * leaves the cells as they were; wheelset 2 meets mu_d exactly. Rolling under emergency
     * braking (6.2 kN per wheel, creepage 7e-4: slip 14 mm/s) dissipates 4.3 J per metre:
     * e^(-4.3/2000) leaves the patch 99.8 % contaminated, so wheelset 2 meets
     * (mu_r - mu_d) (1 - 0.9979) = mu_d + 1.1e-4 (at the patch's middle). */
    setup(&d, 0.05f, 1, 1.0f);
    float min_mu2 = 1.0f, max_mu2 = 0.0f;
    for (long n = 0; n < 100000; n++) {
        step(&d, v, f0, vw);
        if (d.s.x_pos > (int64_t)(110.0 * PLANT_POS_ONE_M) + d.c.behind[1] &&
            d.s.x_pos < (int64_t)(150.0 * PLANT_POS_ONE_M) + d.c.behind[1]) {
            min_mu2 = d.a.mu[1] < min_mu2 ? d.a.mu[1] : min_mu2;
            max_mu2 = d.a.mu[1] > max_mu2 ? d.a.mu[1] : max_mu2;
        }
    }
    CHECK(min_mu2 == 0.05f && max_mu2 == 0.05f);
    setup(&d, 0.05f, 1, 1.0f);
    float f_roll[4] = {6200.0f, 6200.0f, 6200.0f, 6200.0f};
    float vw_roll[4] = {v - 0.014f, v - 0.014f, v - 0.014f, v - 0.014f};
    for (long n = 0; n < 70000; n++) step(&d, v, f_roll, vw_roll);
    /* recovered curve: mu_r = min(r_rec mu_d, mu_c) = 2 x 0.05 (adhesion.r_rec's default) */
    double cleaned = 0.05 + 0.05 * (1.0 - exp(-6200.0 * 0.014 / v / 2000.0));
    CHECK_NEAR(d.a.mu[1], cleaned, 2e-5); /* float sums of 333 steps per cell: 1e-5 */
    CHECK(d.a.mu[1] - 0.05f < 6e-4f);

    /* 3. A locked wheel cleans the patch for the wheelsets behind: wheelset 1 locked
     * (v_wheel = 0) with F = mu_d N dissipates F V per second, F = 2391 J per metre, so
     * wheelset 2 meets mu = mu_r + e^(-F/E0) (mu_d - mu_r) = 0.10 - 0.05 * 0.3026 = 0.0849
     * in every patch cell (mu_r = min(r_rec mu_d, mu_c) = 0.10, the recovered curve), and
     * wheelset 3 (behind a rolling wheelset 2) the same. Both cells
     * at the patch's ends lie wholly inside it (cell boundaries at whole metres). */
    for (int rec = 1; rec >= 0; rec--) {
        setup(&d, 0.05f, rec, 1.0f);
        float f_lock[4] = {0.05f * n_wheel, 0, 0, 0};
        float vw_lock[4] = {0.0f, v, v, v};
        double expect = rec ? 0.10 + exp(-0.05 * n_wheel / 2000.0) * (0.05 - 0.10) : 0.05;
        double worst2 = 0.0, worst3 = 0.0;
        int seen = 0;
        for (long n = 0; n < 100000; n++) {
            step(&d, v, f_lock, vw_lock);
            for (int k = 1; k <= 2; k++) {
                double x = (double)(d.s.x_pos - d.c.behind[k]) / PLANT_POS_ONE_M;
                if (x > 100.5 && x < 159.5) {
                    double e = fabs(d.a.mu[k] - expect);
                    if (k == 1) worst2 = e > worst2 ? e : worst2;
                    else worst3 = e > worst3 ? e : worst3;
                    seen |= k;
                }
            }
        }
        CHECK(seen == 3);
        CHECK(worst2 < 2e-5 && worst3 < 2e-5); /* float sums per cell and e^x: 1e-5 */
        /* Wheelset 1 itself met the patch as it was. */
        CHECK(adhesion_cell_mu(&d.c, &track, adhesion_cell_at(&d.c, 90.5)) == 0.30f);
    }
    /* Cleaning adds up: two locked wheels leave e^(-2F/E0) of the contamination. */
    setup(&d, 0.05f, 1, 0.5f);
    float f_lock2[4] = {0.05f * n_wheel, 0.05f * n_wheel, 0, 0};
    float vw_lock2[4] = {0.0f, 0.0f, v, v};
    for (long n = 0; n < 100000; n++) step(&d, v, f_lock2, vw_lock2);
    CHECK_NEAR(adhesion_cell_mu(&d.c, &track, adhesion_cell_at(&d.c, 130.2)),
               0.10 + exp(-2.0 * 0.05 * n_wheel / 2000.0) * (0.05 - 0.10), 2e-5);

    /* 4. Periodic patches: 50 m at 0.04 every 100 m; cells take the profile at their centre. */
    memset(&d, 0, sizeof d);
    plant_params_default(&d.pp);
    d.ap = (struct adh_params){1.0f, 0.12f, 2000.0f, 0, 1, {{0.0f, 1000.0f, 0.04f, 100.0f, 50.0f}}};
    const char *why = "";
    CHECK(adhesion_prepare(&d.ap, &d.pp, &d.c, &why) == 0);
    adhesion_reset(&d.c, &d.ap, &track, &d.a);
    CHECK(adhesion_cell_mu(&d.c, &track, adhesion_cell_at(&d.c, 10.5)) == 0.04f);
    CHECK(adhesion_cell_mu(&d.c, &track, adhesion_cell_at(&d.c, 60.5)) == 0.12f);
    CHECK(adhesion_cell_mu(&d.c, &track, adhesion_cell_at(&d.c, 149.5)) == 0.04f);
    CHECK(adhesion_cell_mu(&d.c, &track, adhesion_cell_at(&d.c, 1000.5)) == 0.12f);
    CHECK(adhesion_cell_mu(&d.c, &track, adhesion_cell_at(&d.c, -1.5)) == 0.12f);
    /* 4 km at 1 m cells fits; a stretch beyond the cells is refused with its reason. */
    CHECK(adhesion_reach_m(&d.ap, &d.pp) > 4000.0f);
    d.ap.stretch[0].x1 = 5000.0f;
    struct adh_consts before = d.c;
    CHECK(adhesion_prepare(&d.ap, &d.pp, &d.c, &why) == ERR_INVALID && strlen(why) > 10);
    CHECK(memcmp(&before, &d.c, sizeof before) == 0);
    int hits = 0;
    CHECK(walk_cases(8.7f, 1.27f, 1.0f, &hits) == 0);
    CHECK(walk_cases(8.75f, 1.25f, 0.25f, &hits) == 0);
    printf("walk: %d entries took 1 - lambda from a slot\n", hits);
    CHECK(hits > 1000);
    return check_report("test_adhesion");
}
