#include "model/adhesion.h"

#include "model/fmath.h"

/* Wheelset k's distance behind wheelset 1: 0, 2 l2, 2 l1, 2 l1 + 2 l2 (plant.h numbering). */
static float behind_m(const struct plant_params *pp, int k)
{
    return (k & 1 ? 2.0f * pp->l2 : 0.0f) + (k & 2 ? 2.0f * pp->l1 : 0.0f);
}

/* Cells start a whole number of cells behind wheelset 4's starting point. */
static float origin_m(const struct adh_params *p, const struct plant_params *pp)
{
    float span = behind_m(pp, PLANT_AXLES - 1);
    int32_t n = (int32_t)(span / p->cell) + 1;
    return -(float)n * p->cell;
}

float adhesion_reach_m(const struct adh_params *p, const struct plant_params *pp)
{
    return origin_m(p, pp) + (float)ADH_MAX_CELLS * p->cell;
}

int adhesion_prepare(const struct adh_params *p, const struct plant_params *pp,
                     struct adh_consts *c, const char **why)
{
    if (!(p->cell > 0.0f) || !(p->e_clean > 0.0f)) {
        *why = "track.cell and adhesion.e_clean must be > 0";
        return ERR_INVALID;
    }
    float reach = adhesion_reach_m(p, pp);
    for (int i = 0; i < p->n_stretch; i++) {
        if (p->stretch[i].period > 0.0f && !(p->stretch[i].on >= p->cell)) {
            /* also keeps in_stretch's period count far inside int32 */
            *why = "a track stretch's ON (and PERIOD) is shorter than track.cell: the rail is one"
                   " mu per cell";
            return ERR_INVALID;
        }
        if (p->stretch[i].x1 > reach) {
            *why = "a track stretch ends beyond the cells (4096 x track.cell from 1 car length "
                   "behind the start): longer cells or a shorter profile";
            return ERR_INVALID;
        }
    }
    struct adh_consts k = {0};
    k.cell = p->cell;
    k.inv_cell = 1.0f / p->cell;
    k.mu_clean = p->mu_clean;
    k.r_rec = pp->contact.r_own;
    k.inv_e_clean = 1.0f / p->e_clean;
    k.dt = pp->dt;
    k.recovery = p->recovery;
    k.n_cells = ADH_MAX_CELLS;
    k.origin = (int64_t)((double)origin_m(p, pp) * (double)PLANT_POS_ONE_M);
    for (int i = 0; i < PLANT_AXLES; i++) {
        k.behind[i] = (int64_t)((double)behind_m(pp, i) * (double)PLANT_POS_ONE_M);
    }
    k.cell_units = (int64_t)((double)p->cell * (double)PLANT_POS_ONE_M + 0.5);
    *c = k;
    return 0;
}

/* The cell under a position in plant units relative to the cells' start, -1 outside. */
static int32_t cell_of(const struct adh_consts *c, int64_t rel)
{
    if (rel < 0) return -1;
    int64_t k = rel / c->cell_units;
    return k < c->n_cells ? (int32_t)k : -1;
}

/* Axle i on cell k (or -1 outside): its bounds as car positions. Outside the cells the bound
 * towards them is the first / last cell's and the other one is never reached. */
static void put_on_cell(const struct adh_consts *c, struct adh_axles *a, int i, int32_t k,
                        int64_t rel)
{
    const int64_t start = c->origin + c->behind[i]; /* car position where rel = 0 */
    a->cell[i] = k;
    if (k >= 0) {
        a->lo[i] = start + (int64_t)k * c->cell_units;
        a->hi[i] = a->lo[i] + c->cell_units;
    } else if (rel < 0) {
        a->lo[i] = INT64_MIN;
        a->hi[i] = start;
    } else {
        a->lo[i] = start + (int64_t)c->n_cells * c->cell_units;
        a->hi[i] = INT64_MAX;
    }
}

static int64_t lo_max_of(const struct adh_axles *a)
{
    int64_t m = a->lo[0];
    for (int i = 1; i < PLANT_AXLES; i++) {
        m = a->lo[i] > m ? a->lo[i] : m;
    }
    return m;
}

static int64_t hi_min_of(const struct adh_axles *a)
{
    int64_t m = a->hi[0];
    for (int i = 1; i < PLANT_AXLES; i++) {
        m = a->hi[i] < m ? a->hi[i] : m;
    }
    return m;
}

static void nearest_bounds(struct adh_axles *a)
{
    a->lo_max = lo_max_of(a);
    a->hi_min = hi_min_of(a);
}

int32_t adhesion_cell_at(const struct adh_consts *c, double x)
{
    return cell_of(c, (int64_t)(x * (double)PLANT_POS_ONE_M) - c->origin);
}

/* 1 - lambda for a cell's energy e: lambda by fm_expf_neg, within fm_expf's bound 11
 * instructions fewer (model/fmath.h). */
static inline float one_minus_lambda(const struct adh_consts *c, float e)
{
    return 1.0f - fm_expf_neg(-e * c->inv_e_clean);
}

/* mu met in cell k: mu_d + (1 - lambda) (mu_r - mu_d), exactly mu_d where nothing was
 * dissipated (e^-0 is exactly 1, so the rail no wheel has cleaned skips it: wheelset 1's
 * cells). With a track's lam[] (adhesion_enter), 1 - lambda is taken from its slot when the
 * slot's energy bits are the cell's: the same float as worked out here. */
static inline float cell_mu(const struct adh_consts *c, const struct adh_track *t, int32_t k,
                            int cached)
{
    if (k < 0 || k >= c->n_cells || t->stretch[k] == 0u) {
        return c->mu_clean;
    }
    const uint32_t q = t->stretch[k];
    const float mu_d = t->mu_d[q];
    const float e = t->energy[k];
    /* e == 0 from its bits: the energy starts at +0 and only grows (-0 would take the e^x
     * path to the same mu_d) */
    const uint32_t e_bits = fm_float_to_bits(e);
    if (!c->recovery || e_bits == 0u) {
        return mu_d;
    }
    const uint32_t slot = (uint32_t)k % ADH_LAM_SLOTS;
    const float onem = cached && t->lam[slot].e_bits == e_bits ? t->lam[slot].lam
                                                           : one_minus_lambda(c, e);
    return mu_d + onem * t->mu_rd[q];
}

float adhesion_cell_mu(const struct adh_consts *c, const struct adh_track *t, int32_t k)
{
    return cell_mu(c, t, k, 0);
}

/* Is track coordinate x (m) inside stretch st? */
static int in_stretch(const struct adh_stretch *st, float x)
{
    if (x < st->x0 || x >= st->x1) return 0;
    if (!(st->period > 0.0f)) return 1;
    float into = x - st->x0;
    float n = (float)(int32_t)(into / st->period);
    return into - n * st->period < st->on;
}

void adhesion_reset(const struct adh_consts *c, const struct adh_params *p, struct adh_track *t,
                    struct adh_axles *a)
{
    for (int i = 0; i < p->n_stretch; i++) {
        /* mu_d to whole 1/ADH_MU_SCALE; the recovered curve r_rec mu_d, at most the clean
         * rail's */
        const float mu_d = (float)(uint16_t)(p->stretch[i].mu * ADH_MU_SCALE + 0.5f) / ADH_MU_SCALE;
        const float mu_r = fm_maxf(fm_minf(c->r_rec * mu_d, c->mu_clean), mu_d);
        t->mu_d[i + 1] = mu_d;
        t->mu_rd[i + 1] = mu_r - mu_d;
    }
    t->mu_d[0] = c->mu_clean;
    t->mu_rd[0] = 0.0f;
    for (int i = 0; i < ADH_LAM_SLOTS; i++) {
        t->lam[i].e_bits = 0u; /* +0: energy 0 never reaches the slots (cell_mu) */
        t->lam[i].lam = 0.0f;
    }
    float x_origin = (float)((double)c->origin / (double)PLANT_POS_ONE_M);
    for (int32_t k = 0; k < c->n_cells; k++) {
        /* A cell takes the profile at its centre; later stretches override earlier ones. */
        float x = x_origin + ((float)k + 0.5f) * c->cell;
        uint8_t q = 0u;
        for (int i = 0; i < p->n_stretch; i++) {
            if (in_stretch(&p->stretch[i], x)) {
                q = (uint8_t)(i + 1);
            }
        }
        t->stretch[k] = q;
        t->energy[k] = 0.0f;
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        const int64_t rel = -c->behind[i] - c->origin;
        put_on_cell(c, a, i, cell_of(c, rel), rel);
        a->acc[i] = 0.0f;
        a->mu[i] = adhesion_cell_mu(c, t, a->cell[i]);
    }
    a->lo[PLANT_AXLES] = INT64_MAX;
    a->hi[PLANT_AXLES] = INT64_MIN;
    for (int i = 0; i < PLANT_AXLES; i++) {
        a->pend[i] = 0;
    }
    nearest_bounds(a);
}

/* The lam[] slot of cell k for its energy now (a cell on clean rail or without energy has
 * no use for one). Not inlined: a step without an entry. */
__attribute__((noinline)) static void lam_fill(const struct adh_consts *c,
                                               struct adh_track *t, int32_t k)
{
    const float e = t->energy[k];
    if (t->stretch[k] == 0u || e == 0.0f) {
        return;
    }
    const uint32_t slot = (uint32_t)k % ADH_LAM_SLOTS;
    t->lam[slot].e_bits = fm_float_to_bits(e);
    t->lam[slot].lam = one_minus_lambda(c, e);
}

/* adhesion_enter's cell for axle i off the ends of the cells or farther than the neighbour,
 * the car at x: its bounds and the nearest ones set (a->cell[i] and its bounds still the old
 * cell's). Not inlined: rare, and the neighbour's case stays short. */
__attribute__((noinline)) static int32_t enter_far(const struct adh_consts *c,
                                                   struct adh_axles *a, int i, int64_t x)
{
    const int32_t old = a->cell[i];
    const int fwd = x >= a->hi[i];
    int32_t k = fwd ? old + 1 : old - 1;
    if (old < 0) {
        k = fwd ? 0 : c->n_cells - 1;
    }
    if (k >= c->n_cells) {
        k = -1;
    }
    const int64_t rel = x - c->origin - c->behind[i];
    put_on_cell(c, a, i, k, rel);
    if (!(x < a->hi[i] && x >= a->lo[i])) {
        k = cell_of(c, rel);
        put_on_cell(c, a, i, k, rel);
    }
    nearest_bounds(a);
    return k;
}

/* adhesion_enter in the steps after an entry, no axle having left its cell since: the cells
 * entries cleaned get their lam[] slots, one per step (the search comes back while hi_min is
 * INT64_MIN), then the nearest bounds are found. Not inlined: the search's bounds are loaded
 * here, so the entry's path keeps none of them live. */
__attribute__((noinline)) static void enter_none(const struct adh_consts *c,
                                                 struct adh_track *t, struct adh_axles *a)
{
    for (int j = 0; j < PLANT_AXLES; j++) {
        if (a->pend[j] != 0) {
            lam_fill(c, t, a->pend[j] - 1);
            a->pend[j] = 0;
            return;
        }
    }
    nearest_bounds(a);
}

int adhesion_enter(const struct adh_consts *c, struct adh_track *t, struct adh_axles *a,
                   int64_t x)
{
    int i = 0;
    while (x < a->hi[i] && x >= a->lo[i]) {
        i++; /* the first axle outside its cell, or the end */
    }
    if (i == PLANT_AXLES) {
        enter_none(c, t, a);
        return -1;
    }
    const int32_t old = a->cell[i];
    if (c->recovery && old >= 0) {
        t->energy[old] += a->acc[i] * c->inv_cell;
        a->pend[i] = old + 1; /* one not filled yet: that cell works it out at its entry */
    }
    a->acc[i] = 0.0f;
    /* Cells are entered one at a time (at 400 km/h a step moves 11 mm, a cell is >= 0.1 m):
     * the neighbour inside the cells has the old cell's bound as its own (the same integers
     * put_on_cell computes); off the ends or a jump farther (none in a run) is found by
     * division. The nearest bounds are left for the next step (hi_min INT64_MIN: adhesion_step
     * calls again), which moves the next axle outside its cell if there is one, or finds
     * them: the same axles enter the same cells in the same steps as with the nearest bounds
     * kept exact, and a step has the entry, a slot's fill or the search. */
    const int64_t hi = a->hi[i], lo = a->lo[i], len = c->cell_units;
    int32_t k;
    if (x >= hi) {
        k = old + 1;
        if (old >= 0 && k < c->n_cells && x < hi + len) {
            a->cell[i] = k;
            a->lo[i] = hi;
            a->hi[i] = hi + len;
            a->hi_min = INT64_MIN;
        } else {
            k = enter_far(c, a, i, x);
        }
    } else {
        k = old - 1;
        if (old >= 1 && x >= lo - len) {
            a->cell[i] = k;
            a->lo[i] = lo - len;
            a->hi[i] = lo;
            a->hi_min = INT64_MIN;
        } else {
            k = enter_far(c, a, i, x);
        }
    }
    a->mu[i] = cell_mu(c, t, k, 1);
    return i;
}
