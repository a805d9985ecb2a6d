/* lib/tf_xml.c - Voreen .tfi, Inviwo .itf and Slicer presets.xml transfer
 * functions (XML), through expat. */
#include "tf_file_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(VRC_HAVE_EXPAT)
#include <expat.h>

typedef struct xml_state {
    vrc__tfpts *p;
    XML_Parser parser;
    uint32_t format;        /* 0 until the root element decides */
    int seen_root;
    vrc_result rc;
    /* Voreen: the key being read */
    int in_key, has_intensity, split, has_cl, has_cr, n_keys;
    double intensity, cl[4], cr[4];
    /* Inviwo: the point being read */
    int in_point, has_pos, has_rgba, n_points, inviwo_type;
    double pos, rgba[4];
    int has_mask_min, has_mask_max;
    double mask_min, mask_max;
    /* Voreen: the domain, the voxel values of intensities 0 and 1 */
    int has_domain;
    double domain[2];
    /* Slicer presets.xml: the preset wanted (NULL: the first), whether it
     * was read, and the names seen */
    const char *want;
    int found;
    vrc__names names;
} xml_state;

static int line(const xml_state *s)
{
    return (int)XML_GetCurrentLineNumber(s->parser);
}

static void fail(xml_state *s, vrc_result rc, const char *what, const char *element)
{
    if (s->rc != VRC_OK) return;
    s->rc = vrc__error(rc, "%s: XML line %d: <%s>: %s", s->p->name, line(s), element, what);
    XML_StopParser(s->parser, XML_FALSE);
}

static const char *attr(const XML_Char **attrs, const char *name)
{
    int i;
    for (i = 0; attrs[i]; i += 2)
        if (strcmp(attrs[i], name) == 0) return attrs[i + 1];
    return NULL;
}

/* A numeric attribute; 0 (and an error) if it is missing or malformed. */
static int num_attr(xml_state *s, const XML_Char **attrs, const char *name, const char *element,
                    double *out)
{
    const char *v = attr(attrs, name);
    char *end, what[80];
    if (!v) {
        snprintf(what, sizeof what, "missing attribute '%s'", name);
        fail(s, VRC_EFORMAT, what, element);
        return 0;
    }
    *out = strtod(v, &end);
    while (*end == ' ' || *end == '\t') end++;
    if (end == v || *end || !isfinite(*out)) {
        snprintf(what, sizeof what, "attribute '%s' = \"%.20s\" is not a number", name, v);
        fail(s, VRC_EFORMAT, what, element);
        return 0;
    }
    return 1;
}

static void color_attrs(xml_state *s, const XML_Char **attrs, const char *el, double c[4])
{
    static const char *const names[4] = { "r", "g", "b", "a" };
    int k;
    for (k = 0; k < 4; k++) {
        if (!num_attr(s, attrs, names[k], el, &c[k])) return;
        if (c[k] < 0 || c[k] > 255) {
            fail(s, VRC_EFORMAT, "colour components must be in 0..255", el);
            return;
        }
        c[k] /= 255.0;
    }
}

static void voreen_start(xml_state *s, const char *el, const XML_Char **attrs)
{
    if (strcmp(el, "key") == 0) {
        if (s->in_key) {
            fail(s, VRC_EFORMAT, "nested key", el);
            return;
        }
        s->in_key = 1;
        s->has_intensity = s->split = s->has_cl = s->has_cr = 0;
    } else if (s->in_key && strcmp(el, "intensity") == 0) {
        s->has_intensity = num_attr(s, attrs, "value", el, &s->intensity);
    } else if (s->in_key && strcmp(el, "split") == 0) {
        const char *v = attr(attrs, "value");
        if (v && strcmp(v, "true") == 0) s->split = 1;
        else if (v && strcmp(v, "false") == 0) s->split = 0;
        else fail(s, VRC_EFORMAT, "value must be true or false", el);
    } else if (s->in_key && strcmp(el, "colorL") == 0) {
        color_attrs(s, attrs, el, s->cl);
        s->has_cl = 1;
    } else if (s->in_key && strcmp(el, "colorR") == 0) {
        color_attrs(s, attrs, el, s->cr);
        s->has_cr = 1;
    } else if (!s->in_key && strcmp(el, "domain") == 0) {
        if (num_attr(s, attrs, "x", el, &s->domain[0]) && num_attr(s, attrs, "y", el, &s->domain[1]))
            s->has_domain = 1;
    } else if (!s->in_key && strcmp(el, "threshold") == 0) {
        if (num_attr(s, attrs, "x", el, &s->p->mask[0]) && num_attr(s, attrs, "y", el, &s->p->mask[1]))
            s->p->has_mask = 1;
    } else if (!s->in_key && (strcmp(el, "lower") == 0 || strcmp(el, "upper") == 0)) {
        double v;
        if (!num_attr(s, attrs, "value", el, &v)) return;
        if (!s->p->has_mask) {
            s->p->mask[0] = -1e300;
            s->p->mask[1] = 1e300;
            s->p->has_mask = 1;
        }
        s->p->mask[el[0] == 'l' ? 0 : 1] = v;
    }
}

static void voreen_end(xml_state *s, const char *el)
{
    char where[64];
    vrc_result rc;
    if (strcmp(el, "key") != 0 || !s->in_key) return;
    s->in_key = 0;
    if (!s->has_intensity || !s->has_cl) {
        fail(s, VRC_EFORMAT, "a key needs intensity and colorL", el);
        return;
    }
    if (s->split && !s->has_cr) {
        fail(s, VRC_EFORMAT, "a split key needs colorR", el);
        return;
    }
    snprintf(where, sizeof where, "XML line %d, key %d", line(s), s->n_keys + 1);
    rc = vrc__tfpts_color(s->p, s->intensity, s->cl[0], s->cl[1], s->cl[2], where);
    if (rc == VRC_OK) rc = vrc__tfpts_alpha(s->p, s->intensity, s->cl[3], where);
    if (rc == VRC_OK && s->split) {
        rc = vrc__tfpts_color(s->p, s->intensity, s->cr[0], s->cr[1], s->cr[2], where);
        if (rc == VRC_OK) rc = vrc__tfpts_alpha(s->p, s->intensity, s->cr[3], where);
    }
    s->n_keys++;
    if (rc != VRC_OK) {
        s->rc = rc;
        XML_StopParser(s->parser, XML_FALSE);
    }
}

static void inviwo_start(xml_state *s, const char *el, const XML_Char **attrs)
{
    double v;
    if (strcmp(el, "Point") == 0) {
        if (s->in_point) {
            fail(s, VRC_EFORMAT, "nested Point", el);
            return;
        }
        s->in_point = 1;
        s->has_pos = s->has_rgba = 0;
    } else if (s->in_point && strcmp(el, "pos") == 0) {
        s->has_pos = num_attr(s, attrs, "content", el, &s->pos);
    } else if (s->in_point && strcmp(el, "rgba") == 0) {
        s->has_rgba = num_attr(s, attrs, "x", el, &s->rgba[0]) && num_attr(s, attrs, "y", el, &s->rgba[1]) &&
                      num_attr(s, attrs, "z", el, &s->rgba[2]) && num_attr(s, attrs, "w", el, &s->rgba[3]);
    } else if (!s->in_point && strcmp(el, "maskMin") == 0) {
        s->has_mask_min = num_attr(s, attrs, "content", el, &s->mask_min);
    } else if (!s->in_point && strcmp(el, "maskMax") == 0) {
        s->has_mask_max = num_attr(s, attrs, "content", el, &s->mask_max);
    } else if (!s->in_point && strcmp(el, "type") == 0) {
        if (!num_attr(s, attrs, "content", el, &v)) return;
        if (v != 0 && v != 1) {
            fail(s, VRC_EFORMAT, "content must be 0 (relative) or 1 (absolute)", el);
            return;
        }
        s->inviwo_type = v == 1;
    }
}

static void inviwo_end(xml_state *s, const char *el)
{
    char where[64];
    vrc_result rc;
    if (strcmp(el, "Point") != 0 || !s->in_point) return;
    s->in_point = 0;
    if (!s->has_pos || !s->has_rgba) {
        fail(s, VRC_EFORMAT, "a Point needs pos and rgba", el);
        return;
    }
    snprintf(where, sizeof where, "XML line %d, Point %d", line(s), s->n_points + 1);
    rc = vrc__tfpts_color(s->p, s->pos, s->rgba[0], s->rgba[1], s->rgba[2], where);
    if (rc == VRC_OK) rc = vrc__tfpts_alpha(s->p, s->pos, s->rgba[3], where);
    s->n_points++;
    if (rc != VRC_OK) {
        s->rc = rc;
        XML_StopParser(s->parser, XML_FALSE);
    }
}

/* A VolumeProperty of presets.xml: the one wanted gives the points of its
 * scalarOpacity and colorTransfer attributes (Slicer .vp functions, x in
 * voxel values) and its gradientOpacity, which the TF carries; the shading
 * attributes have no place in a vrc TF. */
static void slicer_start(xml_state *s, const char *el, const XML_Char **attrs)
{
    const char *name, *fn;
    char what[96];
    vrc_result rc = VRC_OK;
    if (strcmp(el, "VolumeProperty") != 0 || s->found) return;
    name = attr(attrs, "name");
    if (s->want && (!name || strcmp(name, s->want) != 0)) {
        if (name) vrc__names_add(&s->names, name);
        return;
    }
    s->found = 1;
    if ((fn = attr(attrs, "scalarOpacity")) != NULL) {
        snprintf(what, sizeof what, "XML line %d, VolumeProperty scalarOpacity", line(s));
        rc = vrc__tf_slicer_function(s->p, fn, 0, what);
    }
    if (rc == VRC_OK && (fn = attr(attrs, "gradientOpacity")) != NULL) { /* vrc/gradient.h */
        snprintf(what, sizeof what, "XML line %d, VolumeProperty gradientOpacity", line(s));
        rc = vrc__tf_slicer_function(s->p, fn, 1, what);
    }
    if (rc == VRC_OK && (fn = attr(attrs, "colorTransfer")) != NULL) {
        snprintf(what, sizeof what, "XML line %d, VolumeProperty colorTransfer", line(s));
        rc = vrc__tf_slicer_function(s->p, fn, 2, what);
    }
    if (rc == VRC_OK && s->p->n_alpha == 0 && s->p->n_color == 0)
        rc = vrc__error(VRC_EFORMAT, "%s: XML line %d: <VolumeProperty>: no scalarOpacity or colorTransfer points",
                        s->p->name, line(s));
    if (rc != VRC_OK) {
        s->rc = rc;
        XML_StopParser(s->parser, XML_FALSE);
    }
}

/* The format by the root element; 0 (and an error) when none fits. */
static uint32_t root_format(xml_state *s, const char *el)
{
    if (strcmp(el, "VoreenData") == 0 || strcmp(el, "TransFuncIntensity") == 0) return VRC_TF_FORMAT_VOREEN;
    if (strcmp(el, "InviwoWorkspace") == 0 || strcmp(el, "InviwoTreeData") == 0) return VRC_TF_FORMAT_INVIWO;
    if (strcmp(el, "MRML") == 0) return VRC_TF_FORMAT_SLICER_PRESETS;
    fail(s, VRC_EFORMAT,
         "not a transfer function vrc knows (tried by the root element: Voreen .tfi, VoreenData or "
         "TransFuncIntensity; Inviwo .itf, InviwoWorkspace or InviwoTreeData; Slicer presets.xml, MRML)", el);
    return 0;
}

static void XMLCALL on_start(void *ud, const XML_Char *el, const XML_Char **attrs)
{
    xml_state *s = (xml_state *)ud;
    if (s->rc != VRC_OK) return;
    if (!s->seen_root) {
        s->seen_root = 1;
        if (s->format == 0 && (s->format = root_format(s, el)) == 0) return;
    }
    if (s->format == VRC_TF_FORMAT_VOREEN) voreen_start(s, el, attrs);
    else if (s->format == VRC_TF_FORMAT_SLICER_PRESETS) slicer_start(s, el, attrs);
    else inviwo_start(s, el, attrs);
}

static void XMLCALL on_end(void *ud, const XML_Char *el)
{
    xml_state *s = (xml_state *)ud;
    if (s->rc != VRC_OK) return;
    if (s->format == VRC_TF_FORMAT_VOREEN) voreen_end(s, el);
    else if (s->format == VRC_TF_FORMAT_INVIWO) inviwo_end(s, el);
}

/* Refuse DTDs: no entity expansion from an untrusted file. */
static void XMLCALL on_doctype(void *ud, const XML_Char *name, const XML_Char *sysid,
                               const XML_Char *pubid, int has_internal_subset)
{
    xml_state *s = (xml_state *)ud;
    (void)sysid;
    (void)pubid;
    (void)has_internal_subset;
    fail(s, VRC_EFORMAT, "document type declarations are not accepted", name);
}

vrc_result vrc__tf_parse_xml(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                             const char *name)
{
    xml_state s;
    XML_Parser parser;
    enum XML_Status st;
    vrc_result rc;

    memset(&s, 0, sizeof s);
    s.p = p;
    s.format = format;
    s.want = name;
    parser = XML_ParserCreate(NULL);
    if (!parser) return vrc__error(VRC_ENOMEM, "%s: out of memory", p->name);
    s.parser = parser;
    XML_SetUserData(parser, &s);
    XML_SetElementHandler(parser, on_start, on_end);
    XML_SetStartDoctypeDeclHandler(parser, on_doctype);
    st = XML_Parse(parser, text, (int)len, 1);
    if (st == XML_STATUS_ERROR && s.rc == VRC_OK)
        s.rc = vrc__error(VRC_EFORMAT, "%s: XML line %d: %s", p->name, (int)XML_GetCurrentLineNumber(parser),
                          XML_ErrorString(XML_GetErrorCode(parser)));
    XML_ParserFree(parser);
    if (s.rc != VRC_OK) return s.rc;
    if (name && s.format != VRC_TF_FORMAT_SLICER_PRESETS)
        return vrc__tf_no_names(p, name, s.format == VRC_TF_FORMAT_VOREEN ? "Voreen .tfi file" : "Inviwo .itf file");
    if (s.format == VRC_TF_FORMAT_SLICER_PRESETS) {
        if (!s.found && name) return vrc__tf_no_such_name(p, name, &s.names);
        if (!s.found) return vrc__error(VRC_EFORMAT, "%s: no VolumeProperty elements", p->name);
        vrc__tfpts_sort(p);
        if ((rc = vrc__tfpts_check_order(p)) != VRC_OK) return rc;
        vrc__tfpts_range_from_points(p, 1, 1);
        p->domain = VRC_TF_DOMAIN_VOXEL;
        return VRC_OK;
    }
    if (s.format == VRC_TF_FORMAT_VOREEN) {
        if (s.n_keys == 0) return vrc__error(VRC_EFORMAT, "%s: no TransFuncIntensity keys", p->name);
        if (p->has_mask && !(p->mask[0] <= p->mask[1]))
            return vrc__error(VRC_EFORMAT, "%s: threshold [%g, %g] is empty", p->name, p->mask[0], p->mask[1]);
    } else {
        if (s.n_points == 0) return vrc__error(VRC_EFORMAT, "%s: no Point elements", p->name);
        if (s.has_mask_min || s.has_mask_max) {
            p->has_mask = 1;
            p->mask[0] = s.has_mask_min ? s.mask_min : -1e300;
            p->mask[1] = s.has_mask_max ? s.mask_max : 1e300;
        }
    }
    vrc__tfpts_sort(p);
    if ((rc = vrc__tfpts_check_order(p)) != VRC_OK) return rc;
    if (s.format == VRC_TF_FORMAT_INVIWO && s.inviwo_type == 1) {
        /* absolute: positions are data values */
        vrc__tfpts_range_from_points(p, 1, 1);
        p->domain = VRC_TF_DOMAIN_VOXEL;
    }
    /* Voreen's keys lie in 0..1 of the domain; [0, 1], its default for
     * normalized data, stays relative to the window. */
    if (s.format == VRC_TF_FORMAT_VOREEN && s.has_domain && !(s.domain[0] == 0.0 && s.domain[1] == 1.0))
        return vrc__tfpts_place(p, s.domain[0], s.domain[1], "domain");
    return VRC_OK;
}

#else

vrc_result vrc__tf_parse_xml(vrc__tfpts *p, const char *text, size_t len, uint32_t format,
                             const char *name)
{
    (void)text;
    (void)len;
    (void)format;
    (void)name;
    return vrc__error(VRC_EUNSUPPORTED, "%s: XML transfer functions need expat, which this build lacks",
                      p->name);
}

#endif
