/* Degraded adhesion as a property of the track, with recovery by the energy sliding wheels
 * dissipate. Pure C, no I/O, no globals: explicit structs and step functions like the plant.
 *
 * The rail is a row of cells of length L (track.cell) along the track coordinate x, x = 0
 * where wheelset 1 stands at the start of a run (so wheelset k starts at -(its distance behind
 * wheelset 1) and meets a patch (that distance) / V after wheelset 1). Each cell has the
 * friction coefficient its contamination leaves, mu_d (from the stretches of the profile,
 * `track X0 X1 MU`), and the energy per metre of rail dissipated in it so far, E (J/m); clean
 * rail has mu_d = mu_c (track.mu). Cells outside the profile are clean.
 *
 * The model's structure is the University of Florence degraded-adhesion model (Allotta, Meli,
 * Ridolfi, Rindi, "Development of an innovative wheel-rail contact model for the analysis of
 * degraded adhesion in railway systems", Tribology International 69 (2014) 128-140; Meli,
 * Ridolfi, Rindi, Meccanica 49 (2014)): the adhesion coefficient is a mix of a degraded and a
 * recovered curve,
 *     mu = lambda(W) mu_d + (1 - lambda(W)) mu_r,    lambda(W) = e^(-W / W0),
 * with a weight lambda that falls as the specific energy W dissipated in the contact
 * (creep force times creepage, per contact area) grows: sliding removes the contaminant.
 * What this file does with it, and where it departs from the papers:
 *  - W is kept per cell of rail and summed over every wheel that passed: a wheel running over
 *    a cell adds the energy it dissipates there, creep force times slip speed integrated over
 *    its time in the cell, divided by L (J per metre of rail). A wheel entering a cell meets
 *    the cell as the wheels before it left it: mu = mu_c + e^(-E / E0) (mu_d - mu_c). The
 *    papers use the wheel's own instantaneous W; the cell form is what carries the cleaning
 *    to the wheelsets behind (what this serves: a WSP judged on a rail that never cleans
 *    looks worse than on track). A wheel's own dissipation does not raise its own adhesion.
 *  - The recovered coefficient is mu_r = min(r_rec mu_d, mu_c) (adhesion.r_rec, default 2,
 *    the same for the cells and the wheel's own contact): the papers fit a separate recovered
 *    curve to their track tests, not reproduced here, and it is not the dry rail's; the ratio
 *    is the project's choice and is swept (model/README.md), capped by the clean rail.
 *  - The wheel's own contact (adhesion.own, model/contact.h and model/plant.c): the papers'
 *    W = T s / A per wheel with A = pi a b the Hertz area, and lambda = e^(-tau W). Departures:
 *    W passes a first-order lag (adhesion.t_w, 1 s; the papers take W as it is: the lag is the
 *    project's stated time behaviour, so a long slide raises its own adhesion over seconds, as
 *    their track tests show, instead of in one step); W_f and lambda are updated for one wheel
 *    per step (every wheel every 4 steps, its lag's Euler factor compounded over the 4 steps:
 *    1 - (1 - h / t_w)^4, the same filter at 4 h for an input held over them) so a step has
 *    one e^x and one division, not four; T and s are the last step's creep force and
 *    creepage, A from the last step's load; tau (adhesion.tau, 2e-8 m^2/N) is chosen, not published (a locked wheel on
 *    mu 0.06 dissipates W ~ 4e7 N/m^2: lambda 0.45), and swept in model/README.md.
 *  - The two curves are mixed in mu0, the friction coefficient the contact law is evaluated
 *    with (Kalker saturated at mu N, or Polach with its falling friction on top), not as two
 *    force curves with their own Polach factors: for the saturated law it is the same, for
 *    Polach it is the same to first order, and it keeps one contact evaluation per wheel.
 *  - The papers divide by the contact area (W = T s / A); here the energy is per metre of rail,
 *    W A: the area changes by under 10 % with the braking load transfer, and E0 absorbs it.
 *  - E0 (adhesion.e_clean, J/m) is not a published value (the papers' tuned decay parameter
 *    is given per unit of their W, fitted to on-track data not reproduced here). Chosen:
 *    10 kJ/m, a moderate cleaning between none and a rail wiped clean by one wheel: a wheel
 *    locked on a 0.05 patch (N ~ 48 kN: 2.4 kJ/m) removes 21 % of the contamination, so the
 *    next wheelset meets 0.061 instead of 0.05 (recovered curve 0.10); one held at 10 %
 *    creep by a WSP removes 2.4 %;
 *    a rolling wheel braking at its emergency 6 kN (creepage 7e-4) dissipates 4 J/m and
 *    removes 0.04 %. Change it with `set adhesion.e_clean`.
 * Recovery off (adhesion.recovery 0): every wheel meets the cell's mu_d (plain per-cell mu).
 *
 * Cells are whole units of the plant's position (2^-32 m: track.cell rounded to 0.2 nm), so
 * each axle's cell bounds are integers and no step divides. Cost per model step: the energy
 * of each wheel added (recovery on), and one comparison of the car's position with the
 * nearest bound any axle has ahead or behind. When an axle leaves its cell its energy goes to
 * the cell it left and the new cell's mu is computed, its 1 - e^(-E/E0) from the cell's
 * lam[] slot when that holds the cell's energy (the cells the wheels ahead cleaned: filled in
 * the steps after their entries, one e^x a step), else by fm_expf_neg; the nearest bounds are
 * found once the slots are filled (adhesion_enter). At most one axle enters a cell per
 * step: another one that does so in the same step is handled in the next (its mu changes one
 * step, at most 11 mm at 400 km/h, late), so the worst step has one e^x whatever the
 * geometry. */
#ifndef WSP_MODEL_ADHESION_H
#define WSP_MODEL_ADHESION_H

#include <stdint.h>

#include "model/fmath.h"
#include "model/plant.h"

#define ADH_MAX_CELLS 4096   /* 4 km ahead of wheelset 1 at 1 m cells (20 KB of RAM) */
#define ADH_MAX_STRETCHES 16 /* stretches of a profile */
#define ADH_MU_SCALE 60000.0f /* a stretch's mu_d is rounded to whole 1/60000 */
/* Cleaned cells' 1 - e^(-E/E0) kept for the wheels behind: slots by cell modulo this, more
 * than the cells between the first and last wheelset at the shortest cell (20 m / 0.1 m) */
#define ADH_LAM_SLOTS 256

/* A stretch of contaminated rail: from x0 to x1 (m, track coordinate) friction mu; with a
 * period > 0 only patches of `on` metres every `period` metres from x0 on. */
struct adh_stretch {
    float x0, x1, mu, period, on;
};

struct adh_params {
    float cell;     /* cell length, m */
    float mu_clean; /* clean rail (and recovered) friction coefficient */
    float e_clean;  /* energy per metre of rail that leaves 1/e of the contamination, J/m */
    int32_t recovery; /* 1: dissipated energy cleans the rail */
    int n_stretch;
    struct adh_stretch stretch[ADH_MAX_STRETCHES];
};

/* Derived once per run. */
struct adh_consts {
    float cell, inv_cell, mu_clean, inv_e_clean, dt;
    float r_rec; /* recovered over degraded friction (adhesion.r_rec, plant contact.r_own) */
    int recovery;
    int32_t n_cells;
    int64_t origin;                 /* track coordinate of cell 0's start, 2^-32 m */
    int64_t behind[PLANT_AXLES];    /* distance of each wheelset behind wheelset 1, 2^-32 m */
    int64_t cell_units;             /* cell length, 2^-32 m */
};

/* The rail: per cell its contamination and the energy dissipated in it. Kept apart from the
 * per-axle state: it is large, and nothing but the adhesion step reads it. A cell's
 * contamination is the stretch of the profile it lies in: its mu_d, and the recovered curve's
 * distance from it, mu_r - mu_d, are worked out once per run for each stretch. */
struct adh_track {
    /* 1 - e^(-E / E0) of the cell's energy E, worked out in a step after a wheel left the cell
     * (adhesion_enter) for the wheel that enters it next: slot k % ADH_LAM_SLOTS holds the
     * value lam for the energy whose bits are e_bits, a pure function of those bits (whatever
     * cell it came from), so a cell whose energy has those bits takes it as it is. */
    struct {
        uint32_t e_bits;
        float lam;
    } lam[ADH_LAM_SLOTS];
    uint8_t stretch[ADH_MAX_CELLS]; /* 1 + the stretch that sets the cell's mu, 0: clean */
    float energy[ADH_MAX_CELLS];    /* J per metre of rail, summed over the wheels that passed */
    float mu_d[ADH_MAX_STRETCHES + 1];  /* per stretch (index as stretch[]): mu_d ... */
    float mu_rd[ADH_MAX_STRETCHES + 1]; /* ... and mu_r - mu_d */
};

struct adh_axles {
    int32_t cell[PLANT_AXLES]; /* the cell the axle's mu was taken from, -1 outside */
    /* car positions (x_pos) of that cell's bounds; [PLANT_AXLES]: a bound no position is
     * inside (lo INT64_MAX, hi INT64_MIN), where adhesion_enter's search ends */
    int64_t lo[PLANT_AXLES + 1], hi[PLANT_AXLES + 1];
    /* Inside them no axle moves: the nearest bounds of any axle, or after a neighbour's cell
     * was entered hi_min INT64_MIN (the next step finds them, adhesion_enter) */
    int64_t lo_max, hi_min;
    float acc[PLANT_AXLES];    /* energy its wheel dissipated in that cell so far, J */
    float mu[PLANT_AXLES];     /* friction coefficient it meets */
    /* 1 + the cell whose energy axle i's last entry changed while its lam[] slot is not yet
     * worked out (0: none): one per step, in the steps after the entries (hi_min stays
     * INT64_MIN until all are done) */
    int32_t pend[PLANT_AXLES];
};

/* Consts from the parameters and the car's geometry (wheelset k is 2 l2 or 2 l1 ... behind
 * wheelset 1). Returns 0, or ERR_INVALID with *why when a stretch lies beyond the cells. */
int adhesion_prepare(const struct adh_params *p, const struct plant_params *pp,
                     struct adh_consts *c, const char **why);
/* The farthest track coordinate the cells reach, m (a stretch must end before it). */
float adhesion_reach_m(const struct adh_params *p, const struct plant_params *pp);
/* Fill the cells from the profile, energy 0, and put each axle on its cell at the start of a
 * run (car at x_pos = 0). */
void adhesion_reset(const struct adh_consts *c, const struct adh_params *p, struct adh_track *t,
                    struct adh_axles *a);
/* adhesion_step's part once the car is outside [lo_max, hi_min), at x (x_pos): the axle that
 * left its cell (as adhesion_step returns it), or -1 when none did (the nearest bounds are
 * then set). */
int adhesion_enter(const struct adh_consts *c, struct adh_track *t, struct adh_axles *a,
                   int64_t x);

/* One step, before plant_step: the energy each wheel dissipated in the last step (from the
 * plant's outputs) goes to its cell, and each axle's mu for the next step is a->mu[].
 * Returns the axle that entered a cell (its a->mu[] may have changed), or -1. Inline: most
 * steps end at the bounds' comparison. */
static inline int adhesion_step(const struct adh_consts *c, struct adh_track *t,
                                struct adh_axles *a, const struct plant_state *s)
{
    const int64_t x = s->x_pos;
    if (c->recovery) {
        const float v_body = s->v_body;
        for (int i = 0; i < PLANT_AXLES; i++) {
            /* Energy of one wheel in the last step: creep force times slip speed (the
             * wheelset moves with the carbody to within its suspension's deflection rate);
             * |f dv dt| is |f| |dv| dt bit for bit (rounding to nearest is symmetric, dt > 0). */
            a->acc[i] += fm_absf(s->out[i].f_creep * (v_body - s->out[i].v_wheel) * c->dt);
        }
    }
    if (__builtin_expect(x < a->hi_min && x >= a->lo_max, 1)) {
        return -1;
    }
    return adhesion_enter(c, t, a, x);
}
/* mu met in cell k (k outside the profile: clean). */
float adhesion_cell_mu(const struct adh_consts *c, const struct adh_track *t, int32_t k);
/* The cell under track coordinate x (m), -1 outside. */
int32_t adhesion_cell_at(const struct adh_consts *c, double x);

#endif
