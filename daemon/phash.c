/* phash.c — the compiled program's identity: a 64-bit digest of everything the sequencer
 * executes (steps, scans, tracks, every waypoint, bit for bit), and the resume hash that
 * goniod stores with a run and checks on recovery: compiler version + plan text + the
 * instrument model the program was compiled and is executed against + the program
 * digest. A changed instrument INI that moves one waypoint or one estimated duration
 * changes the hash; a comment, or a simulator setting the program never sees (detector
 * noise, faults, the sample), does not. */
#include "daemon_int.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

typedef struct hstate {
    uint64_t h;
} hstate;

/* Word-at-a-time FNV-1a variant with a fold: each step is a bijection of the state, so a
 * single changed word always changes the result; ~1 ns per word (3.5 M waypoints in
 * tens of milliseconds). */
static void h_u64(hstate *s, uint64_t w)
{
    uint64_t h = (s->h ^ w) * 0x100000001b3ull;
    s->h = h ^ (h >> 29);
}

static void h_dbl(hstate *s, double v)
{
    uint64_t w;
    memcpy(&w, &v, sizeof w);
    h_u64(s, w);
}

static void h_str(hstate *s, const char *t)
{
    size_t n = t ? strlen(t) : 0;
    h_u64(s, n);
    uint64_t w = 0;
    size_t k = 0;
    for (; k < n; k++) {
        w |= (uint64_t)(unsigned char)t[k] << (8 * (k % 8));
        if (k % 8 == 7)
            h_u64(s, w), w = 0;
    }
    if (k % 8)
        h_u64(s, w);
}

uint64_t gn_program_digest(const gn_program *g)
{
    hstate s = {0xcbf29ce484222325ull};
    h_u64(&s, g->nstep);
    for (size_t k = 0; k < g->nstep; k++) {
        const gn_step *st = &g->step[k];
        h_u64(&s, (uint64_t)st->kind);
        h_u64(&s, (uint64_t)(int64_t)st->scan);
        h_u64(&s, st->track);
        h_dbl(&s, st->t_start);
        h_dbl(&s, st->t_dur);
    }
    h_u64(&s, g->nscan);
    for (size_t q = 0; q < g->nscan; q++) {
        const gn_prog_scan *ps = &g->scan[q];
        const gn_scan *sc = &ps->scan;
        h_u64(&s, ps->incident);
        h_u64(&s, (uint64_t)ps->hemisphere);
        h_u64(&s, sc->ntrack);
        for (size_t k = 0; k < sc->ntrack; k++) {
            h_u64(&s, sc->track[k].first);
            h_u64(&s, sc->track[k].n);
            h_dbl(&s, sc->track[k].dt);
            h_u64(&s, (uint64_t)sc->track[k].peak);
        }
        h_u64(&s, sc->nway);
        for (size_t w = 0; w < sc->nway; w++)
            for (int j = 0; j < 4; j++)
                h_dbl(&s, sc->way[w][j]);
    }
    h_dbl(&s, g->duration);
    h_u64(&s, (uint64_t)g->samples);
    return s.h;
}

/* The instrument model: what the compiler reads and what the step executor plans its
 * routes with (axes, reach and collision zones, shutter and lamp warm-up timing). */
static void h_model(hstate *s, const gn_instr_model *c)
{
    for (int k = 0; k < GN_NAXES; k++) {
        const gn_axis_model *a = &c->axis[k];
        const double v[] = {a->vmax,    a->amax,    a->settle,    a->soft_lo,   a->soft_hi,
                            a->hard_lo, a->hard_hi, a->home_time, a->start_pos, a->home_pos};
        for (size_t j = 0; j < sizeof v / sizeof v[0]; j++)
            h_dbl(s, v[j]);
    }
    h_dbl(s, c->reach.shadow_cone);
    h_dbl(s, c->reach.max_theta_o);
    h_dbl(s, c->reach.column_cone);
    h_u64(s, (uint64_t)c->reach.nzones);
    for (int k = 0; k < c->reach.nzones; k++) {
        const gn_zone *z = &c->reach.zones[k];
        h_dbl(s, z->az_lo), h_dbl(s, z->az_hi), h_dbl(s, z->el_lo), h_dbl(s, z->el_hi);
    }
    h_dbl(s, c->shutter_time);
    h_dbl(s, c->lamp.warmup_tau);
    h_dbl(s, c->lamp.warm_band);
}

void gn_program_hash(const gn_program *g, const gn_plan *p, const gn_instr_model *c, char out[17])
{
    hstate s = {0x84222325cbf29ce4ull};
    h_u64(&s, GN_COMPILER_VERSION);
    h_str(&s, p->json);
    h_model(&s, c);
    h_u64(&s, gn_program_digest(g));
    snprintf(out, 17, "%016llx", (unsigned long long)s.h);
}
