/* test_export_parts.c — the Walter exports leave out the components the export does not
 * want (issue 12 §2: omitted, not zero-filled; gn_export_opts.parts) and the RADIANCE
 * tree's error budget (§2, task 3). A transmitting physical fit made by hand from the
 * paper's parameters is exported for every target with reflection only, transmission
 * only, front reflection only and everything; each output is read with its format's own
 * reader, not by looking for our strings:
 *   RADIANCE  .rad: the real-argument count and values (3/6/9 positional values, by hand:
 *             kd, kd, kdt); .cal: the statements parsed into the names they define and the
 *             names the bsdf function calls; the tree XML with libxml2 (its
 *             WavelengthDataDirection blocks counted: RADIANCE names "Reflection" /
 *             "Transmission")
 *   Mitsuba   libxml2: the set of <bsdf type> plugins anywhere in the file, the root's id
 *   pbrt      a tokenizer: MakeNamedMaterial types and their parameter names/values
 *   glTF      jansson: extensionsUsed and the material's extensions and factors, and the
 *             Khronos glTF-Validator (node tools/gltf) accepts the files: 0 errors
 * Evaluation: what is omitted evaluates to 0 (gn_export_eval_parts) and a reflection-only
 * RADIANCE/Mitsuba/glTF reflection equals the full export's (the folded blend weights
 * change, the BSDF must not).
 * Budget: with a budget a small cap cannot meet, the export's tree info says missed, by
 * how much, at what size, within the cap; its error is re-measured here from the XML read
 * back (gn_bxml_read) against the fit's specular part evaluated with gn_walter_value on
 * random pairs of this test's own; with a reachable budget it says met. */
#include "check.h"
#include "export/export_util.h"
#include "export.h"
#include "fit.h"

#include <dirent.h>
#include <errno.h>
#include <jansson.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define KD 0.05
#define KDT 0.03
#define RF (1u << GN_PART_RF)
#define RB (1u << GN_PART_RB)
#define TF (1u << GN_PART_TF)
#define TB (1u << GN_PART_TB)

static gn_fit_result make(void)
{
    gn_walter_params p;
    memset(&p, 0, sizeof p);
    p.model = GN_MODEL_WALTER;
    p.kd = KD, p.ksr = 0.9, p.f0r = 0.04, p.alpha_r = p.alpha_rx = p.alpha_ry = 0.3;
    p.kst = 0.85, p.alpha_t = 0.35, p.eta_i = 1, p.eta_o = 1.5, p.f0t = 0.04, p.kdt = KDT;
    return export_fit_of(&p);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (s && fread(s, 1, (size_t)n, f) != (size_t)n) {
        free(s);
        s = NULL;
    }
    fclose(f);
    if (s)
        s[n] = 0;
    return s;
}

/* ---------------------------------------------------------------- RADIANCE .rad / .cal */

/* The real arguments of the .rad (after comments, "void BSDF n", 6 strings, "0"). */
static int rad_reals(const char *text, double *v)
{
    const char *p = text;
    while (p && *p == '#')
        p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL;
    if (!p)
        return -1;
    char a[8][256];
    int n0, nr, used = 0;
    if (sscanf(p, "%255s %255s %255s %255s %255s %255s %255s %255s %*s %*s %d %d%n", a[0], a[1],
               a[2], a[3], a[4], a[5], a[6], a[7], &n0, &nr, &used) != 10 ||
        strcmp(a[1], "BSDF") || strcmp(a[3], "6") || n0 != 0 || nr < 0 || nr > 9)
        return -1;
    p += used;
    for (int k = 0; k < nr; k++) {
        int u = 0;
        if (sscanf(p, "%lf%n", &v[k], &u) != 1)
            return -1;
        p += u;
    }
    return nr;
}

/* The .cal as statements: comments {…} dropped, split at ';'; each statement's defined
 * name (before '(' , '=' or ':'). defs gets " name1 name2 … " and body the text of the
 * statement defining `fn` (both caller buffers). */
static void cal_parse(const char *text, char *defs, size_t nd, const char *fn, char *body,
                      size_t nb)
{
    size_t n = strlen(text), o = 0;
    char *s = malloc(n + 1);
    int depth = 0;
    for (size_t k = 0; k < n; k++) {
        if (text[k] == '{')
            depth++;
        else if (text[k] == '}')
            depth--;
        else if (depth == 0)
            s[o++] = text[k];
    }
    s[o] = 0;
    snprintf(defs, nd, " ");
    body[0] = 0;
    for (char *st = strtok(s, ";"); st; st = strtok(NULL, ";")) {
        while (*st == ' ' || *st == '\n' || *st == '\t')
            st++;
        size_t l = strcspn(st, "(=: \t\n");
        if (l == 0 || l > 60)
            continue;
        char name[64];
        memcpy(name, st, l);
        name[l] = 0;
        strncat(defs, name, nd - strlen(defs) - 1);
        strncat(defs, " ", nd - strlen(defs) - 1);
        if (strcmp(name, fn) == 0)
            snprintf(body, nb, "%s", st + l);
    }
    free(s);
}

static int has_word(const char *defs, const char *w)
{
    char k[80];
    snprintf(k, sizeof k, " %s ", w);
    return strstr(defs, k) != NULL;
}

/* ---------------------------------------------------------------- XML (libxml2) */

/* The WavelengthDataDirection texts of a tree file: nrefl, ntrans counted. */
static void tree_blocks(const char *path, int *nrefl, int *ntrans)
{
    *nrefl = *ntrans = -1;
    xmlDocPtr d = xmlReadFile(path, NULL, XML_PARSE_NONET | XML_PARSE_NOBLANKS);
    CHECK_MSG(d != NULL, "%s: not XML", path);
    if (!d)
        return;
    *nrefl = *ntrans = 0;
    xmlNodePtr stack[64];
    int sp = 0;
    stack[sp++] = xmlDocGetRootElement(d);
    while (sp) {
        xmlNodePtr n = stack[--sp];
        for (; n; n = n->next) {
            if (n->type != XML_ELEMENT_NODE)
                continue;
            if (xmlStrcmp(n->name, BAD_CAST "WavelengthDataDirection") == 0) {
                xmlChar *t = xmlNodeGetContent(n);
                *nrefl += strncmp((const char *)t, "Reflection", 10) == 0;
                *ntrans += strncmp((const char *)t, "Transmission", 12) == 0;
                xmlFree(t);
            }
            if (n->children && sp < 64)
                stack[sp++] = n->children;
        }
    }
    xmlFreeDoc(d);
}

/* Every <bsdf type="…"> of a Mitsuba file as " t1 t2 … " (document order). */
static void mitsuba_types(const char *path, char *out, size_t n)
{
    snprintf(out, n, " ");
    xmlDocPtr d = xmlReadFile(path, NULL, XML_PARSE_NONET);
    CHECK_MSG(d != NULL, "%s: not XML", path);
    if (!d)
        return;
    xmlChar *id = xmlGetProp(xmlDocGetRootElement(d), BAD_CAST "id");
    CHECK_MSG(id && strcmp((const char *)id, "w") == 0, "%s: the root bsdf has id %s", path,
              id ? (const char *)id : "(none)");
    xmlFree(id);
    xmlNodePtr stack[64];
    int sp = 0;
    stack[sp++] = xmlDocGetRootElement(d);
    while (sp) {
        xmlNodePtr c = stack[--sp];
        for (; c; c = c->next) {
            if (c->type != XML_ELEMENT_NODE)
                continue;
            if (xmlStrcmp(c->name, BAD_CAST "bsdf") == 0) {
                xmlChar *t = xmlGetProp(c, BAD_CAST "type");
                if (t) {
                    strncat(out, (const char *)t, n - strlen(out) - 1);
                    strncat(out, " ", n - strlen(out) - 1);
                    xmlFree(t);
                }
            }
            if (c->children && sp < 64)
                stack[sp++] = c->children;
        }
    }
    xmlFreeDoc(d);
}

/* ---------------------------------------------------------------- pbrt tokens */

typedef struct pbrt_mat {
    char name[64], type[64];
    char params[16][64]; /* "type name" */
    double vals[16][4];
    int nv[16], np;
} pbrt_mat;

/* The MakeNamedMaterial statements of a .pbrt file: quoted strings, brackets and numbers
 * tokenised, # comments skipped. Returns the count. */
static int pbrt_parse(const char *text, pbrt_mat *m, int max)
{
    int n = -1;
    const char *p = text;
    char tok[256];
    int expect_name = 0, in_param = -1;
    while (*p) {
        if (*p == '#') {
            while (*p && *p != '\n')
                p++;
            continue;
        }
        if (*p == ' ' || *p == '\n' || *p == '\t' || *p == '[' || *p == ']') {
            p++;
            continue;
        }
        if (*p == '"') {
            const char *q = strchr(p + 1, '"');
            if (!q)
                break;
            snprintf(tok, sizeof tok, "%.*s", (int)(q - p - 1), p + 1);
            p = q + 1;
            if (expect_name && n >= 0) {
                snprintf(m[n].name, sizeof m[n].name, "%.63s", tok);
                expect_name = 0;
            } else if (n >= 0 && in_param >= 0 &&
                       strncmp(m[n].params[in_param], "string ", 7) == 0) {
                if (strcmp(m[n].params[in_param], "string type") == 0)
                    snprintf(m[n].type, sizeof m[n].type, "%.63s", tok);
                in_param = -1;
                /* a string list continues ("string materials" [a b]): later strings are
                   taken as new parameter names only if they contain a blank */
            } else if (n >= 0 && strchr(tok, ' ') && m[n].np < 16) {
                snprintf(m[n].params[m[n].np], 64, "%.63s", tok);
                m[n].nv[m[n].np] = 0;
                in_param = m[n].np++;
            }
            continue;
        }
        size_t l = strcspn(p, " \n\t[]\"");
        snprintf(tok, sizeof tok, "%.*s", (int)l, p);
        p += l;
        if (strcmp(tok, "MakeNamedMaterial") == 0) {
            if (n + 1 >= max)
                break;
            n++;
            memset(&m[n], 0, sizeof m[n]);
            expect_name = 1;
            in_param = -1;
        } else if (n >= 0 && in_param >= 0 && m[n].nv[in_param] < 4) {
            m[n].vals[in_param][m[n].nv[in_param]++] = atof(tok);
        }
    }
    return n + 1;
}

static const pbrt_mat *pbrt_type(const pbrt_mat *m, int n, const char *type)
{
    for (int k = 0; k < n; k++)
        if (strcmp(m[k].type, type) == 0)
            return &m[k];
    return NULL;
}

static int pbrt_param(const pbrt_mat *m, const char *suffix)
{
    for (int k = 0; k < m->np; k++) {
        const char *sp = strchr(m->params[k], ' ');
        if (sp && strcmp(sp + 1, suffix) == 0)
            return k;
    }
    return -1;
}

/* ---------------------------------------------------------------- glTF */

static int json_list_has(json_t *a, const char *s)
{
    size_t k;
    json_t *v;
    json_array_foreach(a, k, v)
    {
        if (json_is_string(v) && strcmp(json_string_value(v), s) == 0)
            return 1;
    }
    return 0;
}

static int validate(const char *path)
{
    char cmd[8600], out[65536];
    snprintf(cmd, sizeof cmd, "node '%s/tools/gltf/validate.mjs' '%s' 2>&1", GN_SOURCE_DIR, path);
    FILE *p = popen(cmd, "r");
    if (!p)
        return -1;
    size_t k = fread(out, 1, sizeof out - 1, p);
    out[k] = 0;
    int st = pclose(p);
    fprintf(stderr, "$ %s\n%s", cmd, out);
    if (st == -1 || !WIFEXITED(st))
        return -1;
    return WEXITSTATUS(st) == 0 && strstr(out, ": 0 errors,") ? 0 : 1;
}

/* ---------------------------------------------------------------- the checks */

static void dir_of(double th, double ph, int up, double v[3])
{
    double t = th * M_PI / 180, p = ph * M_PI / 180;
    v[0] = sin(t) * cos(p);
    v[1] = sin(t) * sin(p);
    v[2] = up ? cos(t) : -cos(t);
}

static const char *pname(unsigned parts)
{
    switch (parts) {
    case RF | RB: return "refl";
    case TF | TB: return "trans";
    case RF: return "rfront";
    default: return "all";
    }
}

static void check_set(const gn_fit_result *r, unsigned parts, const char *root)
{
    gn_err e;
    gn_err_clear(&e);
    char dir[4200], path[4400];
    snprintf(dir, sizeof dir, "%s/%s", root, pname(parts));
    fresh_dir(dir);
    gn_export_opts o;
    gn_export_opts_default(&o);
    o.parts = parts;
    o.tree_budget = 0.3; /* a coarse tree: this part is about which blocks exist */
    o.tree_max_bytes = 40000;
    o.tree_max_lg = 5;
    o.nthreads = 2;
    gn_export_repr rep = {GN_EXPORT_FIT, r, NULL};
    for (int t = 0; t < GN_EXPORT_NTARGETS; t++) {
        char *notes = NULL;
        gn_export_files fl;
        CHECK_MSG(gn_export_repr_write(&rep, (gn_export_target)t, dir, "w", &o, &fl, &notes, &e) ==
                      0,
                  "%s %s: %s", pname(parts), gn_export_target_name((gn_export_target)t), e.msg);
        free(notes);
    }
    int R = (parts & (RF | RB)) != 0, T = (parts & (TF | TB)) != 0;

    /* RADIANCE .rad: 3 (front refl), 6 (both refl) or 9 (with transmission) values */
    snprintf(path, sizeof path, "%s/w.rad", dir);
    char *txt = slurp(path);
    double v[9];
    int nr = txt ? rad_reals(txt, v) : -1;
    free(txt);
    int want_nr = T ? 9 : (parts & RB) ? 6 : 3;
    CHECK_MSG(nr == want_nr, "%s: %d real arguments, want %d", pname(parts), nr, want_nr);
    for (int k = 0; k < nr && nr == want_nr; k++) {
        double w = k < 3 ? ((parts & RF) ? KD : 0) : k < 6 ? ((parts & RB) ? KD : 0) : KDT;
        CHECK_MSG(fabs(v[k] - w) < 1e-9, "%s: .rad value %d = %g, want %g", pname(parts), k, v[k],
                  w);
    }
    /* .cal: what is defined, and what the bsdf function calls */
    snprintf(path, sizeof path, "%s/w.cal", dir);
    txt = slurp(path);
    char defs[4096], body[2048];
    cal_parse(txt ? txt : "", defs, sizeof defs, "w_bsdf", body, sizeof body);
    free(txt);
    CHECK_MSG(body[0] != 0, "%s: no w_bsdf in the .cal", pname(parts));
    CHECK_MSG(has_word(defs, "refl") == R && has_word(defs, "cra") == R &&
                  has_word(defs, "ar") == R,
              "%s: .cal reflection terms: %s", pname(parts), defs);
    CHECK_MSG(has_word(defs, "tran") == T && has_word(defs, "ct") == T &&
                  has_word(defs, "at") == T && has_word(defs, "tw") == T,
              "%s: .cal transmission terms: %s", pname(parts), defs);
    CHECK_MSG((strstr(body, "refl(") != NULL) == R && (strstr(body, "tran(") != NULL) == T,
              "%s: w_bsdf %s", pname(parts), body);
    /* the tree: RADIANCE's blocks, one per wanted component */
    int nrefl, ntrans;
    snprintf(path, sizeof path, "%s/w.radiance.xml", dir);
    tree_blocks(path, &nrefl, &ntrans);
    int wr = !!(parts & RF) + !!(parts & RB), wt = !!(parts & TF) + !!(parts & TB);
    CHECK_MSG(nrefl == wr && ntrans == wt, "%s: tree has %d reflection, %d transmission blocks",
              pname(parts), nrefl, ntrans);

    /* Mitsuba: the plugins */
    char mt[1024];
    snprintf(path, sizeof path, "%s/w.mitsuba.xml", dir);
    mitsuba_types(path, mt, sizeof mt);
    CHECK_MSG((strstr(mt, " roughdielectric ") != NULL) == T, "%s: mitsuba %s", pname(parts), mt);
    CHECK_MSG((strstr(mt, " roughconductor ") != NULL) == R &&
                  (strstr(mt, " diffuse ") != NULL) == R,
              "%s: mitsuba %s", pname(parts), mt);
    CHECK_MSG(strstr(mt, " null ") == NULL, "%s: mitsuba %s", pname(parts), mt);
    CHECK_MSG((strstr(mt, " twosided ") != NULL) == ((parts & RB) != 0), "%s: mitsuba %s",
              pname(parts), mt);

    /* pbrt: the material types and their parameters */
    snprintf(path, sizeof path, "%s/w.pbrt", dir);
    txt = slurp(path);
    pbrt_mat pm[8];
    int np = txt ? pbrt_parse(txt, pm, 8) : 0;
    free(txt);
    CHECK_MSG(np == 3, "%s: %d pbrt materials", pname(parts), np);
    const pbrt_mat *mix = pbrt_type(pm, np, "mix");
    CHECK_MSG(mix && strcmp(mix->name, "w") == 0, "%s: pbrt: no mix named w", pname(parts));
    const pbrt_mat *die = pbrt_type(pm, np, "dielectric"), *con = pbrt_type(pm, np, "conductor");
    const pbrt_mat *dt = pbrt_type(pm, np, "diffusetransmission"),
                   *df = pbrt_type(pm, np, "diffuse");
    if (T) {
        CHECK_MSG(die && dt && !con && !df, "%s: pbrt types", pname(parts));
        int k = dt ? pbrt_param(dt, "reflectance") : -1;
        CHECK_MSG(k >= 0 && dt->nv[k] == 3, "%s: pbrt diffusetransmission reflectance",
                  pname(parts));
        if (k >= 0)
            for (int j = 0; j < 3; j++)
                CHECK_MSG(R ? dt->vals[k][j] > 0 : dt->vals[k][j] == 0,
                          "%s: pbrt diffuse reflectance %g", pname(parts), dt->vals[k][j]);
    } else {
        CHECK_MSG(con && df && !die && !dt, "%s: pbrt types", pname(parts));
        for (int m = 0; m < np; m++)
            CHECK_MSG(pbrt_param(&pm[m], "transmittance") < 0 && pbrt_param(&pm[m], "eta") < 0,
                      "%s: pbrt %s has a transmission parameter", pname(parts), pm[m].name);
        int k = con ? pbrt_param(con, "roughness") : -1;
        CHECK_MSG(k >= 0 && fabs(con->vals[k][0] - r->model.nl.alpha_rx) < 1e-6,
                  "%s: pbrt conductor roughness", pname(parts));
    }

    /* glTF: extensions, factors, and the validator */
    snprintf(path, sizeof path, "%s/w.gltf", dir);
    json_error_t je;
    json_t *g = json_load_file(path, 0, &je);
    CHECK_MSG(g != NULL, "%s: %s", path, je.text);
    json_t *used = json_object_get(g, "extensionsUsed");
    json_t *mat = json_array_get(json_object_get(g, "materials"), 0);
    json_t *ext = json_object_get(mat, "extensions");
    static const char *const text[] = {"KHR_materials_transmission", "KHR_materials_volume",
                                       "KHR_materials_diffuse_transmission"};
    for (int k = 0; k < 3; k++) {
        CHECK_MSG(json_list_has(used, text[k]) == T, "%s: glTF extensionsUsed %s", pname(parts),
                  text[k]);
        CHECK_MSG((json_object_get(ext, text[k]) != NULL) == T, "%s: glTF material %s",
                  pname(parts), text[k]);
    }
    double sf = json_number_value(
        json_object_get(json_object_get(ext, "KHR_materials_specular"), "specularFactor"));
    CHECK_MSG(R ? sf > 0 : sf == 0, "%s: glTF specularFactor %g", pname(parts), sf);
    CHECK_MSG(json_is_true(json_object_get(mat, "doubleSided")) == (T || (parts & RB)),
              "%s: glTF doubleSided", pname(parts));
    json_decref(g);
    CHECK_MSG(validate(path) == 0, "%s: glTF-Validator rejects %s", pname(parts), path);

    /* evaluation: omitted parts are 0; kept reflection equals the full export's */
    for (int k = 0; k < 12; k++) {
        double i[3], ov[3];
        int ifront = k % 2 == 0, ofront = (k / 2) % 2 == 0;
        dir_of(10 + 5 * k, 20 * k, ifront, i);
        dir_of(25 + 3 * k, 180 + 15 * k, ofront, ov);
        unsigned pk = ifront == ofront ? (ifront ? RF : RB) : (ifront ? TF : TB);
        for (int t = 0; t < GN_EXPORT_NTARGETS; t++) {
            double f = gn_export_eval_parts(r, (gn_export_target)t, parts, i, ov);
            double full = gn_export_eval(r, (gn_export_target)t, i, ov);
            if (!(pk & parts) && pk & (RF | RB) && t != GN_EXPORT_PBRT)
                CHECK_MSG(f == 0, "%s %s: omitted reflection evaluates %g", pname(parts),
                          gn_export_target_name((gn_export_target)t), f);
            if (!(pk & parts) && pk & (TF | TB))
                CHECK_MSG(f == 0, "%s %s: omitted transmission evaluates %g", pname(parts),
                          gn_export_target_name((gn_export_target)t), f);
            if ((pk & parts) && (pk & (RF | RB)) && t != GN_EXPORT_PBRT && t != GN_EXPORT_GLTF)
                CHECK_MSG(fabs(f - full) <= 1e-9 * fabs(full),
                          "%s %s: reflection %g, full export %g", pname(parts),
                          gn_export_target_name((gn_export_target)t), f, full);
        }
    }
}

/* Relative RMS of the tree file against the fit's specular part on this test's own
 * random pairs of component p (uniform directions). */
static double tree_err(const char *path, const gn_fit_result *r, gn_part p)
{
    gn_bxml x;
    gn_err e;
    gn_err_clear(&e);
    CHECK_MSG(gn_bxml_read(path, &x, &e) == 0, "%s", e.msg);
    gn_walter spec = r->model;
    spec.c[GN_COL_KD] = spec.c[GN_COL_KDT] = 0;
    uint64_t s = 12345;
    double num = 0, den = 0;
    for (int k = 0; k < 30000; k++) {
        double u[4];
        for (int j = 0; j < 4; j++) {
            s = s * 2862933555777941757ull + 3037000493ull;
            u[j] = (double)(s >> 11) / 9007199254740992.0;
        }
        double i[3], o[3];
        dir_of(acos(u[0]) * 180 / M_PI, 360 * u[1], p == GN_PART_RF || p == GN_PART_TF, i);
        dir_of(acos(u[2]) * 180 / M_PI, 360 * u[3], p == GN_PART_RF || p == GN_PART_TB, o);
        double f = gn_walter_value(&spec, i, o), t = gn_bxml_eval(&x, i, o);
        num += (t - f) * (t - f);
        den += f * f;
    }
    gn_bxml_free(&x);
    return sqrt(num / den);
}

/* The RADIANCE export of r into dir (w.*) with parts, tree budget, cap and depth (0: the
 * export's), on 2 threads; *fl and *notes (malloc'd, may be NULL) as it gives them. */
static void export_tree(const gn_fit_result *r, const char *dir, unsigned parts, double budget,
                        size_t max_bytes, int max_lg, gn_export_files *fl, char **notes)
{
    gn_err e;
    gn_err_clear(&e);
    gn_export_repr rep = {GN_EXPORT_FIT, r, NULL};
    gn_export_opts o;
    gn_export_opts_default(&o);
    o.parts = parts;
    o.nthreads = 2;
    o.tree_budget = budget;
    o.tree_max_bytes = max_bytes;
    o.tree_max_lg = max_lg;
    CHECK_MSG(gn_export_repr_write(&rep, GN_EXPORT_RADIANCE, dir, "w", &o, fl, notes, &e) == 0,
              "%s", e.msg);
}

static void check_budget(const gn_fit_result *r, const char *root)
{
    char dir[4200], path[4400];
    snprintf(dir, sizeof dir, "%s/budget", root);
    fresh_dir(dir);
    snprintf(path, sizeof path, "%s/w.radiance.xml", dir);
    gn_export_files fl;
    char *notes = NULL;
    export_tree(r, dir, RF, 0.01, 12000, 8, &fl, &notes); /* unreachable within 12000 bytes */
    fprintf(stderr, "missed: %s\n%s", fl.tree.line, notes ? notes : "");
    CHECK(fl.tree.built && !fl.tree.met);
    CHECK(fl.tree.bytes <= 12000 && fl.tree.cap == 12000);
    CHECK(fl.tree.error > 0.01);
    CHECK_MSG(strstr(fl.tree.line, "missed by") && strstr(fl.tree.line, "max_tree_bytes"), "%s",
              fl.tree.line);
    CHECK(notes && strstr(notes, fl.tree.line));
    free(notes);
    struct stat st;
    CHECK(stat(path, &st) == 0 && st.st_size < 12000 + 4000); /* one component + the XML frame */
    double err = tree_err(path, r, GN_PART_RF);
    CHECK_MSG(err > 0.01 && fabs(err - fl.tree.error) < 0.25 * fl.tree.error,
              "re-measured %g, the export says %g", err, fl.tree.error);
    char want[64];
    snprintf(want, sizeof want, "missed by %.3g", fl.tree.error - 0.01);
    CHECK_MSG(strstr(fl.tree.line, want) != NULL, "%s", fl.tree.line);

    /* reachable */
    notes = NULL;
    export_tree(r, dir, RF, 0.35, 200000, 8, &fl, &notes);
    fprintf(stderr, "met: %s\n", fl.tree.line);
    free(notes);
    CHECK(fl.tree.built && fl.tree.met && fl.tree.error <= 0.35);
    CHECK_MSG(strstr(fl.tree.line, "meets budget 0.35"), "%s", fl.tree.line);
    err = tree_err(path, r, GN_PART_RF);
    CHECK_MSG(err <= 0.35 * 1.25, "re-measured %g against budget 0.35", err);
}

/* A transmission-only export read back (gn_bxml_read) serves the user's pairs of the
 * wanted direction: light in front for t_front, behind for t_back (RADIANCE's reader,
 * gn_bxml_eval, picks the block by the view's side, so the block written must be the one
 * it reads, not merely one named after the part). */
static void check_trans_blocks(const gn_fit_result *r, const char *root)
{
    static const unsigned sets[2] = {TF, TB};
    for (int k = 0; k < 2; k++) {
        char dir[4200], path[4400];
        snprintf(dir, sizeof dir, "%s/trans%d", root, k);
        fresh_dir(dir);
        gn_export_files fl;
        /* depth 8, shallower than the default 10: seconds, not tens of seconds */
        export_tree(r, dir, sets[k], 0.2, 100000, 8, &fl, NULL);
        snprintf(path, sizeof path, "%s/w.radiance.xml", dir);
        for (int p = GN_PART_TF; p <= GN_PART_TB; p++) {
            if (!(sets[k] & (1u << p)))
                continue;
            double err = tree_err(path, r, (gn_part)p);
            fprintf(stderr,
                    "transmission-only export %u: %s pairs relative RMS %.3g (export says "
                    "%.3g)\n",
                    sets[k], p == GN_PART_TF ? "t_front" : "t_back", err, fl.tree.error);
            /* a wrong block read through RADIANCE's reciprocal fallback is off by η² = 2.25:
             * relative RMS ≈ 0.56 (t_front) and 1.25 (t_back) */
            CHECK_MSG(err < 0.45, "parts %u: %s pairs read back with relative RMS %g", sets[k],
                      p == GN_PART_TF ? "t_front" : "t_back", err);
            CHECK(fl.tree.met == (fl.tree.error <= 0.2));
            CHECK_MSG(err <= fl.tree.error * 1.25 + 1e-3,
                      "parts %u: read back %g, the export reports %g", sets[k], err, fl.tree.error);
        }
    }
}

/* The demo's sample (the simulator's Walter truth in scripts/demo) for the window scene:
 * t_front to 0.1 within 1 MB per component. The first tree misses by the export's measure
 * (0.106 at 545 kB) and the deeper rebuild does worse (0.114 at the cap): the export must
 * go back to the first depth with a tighter budget and meet it — re-measured here from the
 * file on this test's own pairs. */
static void check_window(const char *root)
{
    gn_walter_params p;
    memset(&p, 0, sizeof p);
    p.model = GN_MODEL_WALTER;
    p.kd = 0.02, p.ksr = 0.9, p.f0r = 0.04, p.alpha_r = p.alpha_rx = p.alpha_ry = 0.08;
    p.kst = 0.85, p.alpha_t = 0.15, p.eta_i = 1, p.eta_o = 1.5, p.f0t = 0.04, p.kdt = 0;
    gn_fit_result r = export_fit_of(&p);
    char dir[4200], path[4400];
    snprintf(dir, sizeof dir, "%s/window", root);
    fresh_dir(dir);
    gn_export_files fl;
    char *notes = NULL;
    export_tree(&r, dir, TF, 0.1, 1000000, 0, &fl, &notes);
    fprintf(stderr, "window t_front: %s\n%s", fl.tree.line, notes ? notes : "");
    free(notes);
    CHECK_MSG(fl.tree.built && fl.tree.met && fl.tree.error <= 0.1, "%s", fl.tree.line);
    CHECK(fl.tree.max_component_bytes <= 1000000);
    snprintf(path, sizeof path, "%s/w.radiance.xml", dir);
    double err = tree_err(path, &r, GN_PART_TF);
    fprintf(stderr, "window t_front re-measured: %.4f\n", err);
    CHECK_MSG(err <= 0.1 * 1.1, "re-measured %g against budget 0.1", err);
    gn_fit_result_free(&r);
}

int main(void)
{
    char root[4096];
    snprintf(root, sizeof root, "%s/tests/export-parts", GN_BINARY_DIR);
    CHECK(mkdir(root, 0777) == 0 || errno == EEXIST);
    gn_fit_result r = make();
    static const unsigned sets[4] = {RF | RB, TF | TB, RF, RF | RB | TF | TB};
    for (int k = 0; k < 4; k++)
        check_set(&r, sets[k], root);
    check_budget(&r, root);
    check_trans_blocks(&r, root);
    check_window(root);
    gn_fit_result_free(&r);
    return check_done("test_export_parts");
}
