/* export_gltf.c — glTF 2.0 export: a complete asset (asset 2.0, one scene, one node, one
 * unit quad with POSITION/NORMAL/TEXCOORD_0 in an embedded base64 buffer) carrying the
 * material (KHR_materials_transmission, _ior, _specular, _volume with thickness 0 =
 * thin-walled, _diffuse_transmission, each listed in extensionsUsed when used), so the
 * Khronos glTF-Validator accepts the file (tests/export). The spec's BSDF is
 * fresnel_mix(ior, base = mix(diffuse, specular_btdf, transmission), layer = specular_brdf,
 * weight = specularFactor), one GGX roughness (α = roughness²) for both lobes, and a
 * thin-walled transmission lobe mirrored through the surface — the fit's thin variant.
 * Mapping: specularFactor = ksr and ior from f0r reproduce the reflection lobe exactly;
 * transmission and the diffuse parts match at normal incidence. gn_export_gltf_eval
 * re-evaluates the written material with the spec's formulas (V = viewer = our o).
 * Components not wanted: reflection only has no transmission extension (transmission,
 * volume, diffuse transmission), and front-only reflection is single-sided; transmission
 * only turns the specular layer off (specularFactor 0) and sends the diffuse part through
 * (diffuseTransmissionFactor 1): no reflection at all. */
#include "internal.h"

#include <stdint.h>
#include <stdio.h>
#include <string.h>

typedef struct gl {
    double alpha, ior, f0, spec, trans, base, dtrans;
    int two; /* doubleSided */
} gl;

static void gl_of(const gn_fit_result *r, unsigned parts, gl *x)
{
    const gn_walter *m = &r->model;
    int R = (parts & GN_X_R) != 0, T = (parts & GN_X_T) != 0;
    double a = m->c[GN_COL_RA], b = m->c[GN_COL_RB], t = T ? m->c[GN_COL_T] : 0;
    double kd = R ? m->c[GN_COL_KD] : 0, kdt = T ? m->c[GN_COL_KDT] : 0;
    x->two = T || (parts & GN_X_RB);
    x->alpha = r->active[GN_FP_ALPHA_T] && t > 0 ? m->nl.alpha_t : m->nl.alpha_rx;
    x->spec = R ? fmin(1.0, a + b) : 0.0;
    x->f0 = a + b > 0 ? fmin(fmax(a / (a + b), 1e-6), 0.9) : 0.04;
    double s = sqrt(x->f0);
    x->ior = (1 + s) / (1 - s);
    double keep = 1 - x->spec * x->f0; /* (1 − s·F) at normal incidence */
    x->trans = fmin(0.999, t / keep);
    double diffuse = (kd + kdt) / (keep * (1 - x->trans));
    x->base = fmin(1.0, diffuse);
    x->dtrans = kd + kdt > 0 ? kdt / (kd + kdt) : 0;
}


/* The quad's vertex data, little-endian: 4 positions (xy unit square at z = 0, facing
 * +z), 4 normals, 4 texture coordinates, then 6 uint16 indices (two counter-clockwise
 * triangles seen from +z). */
#define QUAD_BYTES 140
static void quad_bytes(unsigned char b[QUAD_BYTES])
{
    static const float v[32] = {-0.5f, -0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0.5f, 0, -0.5f, 0.5f, 0,
                                0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1,
                                0, 1, 1, 1, 1, 0, 0, 0};
    static const unsigned short idx[6] = {0, 1, 2, 0, 2, 3};
    for (int k = 0; k < 32; k++) {
        uint32_t u;
        memcpy(&u, &v[k], 4);
        for (int j = 0; j < 4; j++)
            b[4 * k + j] = (unsigned char)(u >> (8 * j));
    }
    for (int k = 0; k < 6; k++) {
        b[128 + 2 * k] = (unsigned char)(idx[k] & 0xff);
        b[128 + 2 * k + 1] = (unsigned char)(idx[k] >> 8);
    }
}

/* RFC 4648 base64 of n bytes into out (4·⌈n/3⌉ + 1 bytes). */
static void base64(const unsigned char *in, size_t n, char *out)
{
    static const char a[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t k = 0; k < n; k += 3) {
        uint32_t w = (uint32_t)in[k] << 16;
        if (k + 1 < n)
            w |= (uint32_t)in[k + 1] << 8;
        if (k + 2 < n)
            w |= in[k + 2];
        out[o++] = a[(w >> 18) & 63];
        out[o++] = a[(w >> 12) & 63];
        out[o++] = k + 1 < n ? a[(w >> 6) & 63] : '=';
        out[o++] = k + 2 < n ? a[w & 63] : '=';
    }
    out[o] = 0;
}

/* s (len bytes) as a JSON string body: quotes, backslashes and controls escaped. */
static void json_str(FILE *f, const char *s, size_t len)
{
    for (size_t k = 0; k < len; k++) {
        unsigned char c = (unsigned char)s[k];
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c < 0x20)
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
}

int gn_export_gltf(const gn_fit_result *r, const char *dir, const char *base, unsigned parts,
                   gn_export_files *files, gn_text *nt, gn_err *e)
{
    gl x;
    gl_of(r, parts, &x);
    const gn_walter *m = &r->model;
    if (!(parts & GN_X_T))
        gn_text_add(nt, "- transmission: not wanted, omitted (no transmission extensions)\n");
    if (!(parts & GN_X_R))
        gn_text_add(nt, "- reflection: not wanted, omitted (specularFactor 0, diffuse part all "
                    "transmitted)\n");
    if ((parts & GN_X_R) == GN_X_RB && !(parts & GN_X_T))
        gn_text_add(nt, "- r_back only: glTF has no back-only material, doubleSided reflects on "
                    "both sides\n");
    if ((parts & GN_X_T) && (parts & GN_X_T) != GN_X_T)
        gn_text_add(nt, "- glTF's transmission goes both ways: %s comes with %s\n",
                    parts & GN_X_TF ? "t_front" : "t_back", parts & GN_X_TF ? "t_back" : "t_front");
    if ((parts & GN_X_T) && m->nl.tlobe != GN_TLOBE_THIN && m->c[GN_COL_T] > 0)
        gn_text_add(nt, "- refraction through eta %.6g: glTF's thin-walled lobe goes straight "
                    "through (no offset); fit --variant thin for a lossless export\n",
                    m->nl.eta);
    if ((parts & GN_X_R) && (parts & GN_X_T) && r->active[GN_FP_ALPHA_T] &&
        fabs(m->nl.alpha_rx - m->nl.alpha_t) > 1e-6 * m->nl.alpha_t)
        gn_text_add(nt, "- one roughness for both lobes: alpha_r %.6g replaced by %.6g\n",
                    m->nl.alpha_rx, x.alpha);
    gn_text_add(nt, "- transmission and diffuse carry the spec's (1 - specular F) factor: exact at "
                "normal incidence only\n");
    if ((parts & GN_X_R) && m->c[GN_COL_RA] + m->c[GN_COL_RB] > 1)
        gn_text_add(nt, "- ksr > 1: specularFactor clamped to 1\n");
    if (x.base >= 1.0)
        gn_text_add(nt, "- diffuse parts too large for baseColor <= 1: clamped\n");
    gn_text_add(nt, "- the asset is a 1 x 1 quad carrying the material: place it, or copy the "
                "material into your scene\n");
    char path[4096];
    int rc = gn_export_name(dir, base, ".gltf", path, sizeof path, files, e);
    if (rc)
        return rc;
    FILE *f = fopen(path, "w");
    if (!f)
        return gn_err_set(e, GN_EIO, "%s: cannot create", path);
    unsigned char qb[QUAD_BYTES];
    char b64[4 * ((QUAD_BYTES + 2) / 3) + 1];
    quad_bytes(qb);
    base64(qb, QUAD_BYTES, b64);
    int trans = x.trans > 0, dtrans = x.dtrans > 0;
    const char *ext[5];
    int next = 0;
    if (trans)
        ext[next++] = "KHR_materials_transmission";
    ext[next++] = "KHR_materials_ior";
    ext[next++] = "KHR_materials_specular";
    if (trans)
        ext[next++] = "KHR_materials_volume";
    if (dtrans)
        ext[next++] = "KHR_materials_diffuse_transmission";
    fprintf(f, "{\n \"asset\": {\"version\": \"2.0\", \"generator\": \"gonio export (Walter fit, "
               "variant %s)\"},\n",
            gn_fit_variant_name(r->variant));
    fputs(" \"extensionsUsed\": [", f);
    for (int k = 0; k < next; k++)
        fprintf(f, "%s\"%s\"", k ? ", " : "", ext[k]);
    fputs("],\n \"scene\": 0,\n \"scenes\": [{\"nodes\": [0]}],\n", f);
    fputs(" \"nodes\": [{\"mesh\": 0, \"name\": \"", f);
    json_str(f, base, strlen(base));
    fputs("\"}],\n", f);
    fputs(" \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0, \"NORMAL\": 1, "
          "\"TEXCOORD_0\": 2}, \"indices\": 3, \"material\": 0, \"mode\": 4}]}],\n",
          f);
    fputs(" \"accessors\": [\n"
          "  {\"bufferView\": 0, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\", "
          "\"min\": [-0.5, -0.5, 0], \"max\": [0.5, 0.5, 0]},\n"
          "  {\"bufferView\": 1, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC3\"},\n"
          "  {\"bufferView\": 2, \"componentType\": 5126, \"count\": 4, \"type\": \"VEC2\"},\n"
          "  {\"bufferView\": 3, \"componentType\": 5123, \"count\": 6, \"type\": \"SCALAR\"}\n"
          " ],\n"
          " \"bufferViews\": [\n"
          "  {\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 48, \"target\": 34962},\n"
          "  {\"buffer\": 0, \"byteOffset\": 48, \"byteLength\": 48, \"target\": 34962},\n"
          "  {\"buffer\": 0, \"byteOffset\": 96, \"byteLength\": 32, \"target\": 34962},\n"
          "  {\"buffer\": 0, \"byteOffset\": 128, \"byteLength\": 12, \"target\": 34963}\n"
          " ],\n",
          f);
    fprintf(f, " \"buffers\": [{\"byteLength\": %d, \"uri\": "
               "\"data:application/octet-stream;base64,%s\"}],\n",
            QUAD_BYTES, b64);
    fputs(" \"materials\": [{\n  \"name\": \"", f);
    json_str(f, base, strlen(base));
    fprintf(f, "\",\n  \"doubleSided\": %s,\n"
               "  \"pbrMetallicRoughness\": {\"baseColorFactor\": [%.9g, %.9g, %.9g, 1], "
               "\"metallicFactor\": 0, \"roughnessFactor\": %.9g},\n"
               "  \"extensions\": {\n",
            x.two ? "true" : "false", x.base, x.base, x.base, sqrt(x.alpha));
    if (trans)
        fprintf(f, "   \"KHR_materials_transmission\": {\"transmissionFactor\": %.9g},\n", x.trans);
    fprintf(f, "   \"KHR_materials_ior\": {\"ior\": %.9g},\n"
               "   \"KHR_materials_specular\": {\"specularFactor\": %.9g}",
            x.ior, x.spec);
    if (trans)
        fputs(",\n   \"KHR_materials_volume\": {\"thicknessFactor\": 0}", f);
    if (dtrans)
        fprintf(f, ",\n   \"KHR_materials_diffuse_transmission\": {\"diffuseTransmissionFactor\": "
                   "%.9g}",
                x.dtrans);
    fputs("\n  },\n  \"extras\": {\"not_representable\": [", f);
    int first = 1;
    for (const char *p = nt->s; p && *p;) {
        const char *q = strchr(p, '\n');
        size_t len = q ? (size_t)(q - p) : strlen(p);
        if (len > 2) {
            fputs(first ? "\"" : ", \"", f);
            json_str(f, p + 2, len - 2);
            fputc('"', f);
            first = 0;
        }
        p = q ? q + 1 : p + len;
    }
    fputs("]}\n }]\n}\n", f);
    if (fclose(f) != 0)
        return gn_err_set(e, GN_EIO, "%s: write failed", path);
    return 0;
}

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

double gn_export_gltf_eval(const gn_fit_result *r, unsigned parts, const double i[3],
                           const double o[3])
{
    gl x;
    gl_of(r, parts, &x);
    if (i[2] == 0 || o[2] == 0 || (!x.two && o[2] < 0))
        return 0.0;
    /* double-sided: evaluate with the normal facing the viewer */
    double V[3] = {o[0], o[1], fabs(o[2])}, L[3] = {i[0], i[1], o[2] > 0 ? i[2] : -i[2]};
    int reflect = L[2] > 0;
    double Lm[3] = {L[0], L[1], fabs(L[2])}; /* mirrored light for the transmission lobe */
    double H[3] = {V[0] + Lm[0], V[1] + Lm[1], V[2] + Lm[2]}, n = sqrt(dot3(H, H));
    for (int k = 0; k < 3; k++)
        H[k] /= n;
    double vh = fabs(dot3(V, H));
    double F = x.spec * gn_x_schlick(x.f0, vh);
    double lobe = gn_x_ggx_d(H, x.alpha) * gn_x_g1(V, x.alpha) * gn_x_g1(Lm, x.alpha) /
                  (4 * fabs(V[2]) * fabs(Lm[2]));
    double diff = x.base / M_PI;
    if (reflect)
        return (1 - F) * (1 - x.trans) * (1 - x.dtrans) * diff + F * lobe;
    return (1 - F) * (x.trans * lobe + (1 - x.trans) * x.dtrans * diff);
}
