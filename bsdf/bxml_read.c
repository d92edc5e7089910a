/* bxml_read.c — read an LBNL/RADIANCE BSDF XML file (bsdf.h gn_bxml_read) with libxml2, with
 * what RADIANCE's SDloadFile/SDloadTre/SDloadMtx accept: root WindowElement in the default
 * namespace, FileType BSDF if present, Optical/Layer, DataDefinition/IncidentDataStructure
 * TensorTree3 | TensorTree4 (blocks with AngleBasis LBNL/Shirley-Chiu, tree text parsed by
 * gn_ttree_parse) or Columns | Rows (Klems: bases named or defined by AngleBasisBlocks in
 * DataDefinition, ColumnAngleBasis = incident, RowAngleBasis = outgoing). Only Wavelength
 * "Visible" (CIE-Y) is kept; other WavelengthData and directions (Absorbed …) are read past.
 * WavelengthDataDirection goes to the part RADIANCE loads it into (gn_part_xml_name: front
 * and back reversed). Values may be separated by blanks or commas; negatives become 0.
 * Errors are one line: file:line: element: what is wrong. */
#include "bsdf.h"

#include <ctype.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_BASES 8

typedef struct rd {
    const char *path;
    gn_err *e;
    gn_klems_basis bases[MAX_BASES];
    int nbases;
} rd;

static int eq_nocase(const char *a, const char *b)
{
    for (; *a && *b; a++, b++)
        if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
            return 0;
    return *a == *b;
}

static long line_of(xmlNodePtr n)
{
    return n ? xmlGetLineNo(n) : 0;
}

static int err_at(rd *r, xmlNodePtr n, int code, const char *fmt, const char *a, const char *b)
{
    char msg[400];
    snprintf(msg, sizeof msg, fmt, a ? a : "", b ? b : "");
    return gn_err_set(r->e, code, "%s:%ld: %s", r->path, line_of(n), msg);
}

/* An element of the default namespace (no prefix) named name. */
static int is_elem(xmlNodePtr c, const char *name)
{
    return c && c->type == XML_ELEMENT_NODE && (!c->ns || !c->ns->prefix) &&
           strcmp((const char *)c->name, name) == 0;
}

static xmlNodePtr child(xmlNodePtr n, const char *name)
{
    for (xmlNodePtr c = n ? n->children : NULL; c; c = c->next)
        if (is_elem(c, name))
            return c;
    return NULL;
}

static xmlNodePtr next_sib(xmlNodePtr n, const char *name)
{
    for (xmlNodePtr c = n ? n->next : NULL; c; c = c->next)
        if (is_elem(c, name))
            return c;
    return NULL;
}

/* The element's text without leading/trailing blanks, malloc'd ("" for none); NULL only when
 * out of memory. */
static char *text_of(xmlNodePtr n)
{
    xmlChar *s = n ? xmlNodeGetContent(n) : NULL;
    const char *b = s ? (const char *)s : "";
    while (*b && isspace((unsigned char)*b))
        b++;
    size_t l = strlen(b);
    while (l && isspace((unsigned char)b[l - 1]))
        l--;
    char *out = malloc(l + 1);
    if (out) {
        memcpy(out, b, l);
        out[l] = 0;
    }
    if (s)
        xmlFree(s);
    return out;
}

/* Copy a short text field (Name, Manufacturer, …) if present. */
static void copy_field(xmlNodePtr mat, const char *name, char *dst, size_t n)
{
    xmlNodePtr c = child(mat, name);
    if (!c)
        return;
    char *s = text_of(c);
    if (s)
        snprintf(dst, n, "%s", s);
    free(s);
}

/* Thickness in mm from its text and unit (RADIANCE's to_meters units, case-insensitive;
 * no unit: meter). */
static int thickness(rd *r, xmlNodePtr th, double *mm)
{
    static const struct {
        const char *u;
        double f;
    } units[] = {
        {"meter", 1000}, {"foot", 304.8}, {"inch", 25.4}, {"centimeter", 10}, {"millimeter", 1},
    };
    char *s = text_of(th);
    xmlChar *u = xmlGetProp(th, (const xmlChar *)"unit");
    double f = u ? -1 : 1000;
    for (size_t k = 0; u && k < sizeof units / sizeof units[0]; k++)
        if (eq_nocase((const char *)u, units[k].u))
            f = units[k].f;
    char *end = NULL;
    double v = s ? strtod(s, &end) : NAN;
    int rc = 0;
    if (f < 0)
        rc = err_at(r, th, GN_EFORMAT,
                    "Thickness: unit \"%s\" unknown (meter, foot, inch, centimeter, millimeter)",
                    (const char *)u, NULL);
    else if (s && !*s)
        rc = 0; /* empty: not given (RADIANCE reads it as 0) */
    else if (!s || end == s || *end || !(v >= 0) || !isfinite(v))
        rc = err_at(r, th, GN_EFORMAT, "Thickness: \"%s\" is not a length >= 0", s, NULL);
    else
        *mm = v * f;
    free(s);
    if (u)
        xmlFree(u);
    return rc;
}

static const gn_klems_basis *find_basis(const rd *r, const char *name)
{
    for (int k = 0; k < r->nbases; k++)
        if (eq_nocase(name, r->bases[k].name))
            return &r->bases[k];
    return NULL;
}

/* A number element's value (Theta bounds, nPhis). */
static int number_of(rd *r, xmlNodePtr parent, const char *name, xmlNodePtr where, double *v)
{
    xmlNodePtr c = child(parent, name);
    if (!c)
        return err_at(r, where, GN_EFORMAT, "AngleBasisBlock: no %s", name, NULL);
    char *s = text_of(c), *end = NULL;
    double x = s ? strtod(s, &end) : NAN;
    int ok = s && end != s && !*end && isfinite(x);
    int rc = ok ? 0 : err_at(r, c, GN_EFORMAT, "%s: \"%s\" is not a number", name, s);
    free(s);
    if (ok)
        *v = x;
    return rc;
}

/* One DataDefinition/AngleBasis: a name RADIANCE already knows is taken as that basis (as
 * bsdf_m.c load_angle_basis does); otherwise its blocks define bands: ThetaBounds
 * (LowerTheta must equal the previous UpperTheta; the first band starts at 0) and nPhis
 * (≥ 1; 1 only for a band starting at 0). */
static int load_basis(rd *r, xmlNodePtr ab)
{
    xmlNodePtr nm = child(ab, "AngleBasisName");
    char *name = nm ? text_of(nm) : NULL;
    int rc = 0;
    if (!name || !*name) {
        rc = err_at(r, ab, GN_EFORMAT, "AngleBasis: no AngleBasisName", NULL, NULL);
        goto out;
    }
    if (find_basis(r, name))
        goto out;
    if (r->nbases >= MAX_BASES) {
        rc = err_at(r, ab, GN_ERANGE, "AngleBasis \"%s\": too many angle bases", name, NULL);
        goto out;
    }
    gn_klems_basis *b = &r->bases[r->nbases];
    memset(b, 0, sizeof *b);
    snprintf(b->name, sizeof b->name, "%s", name);
    for (xmlNodePtr blk = child(ab, "AngleBasisBlock"); blk;
         blk = next_sib(blk, "AngleBasisBlock")) {
        if (b->nbands >= GN_KLEMS_MAXBANDS) {
            rc = err_at(r, blk, GN_ERANGE, "AngleBasis \"%s\": more than 16 AngleBasisBlocks", name,
                        NULL);
            goto out;
        }
        xmlNodePtr tb = child(blk, "ThetaBounds");
        if (!tb) {
            rc =
                err_at(r, blk, GN_EFORMAT, "AngleBasisBlock of \"%s\": no ThetaBounds", name, NULL);
            goto out;
        }
        double lo, hi, np;
        if ((rc = number_of(r, tb, "LowerTheta", tb, &lo)) ||
            (rc = number_of(r, tb, "UpperTheta", tb, &hi)) ||
            (rc = number_of(r, blk, "nPhis", blk, &np)))
            goto out;
        int j = b->nbands;
        double prev = j ? b->theta_hi[j - 1] : 0.0;
        if (j && fabs(lo - prev) > 1e-6 * fabs(prev)) {
            rc = err_at(r, blk, GN_EFORMAT,
                        "AngleBasisBlock of \"%s\": LowerTheta does not match the previous "
                        "UpperTheta",
                        name, NULL);
            goto out;
        }
        if (!(hi > prev) || !(hi <= 90) || np != floor(np) || np < 1 || np > 100000 ||
            (np == 1 && prev > 1e-6)) {
            rc = err_at(r, blk, GN_EFORMAT,
                        "AngleBasisBlock of \"%s\": bad ThetaBounds or nPhis (nPhis 1 only for "
                        "a band from 0)",
                        name, NULL);
            goto out;
        }
        b->theta_lo[j] = prev;
        b->theta_hi[j] = hi;
        b->nphi[j] = (int)np;
        b->n += (int)np;
        b->nbands++;
    }
    if (b->nbands == 0) {
        rc = err_at(r, ab, GN_EFORMAT, "AngleBasis \"%s\": no AngleBasisBlock", name, NULL);
        goto out;
    }
    r->nbases++;
out:
    free(name);
    return rc;
}

/* Klems ScatteringData: exactly nin·nout values separated by blanks and at most one comma,
 * Columns: value k → m[k] (each text row one outgoing patch); Rows: value k → row k/nout
 * is the incident patch. Negatives → 0. */
static int load_matrix(rd *r, xmlNodePtr sd, const char *dir, gn_klems *k, int rows)
{
    size_t nin = (size_t)k->in.n, nout = (size_t)k->out.n, want = nin * nout;
    char *s = text_of(sd);
    if (!s)
        return gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
    k->m = calloc(want, sizeof *k->m);
    if (!k->m) {
        free(s);
        return gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
    }
    const char *p = s;
    size_t cnt = 0;
    int rc = 0;
    char msg[300];
    while (*p) {
        char *end;
        double v = strtod(p, &end);
        if (end == p || !isfinite(v)) {
            long line = line_of(sd);
            for (const char *c = s; c < p; c++)
                line += *c == '\n';
            snprintf(msg, sizeof msg, "ScatteringData (%s): value %zu is not a number", dir,
                     cnt + 1);
            rc = gn_err_set(r->e, GN_EFORMAT, "%s:%ld: %s", r->path, line, msg);
            break;
        }
        if (cnt < want) {
            size_t at = cnt;
            if (rows)
                at = (cnt % nout) * nin + cnt / nout;
            k->m[at] = v > 0 ? v : 0.0;
        }
        cnt++;
        p = end;
        while (isspace((unsigned char)*p))
            p++;
        if (*p == ',') {
            p++;
            while (isspace((unsigned char)*p))
                p++;
        }
    }
    if (!rc && cnt != want) {
        snprintf(msg, sizeof msg,
                 "ScatteringData (%s): %zu values, but bases \"%s\" (%zu) × \"%s\" (%zu) need %zu",
                 dir, cnt, k->in.name, nin, k->out.name, nout, want);
        rc = gn_err_set(r->e, GN_EFORMAT, "%s:%ld: %s", r->path, line_of(sd), msg);
    }
    free(s);
    if (rc) {
        free(k->m);
        k->m = NULL;
    }
    return rc;
}

/* One WavelengthDataBlock of a Visible WavelengthData. */
static int load_block(rd *r, xmlNodePtr blk, gn_bxml *x, int rows)
{
    xmlNodePtr dn = child(blk, "WavelengthDataDirection");
    if (!dn)
        return err_at(r, blk, GN_EFORMAT, "WavelengthDataBlock: no WavelengthDataDirection", NULL,
                      NULL);
    char *dir = text_of(dn);
    if (!dir)
        return gn_err_set(r->e, GN_ENOMEM, "%s: out of memory", r->path);
    int part = -1, rc = 0;
    for (int p = 0; p < 4; p++)
        if (eq_nocase(dir, gn_part_xml_name((gn_part)p)))
            part = p;
    if (part < 0) { /* Absorbed Front/Back etc.: not a BSDF component */
        free(dir);
        return 0;
    }
    xmlNodePtr sd = child(blk, "ScatteringData");
    if (!sd) {
        rc = err_at(r, blk, GN_EFORMAT, "WavelengthDataBlock (%s): no ScatteringData", dir, NULL);
        goto out;
    }
    if (x->kind != GN_BXML_KLEMS) {
        xmlNodePtr ab = child(blk, "AngleBasis");
        char *abn = ab ? text_of(ab) : NULL;
        if (!abn || !eq_nocase(abn, "LBNL/Shirley-Chiu")) {
            rc = err_at(r, ab ? ab : blk, GN_EFORMAT,
                        "WavelengthDataBlock (%s): tensor tree needs AngleBasis "
                        "LBNL/Shirley-Chiu, found \"%s\"",
                        dir, abn ? abn : "(none)");
            free(abn);
            goto out;
        }
        free(abn);
        xmlChar *txt = xmlNodeGetContent(sd);
        rc = gn_ttree_parse(&x->tt[part], x->kind == GN_BXML_TT4 ? 4 : 3,
                            txt ? (const char *)txt : "", r->path, (int)line_of(sd), r->e);
        if (txt)
            xmlFree(txt);
        if (!rc)
            x->has[part] = 1;
        goto out;
    }
    const char *which[2] = {"ColumnAngleBasis", "RowAngleBasis"};
    const gn_klems_basis *bs[2];
    for (int w = 0; w < 2; w++) {
        xmlNodePtr bn = child(blk, which[w]);
        char *name = bn ? text_of(bn) : NULL;
        bs[w] = name && *name ? find_basis(r, name) : NULL;
        if (!bs[w]) {
            char what[200];
            snprintf(what, sizeof what, "%s", which[w]);
            if (!name || !*name)
                rc = err_at(r, blk, GN_EFORMAT, "WavelengthDataBlock (%s): no %s", dir, what);
            else
                rc = err_at(r, bn, GN_ENOTFOUND,
                            "%s: angle basis \"%s\" unknown (not LBNL/Klems Full, Half, Quarter "
                            "and not defined in DataDefinition)",
                            what, name);
            free(name);
            goto out;
        }
        free(name);
    }
    gn_klems_free(&x->kl[part]);
    x->has[part] = 0;
    x->kl[part].in = *bs[0];
    x->kl[part].out = *bs[1];
    rc = load_matrix(r, sd, dir, &x->kl[part], rows);
    if (!rc)
        x->has[part] = 1;
out:
    free(dir);
    return rc;
}

/* Everything below the root. */
static int load_doc(rd *r, xmlNodePtr root, gn_bxml *x)
{
    if (!is_elem(root, "WindowElement"))
        return err_at(r, root, GN_EFORMAT,
                      "root element is <%s>, not WindowElement (in the default namespace)",
                      root ? (const char *)root->name : "?", NULL);
    xmlNodePtr ft = child(root, "FileType");
    if (ft) {
        char *s = text_of(ft);
        int bad = !s || strcmp(s, "BSDF") != 0;
        int rc = bad ? err_at(r, ft, GN_EFORMAT, "FileType is \"%s\", not BSDF", s, NULL) : 0;
        free(s);
        if (rc)
            return rc;
    }
    xmlNodePtr layer = child(child(root, "Optical"), "Layer");
    if (!layer)
        return err_at(r, root, GN_EFORMAT, "WindowElement: no Optical/Layer", NULL, NULL);
    xmlNodePtr mat = child(layer, "Material");
    if (mat) {
        copy_field(mat, "Name", x->name, sizeof x->name);
        copy_field(mat, "Manufacturer", x->manufacturer, sizeof x->manufacturer);
        copy_field(mat, "DeviceType", x->device_type, sizeof x->device_type);
        xmlNodePtr th = child(mat, "Thickness");
        int rc = th ? thickness(r, th, &x->thickness_mm) : 0;
        if (rc)
            return rc;
    }
    xmlNodePtr dd = child(layer, "DataDefinition");
    xmlNodePtr ids = child(dd, "IncidentDataStructure");
    if (!ids)
        return err_at(r, dd ? dd : layer, GN_EFORMAT,
                      "Layer: no DataDefinition/IncidentDataStructure", NULL, NULL);
    char *kind = text_of(ids);
    int rows = 0;
    gn_bxml_kind k;
    if (kind && eq_nocase(kind, "TensorTree3"))
        k = GN_BXML_TT3;
    else if (kind && eq_nocase(kind, "TensorTree4"))
        k = GN_BXML_TT4;
    else if (kind && (eq_nocase(kind, "Columns") || eq_nocase(kind, "Rows"))) {
        k = GN_BXML_KLEMS;
        rows = eq_nocase(kind, "Rows");
    } else {
        int rc = err_at(r, ids, GN_EFORMAT,
                        "IncidentDataStructure \"%s\" unsupported (TensorTree3, TensorTree4, "
                        "Columns, Rows)",
                        kind, NULL);
        free(kind);
        return rc;
    }
    free(kind);
    x->kind = k;
    for (int p = 0; p < 4; p++)
        gn_ttree_init(&x->tt[p], k == GN_BXML_TT4 ? 4 : 3);
    if (k == GN_BXML_KLEMS)
        for (xmlNodePtr ab = child(dd, "AngleBasis"); ab; ab = next_sib(ab, "AngleBasis")) {
            int rc = load_basis(r, ab);
            if (rc)
                return rc;
        }
    for (xmlNodePtr wd = child(layer, "WavelengthData"); wd; wd = next_sib(wd, "WavelengthData")) {
        xmlNodePtr wl = child(wd, "Wavelength");
        char *w = wl ? text_of(wl) : NULL;
        int vis = w && eq_nocase(w, "Visible");
        free(w);
        if (!vis)
            continue; /* Solar, NIR, CIE-u/v, CIE-X/Z: not CIE-Y */
        for (xmlNodePtr blk = child(wd, "WavelengthDataBlock"); blk;
             blk = next_sib(blk, "WavelengthDataBlock")) {
            int rc = load_block(r, blk, x, rows);
            if (rc)
                return rc;
        }
    }
    if (!x->has[0] && !x->has[1] && !x->has[2] && !x->has[3])
        return err_at(r, layer, GN_EFORMAT,
                      "Layer: no WavelengthData with Wavelength Visible and a Transmission or "
                      "Reflection block",
                      NULL, NULL);
    return 0;
}

/* Whole file into memory (NUL-terminated). */
static char *slurp(const char *path, size_t *len, gn_err *e)
{
    FILE *f = gn_fopen_regular(path, e);
    if (!f)
        return NULL;
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    while (buf) {
        if (n + 1 >= cap) {
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                buf = NULL;
                break;
            }
            buf = nb;
            cap *= 2;
        }
        size_t got = fread(buf + n, 1, cap - 1 - n, f);
        n += got;
        if (got == 0)
            break;
    }
    int ioerr = ferror(f);
    fclose(f);
    if (!buf) {
        gn_err_set(e, GN_ENOMEM, "%s: out of memory", path);
        return NULL;
    }
    if (ioerr) {
        free(buf);
        gn_err_set(e, GN_EIO, "%s: read error", path);
        return NULL;
    }
    buf[n] = 0;
    *len = n;
    return buf;
}

/* Text before the first '<' (after a UTF-8 BOM and blanks): the file is not XML. */
static int check_start(const char *path, const char *buf, gn_err *e)
{
    const char *p = buf;
    if ((unsigned char)p[0] == 0xEF && (unsigned char)p[1] == 0xBB && (unsigned char)p[2] == 0xBF)
        p += 3;
    int line = 1;
    while (*p && isspace((unsigned char)*p))
        line += *p++ == '\n';
    if (*p == '<')
        return 0;
    if (!*p)
        return gn_err_set(e, GN_EFORMAT, "%s: empty file, not a BSDF XML document", path);
    char snip[48];
    size_t k = 0;
    for (; k < 40 && p[k] && p[k] != '\n' && p[k] != '\r'; k++)
        snip[k] = (p[k] >= 32 && p[k] < 127) ? p[k] : '?';
    snip[k] = 0;
    return gn_err_set(e, GN_EFORMAT, "%s:%d: not an XML document: text before '<?xml' (\"%s%s\")",
                      path, line, snip, p[k] && p[k] != '\n' && p[k] != '\r' ? "…" : "");
}

int gn_bxml_read(const char *path, gn_bxml *x, gn_err *e)
{
    gn_bxml_init(x, GN_BXML_TT3);
    size_t len = 0;
    char *buf = slurp(path, &len, e);
    if (!buf)
        return e && e->code ? e->code : GN_EIO;
    int rc = check_start(path, buf, e);
    if (rc) {
        free(buf);
        return rc;
    }
    xmlParserCtxtPtr ctxt = xmlNewParserCtxt();
    if (!ctxt) {
        free(buf);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory (XML parser)", path);
    }
    xmlDocPtr doc = xmlCtxtReadMemory(ctxt, buf, (int)len, path, NULL,
                                      XML_PARSE_NONET | XML_PARSE_HUGE | XML_PARSE_NOERROR |
                                          XML_PARSE_NOWARNING | XML_PARSE_BIG_LINES);
    free(buf);
    if (!doc) {
        xmlErrorPtr xe = xmlCtxtGetLastError(ctxt);
        char msg[300];
        snprintf(msg, sizeof msg, "%s", xe && xe->message ? xe->message : "not well-formed");
        size_t l = strlen(msg);
        while (l && (msg[l - 1] == '\n' || msg[l - 1] == ' '))
            msg[--l] = 0;
        rc = gn_err_set(e, GN_EFORMAT, "%s:%d: XML: %s", path, xe ? xe->line : 0, msg);
        xmlFreeParserCtxt(ctxt);
        return rc;
    }
    rd r = {.path = path, .e = e, .nbases = 0};
    const char *names[3] = {"LBNL/Klems Full", "LBNL/Klems Half", "LBNL/Klems Quarter"};
    for (int k = 0; k < 3; k++)
        gn_klems_basis_named(names[k], &r.bases[r.nbases++], NULL);
    rc = load_doc(&r, xmlDocGetRootElement(doc), x);
    xmlFreeDoc(doc);
    xmlFreeParserCtxt(ctxt);
    if (rc)
        gn_bxml_free(x);
    else
        gn_bxml_prepare(x);
    return rc;
}
