/* internal.h — what the files of interp/ share and nothing else includes: the lobe and
 * DSF types, the incident mesh of one incident side with its vertices and per-edge
 * transport plans, the interpolant itself, and the helpers each file exports to the
 * others (lobe fit, transport, mesh, query, threads).
 *
 * Representation. Per incident direction and part (0 reflection, 1 transmission) the DSF
 * (BSDF·|cos θo|) is Σ_k A_k·exp((c_k·o − 1)/σ_k²); a lobe is stored by its centre, σ and
 * its mass m = A·2πσ²(1 − e^{−2/σ²}) (the integral over the whole sphere), so widths and
 * masses interpolate linearly. Light from the back is handled in the z-mirrored frame:
 * every mesh works with incident directions of z > 0. */
#ifndef GN_INTERP_INTERNAL_H
#define GN_INTERP_INTERNAL_H

#include "interp.h"

#include <pthread.h>
#include <stddef.h>
#include <stdint.h>

#define IP_PI 3.14159265358979323846
#define IP_DEG (IP_PI / 180.0)
#define IP_MAXPROF 64

typedef struct ip_lobe {
    double c[3]; /* unit centre */
    double sig;  /* width, rad */
    double m;    /* mass: ∫ over the sphere */
} ip_lobe;

/* The support of a transmission DSF (lobes.c measures it from the samples, query.c
 * interpolates and applies it): the DSF is zero beyond an angular radius r[k] from the
 * centre c, k the bin of the azimuth ψ about c (IP_NSUP bins, ψ from the tangent frame of
 * gn_ip_sup_frame), r = π where the data reach the edge of the measured range still
 * significant. A microfacet BTDF ends where the refracting facet would have to face away
 * (walter-iso: 48° from the peak at normal incidence), and sums of Gaussians cannot end. */
#define IP_NSUP 32
#define IP_SUP_RAMP (1.0 * IP_DEG) /* the mask falls from 1 to 0 over this beyond r */
typedef struct ip_sup {
    int on; /* 0: no support measured (reflection, copies, synthesized, old files) */
    double c[3];
    float r[IP_NSUP];
} ip_sup;

/* One DSF: lobes and their total mass, and the data's edge: ze = the smallest |cos θo| of
 * the measured samples it was fitted to (before hole.c's fill), 0 when unknown (files of
 * version < 3, tests' hand-made meshes): no cap. Beyond the edge the lobes are only
 * their tails, and f̂ = DSF/|cos θo| would grow toward the horizon; a query caps f̂
 * there at its value at the edge instead (gn_ip_qset_edge). */
typedef struct ip_dsf {
    ip_lobe *l;
    size_t n;
    double vtot;
    ip_sup sup; /* copies made by build.c are memset: sup.on 0 */
    double ze;
} ip_dsf;

/* A vertex of the incident mesh (direction with z ≥ 0 in the mesh's frame). */
typedef struct ip_vert {
    double d[3];
    int kind; /* 0 measured, 1 symmetry copy, 2 synthesized (normal incidence) */
    ip_dsf dsf[2];
    double evis[2]; /* visible energy of each DSF (ip_mesh_profile) */
} ip_vert;

/* One transport-plan entry: lobe a of the edge's first vertex to lobe b of its second,
 * mass as a fraction of the total (Σ = 1). */
typedef struct ip_pent {
    int32_t a, b;
    double m;
} ip_pent;

/* The plan of one edge and part, entries sorted by a; byb lists entry indices sorted by
 * b. Offsets offa (na + 1) and offb (nb + 1). */
typedef struct ip_plan {
    ip_pent *e;
    size_t n;
    size_t *offa, *offb, *byb;
    size_t na, nb;
    double cost; /* Σ m·cost of the plan (squared radians) */
} ip_plan;

typedef struct ip_edge {
    int v[2];
    ip_plan p[2]; /* per part */
} ip_edge;

/* The mesh of one incident side. iso: vertices sorted by θ along the chain, all at φ = 0
 * (queries are rotated there), edge k joins vertex k and k + 1. Otherwise triangles of a
 * spherical Delaunay triangulation; boundary edges carry the extrapolation. */
typedef struct ip_mesh {
    int present;
    int iso;
    int parts;        /* bit 0 reflection, bit 1 transmission measured */
    double eta;       /* index ratio estimated from the transmission peaks (1: undeviated) */
    double theta_max; /* most grazing measured θi, rad */
    ip_vert *v;
    size_t nv;
    int (*tri)[3];
    int (*tri_e)[3]; /* edge index of (v1,v2), (v2,v0), (v0,v1) */
    size_t ntri;
    ip_edge *e;
    size_t ne;
    int *bnd; /* boundary edge indices */
    size_t nbnd;
    /* radial profile: mean log visible energy per part against θ over groups of vertices
     * within 1° in θ (ip_mesh_profile), for the energy of interpolation and extrapolation */
    double prof_th[IP_MAXPROF], prof_g[2][IP_MAXPROF];
    int nprof;
} ip_mesh;

typedef struct ip_src ip_src;

struct gn_interp {
    gn_isym sym;
    pthread_mutex_t lock; /* guards srcs */
    ip_src *srcs;         /* contexts handed out by gn_interp_src (src.c) */
    ip_mesh side[2];      /* 0: light from the front (z > 0), 1: from the back (mirrored) */
    gn_interp_stats st;
};

/* ---- small vector helpers (query.c) ---- */
double gn_ip_dot(const double a[3], const double b[3]);
void gn_ip_norm(double a[3]);
/* Point at fraction t of the geodesic from a to b (unit vectors). */
void gn_ip_slerp(const double a[3], const double b[3], double t, double out[3]);
/* Rotation matrix taking unit a to unit b (minimal rotation). */
void gn_ip_rot_between(const double a[3], const double b[3], double R[9]);
void gn_ip_mat_apply(const double R[9], const double v[3], double out[3]);
/* Specular direction of the front-side incidence i for part (0 mirror, 1 refracted). */
void gn_ip_spec(const double i[3], int part, double eta, double out[3]);
/* Amplitude of a lobe of mass m and width sig. */
double gn_ip_amp(double m, double sig);
/* ∫ over the hemisphere z·sgn > 0 of exp((c·o − 1)/σ²) dω (1-D quadrature). */
double gn_ip_lobe_hemi(const double c[3], double sig, int sgn);

/* ---- per-incidence lobe fit (lobes.c) ---- */
typedef struct ip_fit_in {
    const double (*o)[3]; /* directions (front-mapped frame) */
    const double *y;      /* BSDF */
    const double *w;      /* solid-angle weights */
    size_t n;
    int sgn; /* +1 reflection (o.z > 0), −1 transmission */
} ip_fit_in;

typedef struct ip_fit_out {
    ip_dsf dsf;
    double sse, ssy; /* Σw(f̂−y)², Σw y² on the fitted samples */
} ip_fit_out;

int gn_ip_fit_dsf(const ip_fit_in *in, ip_fit_out *out);

/* ---- the local peak model (peakfit.c) ---- */
typedef struct ip_peak {
    double sse, a, c, bx, by, ox, oy; /* widths and offsets as gnomonic tangents */
    int floor; /* a width is the narrowest the hole allows: the peak may be narrower */
} ip_peak;
/* The tangent frame of a peak direction: e1 in its plane of incidence (the surface's x at
 * the pole), e2 across. */
void gn_ip_peak_basis(const double s[3], double e1[3], double e2[3]);
/* The peak a/(1 + ((x−ox)/bx)² + ((y−oy)/by)²)² + c fitted to m shoulders (gnomonic
 * coordinates xs, ys in spec's frame, values vs, weights ws): widths on a log grid from
 * 0.3° to 30° but no narrower than the hole radius rh, or the one pair fixw; offsets on a
 * grid within half of rh (at least 1°); a, c ≥ 0. 0, 1 (no fit: m < 8 or singular) or
 * GN_ENOMEM. */
int gn_ip_peak_fit(const double *xs, const double *ys, const double *vs, const double *ws, size_t m,
                   double rh, const double *fixw, int nthreads, ip_peak *out);
/* The peak around spec as samples (o, y, w) see it: 0 when it is seen (the nearest sample
 * within a third of the fitted widths, the widths inside the grid), 1 when it is not, or
 * GN_ENOMEM. */
int gn_ip_peak_survey(const double spec[3], const double (*o)[3], const double *y, const double *w,
                      size_t n, int nthreads, ip_peak *out);

/* ---- gaps around a peak: the detector's shadow, a scan's rows (hole.c) ---- */
/* A peak seen at another incidence: its direction and widths (gnomonic, in its frame). */
typedef struct ip_donor {
    double spec[3], bx, by;
} ip_donor;
/* Finds a donor for the hole being filled: 0 (found), 1 (none) or GN_ENOMEM. */
typedef int (*ip_donor_fn)(void *ctx, ip_donor *out);
/* When some sample lies within 15° of the peak direction spec, fit a local elliptical peak
 * to the samples within rout = rh + max(6°, rh) of it (rh: the nearest sample's distance)
 * and append its values on rings of 0.3° out to that radius wherever no sample lies within
 * 0.6°, and, when rgraze > rout, also out to rgraze where the ring points lie beyond the
 * data's most grazing θo (the peak's energy past the last sample at grazing incidence);
 * only on spec's side of the surface. When the fit's widths are the narrowest the hole
 * allows and donor (may be NULL) finds an incidence that sees its peak, that peak's widths
 * are tried, and taken (*borrowed = 1) when they fit the shoulders no worse than twice the
 * other's error. Arrays are realloc'd, *added the count. The grid search of the peak fit
 * runs on nthreads threads. Returns 0 or GN_ENOMEM. */
int gn_ip_fill_hole(const double spec[3], double (**o)[3], double **y, double **w, size_t *n,
                    size_t *added, int nthreads, double rgraze, ip_donor_fn donor, void *donor_ctx,
                    int *borrowed);

/* ---- exact transport (plan.c) ---- */
/* Optimal transport between supplies sa (na, Σ = 1) and demands sb (nb, Σ = 1) with the
 * dense cost c[i·nb + j]: a basic optimal solution, ≤ na + nb − 1 non-zero entries
 * (malloc'd into *ent, count *nent), total cost *cost. Returns 0 or GN_ENOMEM. */
int gn_ip_emd(const double *sa, size_t na, const double *sb, size_t nb, const double *c,
              ip_pent **ent, size_t *nent, double *cost);
/* The same with start keys ka, kb (the north-west corner walks both in key order). */
int gn_ip_emd_keyed(const double *sa, size_t na, const double *sb, size_t nb, const double *c,
                    const double *ka, const double *kb, ip_pent **ent, size_t *nent, double *cost);
/* Plan between two DSFs: cost = squared angle between centres after rotating the first
 * vertex's specular direction onto the second's, + (Δσ)². Fills p (indices built). */
int gn_ip_plan_dsf(const ip_dsf *a, const ip_dsf *b, const double spa[3], const double spb[3],
                   ip_plan *p);
int gn_ip_plan_index(ip_plan *p, size_t na, size_t nb);
void gn_ip_plan_free(ip_plan *p);

/* ---- mesh (mesh.c) ---- */
/* Spherical Delaunay triangulation of pts (n unit vectors, z > 0) by the convex hull of
 * the points and their z-mirrors; keeps the faces with three upper vertices whose plane
 * has the origin inside. *tri malloc'd. Returns 0, GN_ENOMEM, or GN_EINVAL when the
 * points are degenerate (fewer than 3, or all on one great circle). */
int gn_ip_delaunay(const double (*pts)[3], size_t n, int (**tri)[3], size_t *ntri);
/* Edges of a triangle list, the per-triangle edge index, boundary edges, and the
 * counts check E = 3V − 3 − h, T = 2V − 2 − h; *ok 1 when they hold. */
int gn_ip_mesh_edges(ip_mesh *m, int *ok, size_t *h);

/* ---- query (query.c) ---- */
typedef struct ip_qlobe {
    double c[3];
    double k;    /* 1/σ² */
    double a;    /* amplitude */
    double cmin; /* cosine of the cut-off radius (≈ 5σ) */
} ip_qlobe;

typedef struct ip_qset {
    ip_qlobe *l;
    size_t n, cap;
    double vtot;
    double evis;        /* visible energy of all its lobes (culled ones included) */
    int sgn;            /* +1 reflection side, −1 transmission */
    int from[3], nfrom; /* the vertices and weights it came from */
    double fromw[3];
    /* the interpolated support (ip_sup) with its tangent frame; son 0: none */
    int son;
    double sc[3], se1[3], se2[3];
    float sr[IP_NSUP];
    /* the edge's |cos θo| of this query (gn_ip_qset_edge): its source vertices' edge
     * angles blended with their weights (q_edge); 0: no cap (a vertex without an edge) */
    double ze;
} ip_qset;

/* ---- support masks (query.c) ---- */
/* Tangent frame at unit c for the support's azimuth: e1 the mesh frame's +x (or +y when c
 * is within 1e-6 of ±x) made orthogonal to c, e2 = c × e1. */
void gn_ip_sup_frame(const double c[3], double e1[3], double e2[3]);
/* Bin of the azimuth of unit o about c in that frame, and its angle ρ from c. */
void gn_ip_sup_polar(const double c[3], const double e1[3], const double e2[3], const double o[3],
                     double *psi, double *rho);
/* The radius r(ψ) of radii r[IP_NSUP], linear between bin centres (cyclic). */
double gn_ip_sup_radius(const float *r, double psi);
/* The mask of a query set at unit o: 1 without a support, else 1 within r(ψ), 0 beyond
 * r(ψ) + IP_SUP_RAMP, linear between. */
double gn_ip_qset_mask(const ip_qset *q, const double o[3]);
/* (src.c) Where gn_ip_qset_mask is certain from z = o·sc alone (unit o): 1 where z > *zin,
 * 0 where z < *zout (margins 1e-7 rad and 1e-12 in z; ±HUGE_VAL: no such zone). */
void gn_ip_sup_zbounds(const ip_qset *q, double *zin, double *zout);

/* Lobes of part for the (front-mapped, symmetry-rotated) incident direction i on mesh m.
 * o_near: when not NULL, only lobes that can reach o. Returns 0 or GN_ENOMEM. */
int gn_ip_query(const ip_mesh *m, const double i[3], int part, const double *o_near, ip_qset *q);
/* gn_ip_query by the exact triangle path it replaced (every lobe's centre by gn_ip_slerp,
 * exact visible fractions): the reference the tests compare the fast path with. */
int gn_ip_query_ref(const ip_mesh *m, const double i[3], int part, const double *o_near,
                    ip_qset *q);
double gn_ip_qset_eval(const ip_qset *q, const double o[3]);
void gn_ip_qset_free(ip_qset *q);
/* The cap beyond the data's edge: when unit o (mesh frame) is more grazing than q's edge
 * (|o_z| < q->ze), the point at the edge with o's azimuth, on o's side, into e, and 1;
 * else 0. Every reader of f̂ then takes min(f̂(o), f̂(e)) (f̂(e) = DSF(e)/q->ze): past the
 * edge f̂ may fall with the lobes' tails but never rise above its value at the edge (as
 * hole.c's grazing fill continues the edge samples' BSDF), where DSF/|cos θo| of the tails
 * alone would grow toward the horizon (walter-iso: f(30° → 89.9°) 41 × the model's, R + T
 * of its tree 1.28 at θi 89° by reciprocity). Holding f̂ at f̂(e) instead raised walter-iso's
 * transmission truth log RMS 0.305 → 0.324 (the refracted tails fall faster than the hold). */
int gn_ip_qset_edge(const ip_qset *q, const double o[3], double e[3]);
/* Map (i, o) to the mesh frame: side (0 front, 1 back), z-mirror and the ISO rotation.
 * Returns the side; ii, oo the mapped vectors. */
int gn_ip_map(const gn_interp *ip, const double i[3], const double o[3], double ii[3],
              double oo[3]);

/* ---- a spatial index of lobes (lbucket.c) ---- */
#define IP_LB_NTH 60 /* 3° bands over [0°, 180°] */
#define IP_LB_NPH 60 /* 6° sectors */
typedef struct ip_lbuck {
    int *off;  /* IP_LB_NTH·IP_LB_NPH + 1 offsets into ids */
    int *ids;  /* per bin, the lobe indices in increasing order */
    int *wide; /* lobes with a cap radius ≥ the build's `wide`, increasing */
    size_t nwide;
} ip_lbuck;
/* Index n lobes with centres at c + k·stride (doubles) and cap radii r[k] (rad); caps of
 * radius ≥ wide go to the wide list. Returns 0 or GN_ENOMEM (b then empty). */
int gn_ip_lbuck_build(ip_lbuck *b, const double *c, size_t stride, const double *r, size_t n,
                      double wide);
/* The bin of a unit direction. */
int gn_ip_lbuck_bin(const double v[3]);
void gn_ip_lbuck_free(ip_lbuck *b);

/* The interpolant as built, f̂(i, o) (unit vectors, pab-opto frame): one displacement
 * interpolation at i, not symmetrised (gn_interp_eval averages both orders). */
double gn_ip_eval_fwd(const gn_interp *ip, const double iu[3], const double ou[3]);
/* The same by gn_ip_query_ref (the tests' reference). */
double gn_ip_eval_fwd_ref(const gn_interp *ip, const double iu[3], const double ou[3]);
/* Confidence in f̂ with u (unit, pab frame) as the incident direction: cos⁴θu/(δ² + d²),
 * d the angle from u to the nearest measured incidence of its side (symmetry copies
 * count, a synthesized normal does not), δ = 1°: high at a measurement, low between and
 * beyond, and low toward grazing, where the DSF changes fastest with θi and the last
 * ring is extrapolated. The cos⁴ was chosen on walter-iso and aniso (unmeasured R rel
 * RMS with cos⁰ / cos¹ / cos² / cos⁴: 0.211 / 0.164 / 0.134 / 0.110 on walter-iso; the
 * as-built order 0.107, the reversed 0.315). */
double gn_ip_conf(const gn_interp *ip, const double u[3]);
/* The reciprocal reflection value from both orders, weighted by their confidences:
 * (ci·f̂(i,o) + co·f̂(o,i)) / (ci + co) — symmetric in its two pairs, bit for bit. */
double gn_ip_recip(double ci, double fio, double co, double foi);

/* ---- threads (build.c) ---- */
typedef void (*ip_job_fn)(void *ctx, size_t k);
void gn_ip_parallel(size_t n, int nthreads, ip_job_fn fn, void *ctx);
/* The same with the jobs handed out in the order order[0..n) (a permutation of 0..n−1;
 * NULL: index order): the longest first, so no core idles while one finishes a big job. */
void gn_ip_parallel_order(size_t n, int nthreads, ip_job_fn fn, void *ctx, const size_t *order);

void gn_ip_mesh_free(ip_mesh *m);
/* The radial profile of m's vertices (after build or load). */
void gn_ip_mesh_profile(ip_mesh *m);
/* An empty interpolant (lock initialised) and its release. */
gn_interp *gn_ip_alloc(void);
void gn_ip_srcs_free(gn_interp *ip);

#endif
