/* bxml_write.c — write a gn_bxml as LBNL WindowElement XML (bsdf.h gn_bxml_write) with
 * libxml2's xmlTextWriter: the tensor-tree skeleton of notes/formats.md §3
 * (IncidentDataStructure TensorTree3|4, per block AngleBasis LBNL/Shirley-Chiu, the tree text
 * of gn_ttree_text) or the Klems layout (IncidentDataStructure Columns, the bases used
 * written out as AngleBasisBlocks in DataDefinition, Column/RowAngleBasis per block, one
 * text row per outgoing patch), Thickness in "Millimeter", so that Klems output validates
 * against the LBNL BSDF XSD 1.7.7. One WavelengthData (Visible, CIE-Y) per component
 * present, named with RADIANCE's reversed front/back (gn_part_xml_name). */
#include "bsdf.h"

#include <errno.h>
#include <libxml/xmlwriter.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define X(s) ((const xmlChar *)(s))

static const char *const device_types[] = {
    "Venetian blind horizontal",
    "Venetian blind vertical",
    "Woven shade",
    "Diffusing glass",
    "Specular glass",
    "Fritted Glass",
    "Cellular Shade",
    "Pleated Shade",
    "Solid Layer",
    "Other",
};

static const char *device_type(const gn_bxml *x)
{
    for (size_t k = 0; k < sizeof device_types / sizeof device_types[0]; k++)
        if (strcmp(x->device_type, device_types[k]) == 0)
            return device_types[k];
    return "Other";
}

static int elem(xmlTextWriterPtr w, const char *name, const char *text)
{
    return xmlTextWriterWriteElement(w, X(name), X(text)) < 0;
}

static int elem_fmt(xmlTextWriterPtr w, const char *name, double v)
{
    char b[40];
    snprintf(b, sizeof b, "%.10g", v);
    return elem(w, name, b);
}

/* One AngleBasis element: name, then per band Theta (centre), ThetaBounds, nPhis. */
static int write_basis(xmlTextWriterPtr w, const gn_klems_basis *b)
{
    int bad =
        xmlTextWriterStartElement(w, X("AngleBasis")) < 0 || elem(w, "AngleBasisName", b->name);
    for (int j = 0; !bad && j < b->nbands; j++) {
        double th = (j == 0 && b->nphi[0] == 1 && b->theta_lo[0] <= 0)
                        ? 0.0
                        : 0.5 * (b->theta_lo[j] + b->theta_hi[j]);
        char np[16];
        snprintf(np, sizeof np, "%d", b->nphi[j]);
        bad = xmlTextWriterStartElement(w, X("AngleBasisBlock")) < 0 || elem_fmt(w, "Theta", th) ||
              xmlTextWriterStartElement(w, X("ThetaBounds")) < 0 ||
              elem_fmt(w, "LowerTheta", b->theta_lo[j]) ||
              elem_fmt(w, "UpperTheta", b->theta_hi[j]) || xmlTextWriterEndElement(w) < 0 ||
              elem(w, "nPhis", np) || xmlTextWriterEndElement(w) < 0;
    }
    return bad || xmlTextWriterEndElement(w) < 0;
}

/* The Klems matrix text: a newline, then one line per outgoing patch (tab-separated). */
static char *matrix_text(const gn_klems *k)
{
    size_t nin = (size_t)k->in.n, nout = (size_t)k->out.n;
    size_t cap = nin * nout * 16 + nout * 4 + 16, len = 0;
    char *s = malloc(cap);
    if (!s)
        return NULL;
    s[len++] = '\n';
    for (size_t o = 0; o < nout; o++) {
        for (size_t i = 0; i < nin; i++) {
            double v = k->m[o * nin + i];
            int n = snprintf(s + len, cap - len, "%s%.6g", i ? "\t" : "", v > 0 ? v : 0.0);
            len += (size_t)n;
        }
        s[len++] = '\n';
    }
    s[len] = 0;
    return s;
}

static int write_part(xmlTextWriterPtr w, const gn_bxml *x, int p)
{
    int bad = xmlTextWriterStartElement(w, X("WavelengthData")) < 0 ||
              elem(w, "LayerNumber", "System") ||
              xmlTextWriterStartElement(w, X("Wavelength")) < 0 ||
              xmlTextWriterWriteAttribute(w, X("unit"), X("Integral")) < 0 ||
              xmlTextWriterWriteString(w, X("Visible")) < 0 || xmlTextWriterEndElement(w) < 0 ||
              elem(w, "SourceSpectrum", "CIE Illuminant D65 1nm.ssp") ||
              elem(w, "DetectorSpectrum", "ASTM E308 1931 Y.dsp") ||
              xmlTextWriterStartElement(w, X("WavelengthDataBlock")) < 0 ||
              elem(w, "WavelengthDataDirection", gn_part_xml_name((gn_part)p));
    if (bad)
        return GN_EIO;
    char *text;
    if (x->kind == GN_BXML_KLEMS) {
        bad = elem(w, "ColumnAngleBasis", x->kl[p].in.name) ||
              elem(w, "RowAngleBasis", x->kl[p].out.name);
        text = matrix_text(&x->kl[p]);
    } else {
        bad = elem(w, "AngleBasis", "LBNL/Shirley-Chiu");
        text = gn_ttree_text(&x->tt[p], NULL);
    }
    if (!text)
        return GN_ENOMEM;
    bad = bad || elem(w, "ScatteringDataType", "BTDF") ||
          xmlTextWriterStartElement(w, X("ScatteringData")) < 0 ||
          xmlTextWriterWriteString(w, X(text)) < 0 || xmlTextWriterEndElement(w) < 0 ||
          xmlTextWriterEndElement(w) < 0 || xmlTextWriterEndElement(w) < 0;
    free(text);
    return bad ? GN_EIO : 0;
}

/* Distinct bases of the Klems parts present (by name). */
static int klems_bases(const gn_bxml *x, const gn_klems_basis **out)
{
    int n = 0;
    for (int p = 0; p < 4; p++) {
        if (!x->has[p])
            continue;
        const gn_klems_basis *c[2] = {&x->kl[p].in, &x->kl[p].out};
        for (int k = 0; k < 2; k++) {
            int seen = 0;
            for (int j = 0; j < n; j++)
                seen |= strcmp(out[j]->name, c[k]->name) == 0;
            if (!seen)
                out[n++] = c[k];
        }
    }
    return n;
}

static int write_doc(xmlTextWriterPtr w, const gn_bxml *x)
{
    char th[40];
    snprintf(th, sizeof th, "%.10g", x->thickness_mm);
    int bad = xmlTextWriterStartDocument(w, "1.0", "UTF-8", NULL) < 0 ||
              xmlTextWriterStartElement(w, X("WindowElement")) < 0 ||
              xmlTextWriterWriteAttribute(w, X("xmlns"), X("http://windows.lbl.gov")) < 0 ||
              xmlTextWriterWriteAttribute(w, X("xmlns:xsi"),
                                          X("http://www.w3.org/2001/XMLSchema-instance")) < 0 ||
              xmlTextWriterWriteAttribute(w, X("xsi:schemaLocation"),
                                          X("http://windows.lbl.gov BSDF-v1.7.7.xsd")) < 0 ||
              elem(w, "WindowElementType", "System") || elem(w, "FileType", "BSDF") ||
              xmlTextWriterStartElement(w, X("Optical")) < 0 ||
              xmlTextWriterStartElement(w, X("Layer")) < 0 ||
              xmlTextWriterStartElement(w, X("Material")) < 0 ||
              elem(w, "Name", x->name[0] ? x->name : "gonio BSDF") ||
              (x->manufacturer[0] && elem(w, "Manufacturer", x->manufacturer));
    if (!bad && x->thickness_mm > 0)
        bad = xmlTextWriterStartElement(w, X("Thickness")) < 0 ||
              xmlTextWriterWriteAttribute(w, X("unit"), X("Millimeter")) < 0 ||
              xmlTextWriterWriteString(w, X(th)) < 0 || xmlTextWriterEndElement(w) < 0;
    bad = bad || elem(w, "DeviceType", device_type(x)) || xmlTextWriterEndElement(w) < 0 ||
          xmlTextWriterStartElement(w, X("DataDefinition")) < 0 ||
          elem(w, "IncidentDataStructure",
               x->kind == GN_BXML_KLEMS ? "Columns"
                                        : (x->kind == GN_BXML_TT4 ? "TensorTree4" : "TensorTree3"));
    if (bad)
        return GN_EIO;
    if (x->kind == GN_BXML_KLEMS) {
        const gn_klems_basis *bs[8];
        int nb = klems_bases(x, bs);
        for (int k = 0; k < nb; k++)
            if (write_basis(w, bs[k]))
                return GN_EIO;
    }
    if (xmlTextWriterEndElement(w) < 0)
        return GN_EIO;
    for (int p = 0; p < 4; p++)
        if (x->has[p]) {
            int rc = write_part(w, x, p);
            if (rc)
                return rc;
        }
    return xmlTextWriterEndDocument(w) < 0 ? GN_EIO : 0;
}

int gn_bxml_write(const gn_bxml *x, const char *path, long long *bytes, gn_err *e)
{
    if (bytes)
        *bytes = 0;
    if (x->kind != GN_BXML_KLEMS && x->kind != GN_BXML_TT3 && x->kind != GN_BXML_TT4)
        return gn_err_set(e, GN_EINVAL, "%s: bxml kind %d unknown", path, (int)x->kind);
    for (int p = 0; p < 4; p++) {
        if (!x->has[p])
            continue;
        if (x->kind == GN_BXML_KLEMS ? (!x->kl[p].m || x->kl[p].in.n <= 0 || x->kl[p].out.n <= 0)
                                     : (x->tt[p].nnodes == 0 || x->tt[p].rank != (int)x->kind))
            return gn_err_set(e, GN_EINVAL, "%s: component %s is empty or of the wrong rank", path,
                              gn_part_name((gn_part)p));
    }
    xmlBufferPtr buf = xmlBufferCreate();
    xmlTextWriterPtr w = buf ? xmlNewTextWriterMemory(buf, 0) : NULL;
    if (!w) {
        if (buf)
            xmlBufferFree(buf);
        return gn_err_set(e, GN_ENOMEM, "%s: out of memory (XML writer)", path);
    }
    xmlTextWriterSetIndent(w, 1);
    xmlTextWriterSetIndentString(w, X(" "));
    int rc = write_doc(w, x);
    xmlFreeTextWriter(w); /* flushes into buf */
    if (rc) {
        xmlBufferFree(buf);
        return gn_err_set(e, rc, "%s: %s while writing the XML", path,
                          rc == GN_ENOMEM ? "out of memory"
                                          : "libxml2 failed (bad UTF-8 in a name?)");
    }
    FILE *f = fopen(path, "w");
    if (!f) {
        xmlBufferFree(buf);
        return gn_err_set(e, GN_EIO, "%s: cannot create: %s", path, strerror(errno));
    }
    size_t n = (size_t)xmlBufferLength(buf);
    errno = 0;
    int er = fwrite(xmlBufferContent(buf), 1, n, f) == n ? 0 : (errno ? errno : EIO);
    errno = 0;
    if (fclose(f) != 0 && !er)
        er = errno ? errno : EIO;
    xmlBufferFree(buf);
    if (er)
        return gn_err_set(e, GN_EIO, "%s: write failed: %s", path, strerror(er));
    if (bytes)
        *bytes = (long long)n;
    return 0;
}
