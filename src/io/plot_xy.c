/* x-y plots through PLplot. PLplot keeps one global stream state, so a plot is made from
   plinit to plend in one call, never interleaved; granseg draws plots from one thread only. */
#include "granseg/plot.h"

#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <plplot.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "granseg/atomic_file.h"
#include "granseg/path.h"

gs_plot_def gs_plot_def_default(void)
{
    return (gs_plot_def){.title = "",
                         .x_label = "",
                         .y_label = "",
                         .width = 800,
                         .height = 560,
                         .char_scale = 0.9,
                         .text_scale = 0.7,
                         .text_raise = 0.12};
}

/* Colour map 0: white background, black axes, then distinguishable curve colours (Okabe-Ito). */
static const int palette[][3] = {{255, 255, 255}, {0, 0, 0},       {0, 114, 178}, {213, 94, 0},
                                 {0, 158, 115},   {204, 121, 167}, {230, 159, 0}, {86, 180, 233},
                                 {117, 112, 179}, {153, 153, 153}, {240, 228, 66}};
enum { PALETTE = sizeof palette / sizeof palette[0], FIRST_CURVE = 2, MAX_COLOURS = 64 };

/* PLplot draws in the colours of colour map 0, which is set before plinit: the palette, then
   the curves' explicit colours after it. */
typedef struct colours {
    unsigned rgb[MAX_COLOURS]; /* GS_PLOT_RGB of entries PALETTE, PALETTE + 1, ... */
    int n;
} colours;

static void add_colour(colours *cm, unsigned rgb)
{
    if (!rgb)
        return;
    for (int i = 0; i < cm->n; i++)
        if (cm->rgb[i] == rgb)
            return;
    if (cm->n < MAX_COLOURS)
        cm->rgb[cm->n++] = rgb;
}

/* The colour map 0 entry of an explicit colour, or `otherwise` for 0 (or one beyond the
   table's room). */
static int colour_index(const colours *cm, unsigned rgb, int otherwise)
{
    for (int i = 0; rgb && i < cm->n; i++)
        if (cm->rgb[i] == rgb)
            return PALETTE + i;
    return otherwise;
}

static int curve_colour(const colours *cm, const gs_plot_curve *c, size_t i)
{
    return colour_index(cm, c->colour, FIRST_CURVE + (int)(i % (PALETTE - FIRST_CURVE)));
}

static void data_range(const gs_plot_curve *c, size_t nc, double *x0, double *x1, double *y0,
                       double *y1)
{
    *x0 = *y0 = INFINITY;
    *x1 = *y1 = -INFINITY;
    for (size_t k = 0; k < nc; k++)
        for (size_t i = 0; i < c[k].n; i++) {
            double x = c[k].x[i], y = c[k].y[i], e = c[k].err ? c[k].err[i] : 0;
            if (!isfinite(x) || !isfinite(y))
                continue;
            if (!isfinite(e))
                e = 0;
            *x0 = fmin(*x0, x);
            *x1 = fmax(*x1, x);
            if (c[k].lo && c[k].hi) {
                double lo = c[k].lo[i], hi = c[k].hi[i];
                *y0 = fmin(*y0, isfinite(lo) ? fmin(y, lo) : y);
                *y1 = fmax(*y1, isfinite(hi) ? fmax(y, hi) : y);
                continue;
            }
            *y0 = fmin(*y0, y - e);
            *y1 = fmax(*y1, y + e);
        }
    if (!(*x0 <= *x1)) {
        *x0 = 0;
        *x1 = 1;
    }
    if (!(*y0 <= *y1)) {
        *y0 = 0;
        *y1 = 1;
    }
    /* a margin so that points and error bars do not sit on the frame */
    double dx = *x1 - *x0, dy = *y1 - *y0;
    if (dx <= 0)
        dx = fabs(*x0) > 0 ? fabs(*x0) * 0.1 : 1;
    if (dy <= 0)
        dy = fabs(*y0) > 0 ? fabs(*y0) * 0.1 : 1;
    *x0 -= 0.04 * dx;
    *x1 += 0.04 * dx;
    *y0 -= 0.06 * dy;
    *y1 += 0.06 * dy;
}

/* The legend's box as fractions of the plot box (PLplot's text at plschr 0.9 on 800 x 560),
   with the 0.02 offset from the frame. */
static double legend_width(size_t label_chars)
{
    return 0.02 + 0.08 + 0.016 * (double)label_chars + 0.04;
}

static double legend_height(size_t entries)
{
    return 0.02 + 0.045 * (double)entries + 0.03;
}

/* Samples in the corner box [u0, u1] x [v0, v1] (fractions of the axes): the points, a few
   points along each line between them, and the error bars' ends. */
static size_t hits_in(const gs_plot_curve *c, size_t nc, const double axes[4], double u0, double u1,
                      double v0, double v1)
{
    double sx = 1 / (axes[1] - axes[0]), sy = 1 / (axes[3] - axes[2]);
    size_t hits = 0;
    for (size_t k = 0; k < nc; k++) {
        const gs_plot_curve *cv = &c[k];
        int joined = cv->line || !cv->points;
        for (size_t i = 0; i < cv->n; i++) {
            double u = (cv->x[i] - axes[0]) * sx, v = (cv->y[i] - axes[2]) * sy;
            if (!isfinite(u) || !isfinite(v))
                continue;
            double e = cv->err && isfinite(cv->err[i]) ? cv->err[i] * sy : 0;
            if (cv->lo && cv->hi && isfinite(cv->lo[i]) && isfinite(cv->hi[i])) {
                double lo = (cv->lo[i] - axes[2]) * sy, hi = (cv->hi[i] - axes[2]) * sy;
                hits += u >= u0 && u <= u1 && fmax(v, hi) >= v0 && fmin(v, lo) <= v1;
            } else
                hits += u >= u0 && u <= u1 && v + e >= v0 && v - e <= v1;
            if (!joined || i + 1 >= cv->n)
                continue;
            double un = (cv->x[i + 1] - axes[0]) * sx, vn = (cv->y[i + 1] - axes[2]) * sy;
            if (!isfinite(un) || !isfinite(vn))
                continue;
            /* a line crossing the corner between two points outside it still hides the legend */
            for (int m = 1; m < 8; m++) {
                double f = m / 8.0, uu = u + f * (un - u), vv = v + f * (vn - v);
                hits += uu >= u0 && uu <= u1 && vv >= v0 && vv <= v1;
            }
        }
    }
    return hits;
}

gs_legend_place gs_plot_legend_place(const gs_plot_def *def, const gs_plot_curve *curves,
                                     size_t n_curves, size_t entries, size_t label_chars,
                                     const double axes[4])
{
    double w = legend_width(label_chars), h = legend_height(entries);
    static const gs_legend_place left_first[] = {GS_LEGEND_TOP_LEFT, GS_LEGEND_TOP_RIGHT,
                                                 GS_LEGEND_BOTTOM_LEFT, GS_LEGEND_BOTTOM_RIGHT};
    static const gs_legend_place right_first[] = {GS_LEGEND_TOP_RIGHT, GS_LEGEND_TOP_LEFT,
                                                  GS_LEGEND_BOTTOM_RIGHT, GS_LEGEND_BOTTOM_LEFT};
    const gs_legend_place *order = def->legend_right ? right_first : left_first;
    if (w >= 1 || h >= 1)
        return GS_LEGEND_OUTSIDE;
    for (int k = 0; k < 4; k++) {
        int right = order[k] == GS_LEGEND_TOP_RIGHT || order[k] == GS_LEGEND_BOTTOM_RIGHT;
        int top = order[k] == GS_LEGEND_TOP_LEFT || order[k] == GS_LEGEND_TOP_RIGHT;
        double u0 = right ? 1 - w : 0, v0 = top ? 1 - h : 0;
        if (hits_in(curves, n_curves, axes, u0, u0 + w, v0, v0 + h) == 0)
            return order[k];
    }
    return GS_LEGEND_OUTSIDE;
}

/* plenv's frame and labelled axes in the next (sub)page, with the plot box narrowed by
   `shrink` of its width on the right (room for a legend outside it). */
static void axes_box(const gs_plot_def *def, double x0, double x1, double y0, double y1,
                     double shrink)
{
    pladv(0);
    plvsta();
    if (shrink > 0) {
        /* plgvpd answers in the page's normalised coordinates, plvpor takes the subpage's:
           the subpage's own corners (a viewport of all of it) convert between them */
        PLFLT xl, xr, yb, yt, sx0, sx1, sy0, sy1;
        plgvpd(&xl, &xr, &yb, &yt);
        plvpor(0, 1, 0, 1);
        plgvpd(&sx0, &sx1, &sy0, &sy1);
        xl = (xl - sx0) / (sx1 - sx0);
        xr = (xr - sx0) / (sx1 - sx0);
        yb = (yb - sy0) / (sy1 - sy0);
        yt = (yt - sy0) / (sy1 - sy0);
        plvpor(xl, xr - shrink * (xr - xl), yb, yt);
    }
    plwind(x0, x1, y0, y1);
    plbox(def->log_x ? "bclnst" : "bcnst", 0, 0, def->log_y ? "bclnstv" : "bcnstv", 0, 0);
}

/* On a logarithmic axis PLplot plots log10 of the values: the curves drawn are copies in those
   coordinates, the error bars' ends transformed one by one (NaN at or below 0: left out). */
static double axis_value(double v, int log_axis)
{
    return !log_axis ? v : v > 0 ? log10(v) : NAN;
}

typedef struct log_copy {
    gs_plot_curve *curves;
    const double **lo, **hi; /* each curve's error-bar ends, NULL without bars */
    double *values;
} log_copy;

/* Fills `out` (its arrays malloc'ed) or returns 0 with nothing allocated. */
static int to_log(const gs_plot_def *def, const gs_plot_curve *c, size_t nc, log_copy *out)
{
    size_t total = 0;
    for (size_t k = 0; k < nc; k++)
        total += c[k].n;
    out->curves = malloc((nc ? nc : 1) * sizeof *out->curves);
    out->lo = calloc(nc ? nc : 1, sizeof *out->lo);
    out->hi = calloc(nc ? nc : 1, sizeof *out->hi);
    out->values = malloc((4 * total + 1) * sizeof *out->values);
    if (!out->curves || !out->lo || !out->hi || !out->values) {
        free(out->curves);
        free(out->lo);
        free(out->hi);
        free(out->values);
        *out = (log_copy){0};
        return 0;
    }
    double *v = out->values;
    for (size_t k = 0; k < nc; k++) {
        gs_plot_curve *cv = &out->curves[k];
        *cv = c[k];
        int ends = c[k].lo && c[k].hi;
        double *x = v, *y = v + c[k].n, *lo = v + 2 * c[k].n, *hi = v + 3 * c[k].n;
        v += 4 * c[k].n;
        double f = def->y_scale > 0 ? def->y_scale : 1;
        for (size_t i = 0; i < c[k].n; i++) {
            double e = c[k].err && isfinite(c[k].err[i]) ? c[k].err[i] : 0;
            x[i] = axis_value(c[k].x[i], def->log_x);
            y[i] = axis_value(f * c[k].y[i], def->log_y);
            lo[i] = axis_value(f * (ends ? c[k].lo[i] : c[k].y[i] - e), def->log_y);
            hi[i] = axis_value(f * (ends ? c[k].hi[i] : c[k].y[i] + e), def->log_y);
            /* an error bar whose lower end falls at or below 0 reaches the axis's bottom */
            if (!isfinite(lo[i]) && isfinite(y[i]))
                lo[i] = -INFINITY;
        }
        cv->x = x;
        cv->y = y;
        /* the range takes the points; the bars are drawn from lo and hi */
        cv->err = cv->lo = cv->hi = NULL;
        if (c[k].err || ends) {
            out->lo[k] = lo;
            out->hi[k] = hi;
        }
    }
    return 1;
}

/* One panel to draw: the curves (log copies on logarithmic axes), and `lo` and `hi` (per
   curve, or NULL) for the error bars' ends where they are not the curves' own. */
typedef struct panel {
    const gs_plot_def *def;
    const gs_plot_curve *curves;
    size_t n_curves;
    const double *const *lo, *const *hi;
    const char *message;
} panel;

/* Curve k's error bars, in the current colour; a bar whose lower end a logarithmic axis
   cannot show ends at the axis's bottom y0. */
static void draw_bars(const panel *pn, size_t k, double y0)
{
    const gs_plot_curve *cv = &pn->curves[k];
    int copied = pn->lo && pn->lo[k];
    for (size_t m = 0; m < cv->n; m++) {
        PLFLT xm = cv->x[m], bottom, top;
        if (copied) {
            bottom = isinf(pn->lo[k][m]) ? y0 : pn->lo[k][m];
            top = pn->hi[k][m];
        } else if (cv->lo && cv->hi) {
            bottom = cv->lo[m];
            top = cv->hi[m];
        } else {
            bottom = cv->y[m] - cv->err[m];
            top = cv->y[m] + cv->err[m];
        }
        if (!(isfinite(xm) && isfinite(cv->y[m]) && isfinite(bottom) && isfinite(top)))
            continue;
        plerry(1, &xm, &bottom, &top);
    }
}

static void draw_panel(const panel *pn, const colours *cm)
{
    const gs_plot_def *def = pn->def;
    const gs_plot_curve *c = pn->curves;
    size_t nc = pn->n_curves;
    if (nc == 0 && pn->message) {
        plcol0(1);
        plschr(0, def->char_scale);
        pladv(0);
        plvpor(0.1, 0.9, 0.1, 0.9);
        plwind(0, 1, 0, 1);
        plptex(0.5, 0.5, 1, 0, 0.5, pn->message);
        return;
    }
    double x0, x1, y0, y1;
    data_range(c, nc, &x0, &x1, &y0, &y1);
    if (def->x_range[0] < def->x_range[1]) {
        x0 = def->x_range[0];
        x1 = def->x_range[1];
    }
    if (def->y_range[0] < def->y_range[1]) {
        y0 = def->y_range[0];
        y1 = def->y_range[1];
    }
    size_t entries = 0, chars = 0;
    for (size_t k = 0; k < nc && entries < 64; k++)
        if (c[k].label && c[k].label[0]) {
            entries++;
            chars = strlen(c[k].label) > chars ? strlen(c[k].label) : chars;
        }
    const double axes[4] = {x0, x1, y0, y1};
    gs_legend_place place =
        entries ? gs_plot_legend_place(def, c, nc, entries, chars, axes) : GS_LEGEND_TOP_LEFT;
    plcol0(1);
    plschr(0, def->char_scale);
    /* outside: the legend's own width (without the inside estimate's margins) and a gap,
       taken from the plot box, which keeps at least half its width (with none left PLplot
       draws no axes); a longer legend's text shrinks to the room left. legend_width's 0.016
       of the box a character is an upper bound, which the placement needs; drawn at 0.8 a
       character takes up to 0.013 (digits, the widest). */
    double outside = place == GS_LEGEND_OUTSIDE ? legend_width(chars) - 0.02 : 0;
    axes_box(def, x0, x1, y0, y1, fmin(outside, 0.5));
    double text_scale = outside > 0.5 ? 0.8 * fmin(1, (0.5 - 0.12) / (0.013 * (double)chars)) : 0.8;
    pllab(def->x_label ? def->x_label : "", def->y_label ? def->y_label : "",
          def->title ? def->title : "");
    PLINT opt[64], lcol[64], lsty[64], scol[64], snum[64];
    PLFLT lwid[64], sscale[64];
    const char *text[64], *sym[64];
    PLINT n_leg = 0;
    int any_text = 0;
    for (size_t k = 0; k < nc; k++) {
        const gs_plot_curve *cv = &c[k];
        int colour = curve_colour(cm, cv, k);
        int bars = (cv->err || (cv->lo && cv->hi) || (pn->lo && pn->lo[k])) && cv->points;
        int symbol = cv->symbol == GS_SYMBOL_CIRCLE ? 4 : 17;
        any_text |= cv->text != NULL;
        plcol0(colour);
        if (cv->width > 0)
            plwidth(cv->width);
        if (bars && cv->bars_under) {
            plcol0(colour_index(cm, cv->bar_colour, colour));
            draw_bars(pn, k, y0);
            plcol0(colour);
        }
        /* draw the finite runs only: a NaN breaks the line */
        size_t i = 0;
        while (i < cv->n) {
            while (i < cv->n && !(isfinite(cv->x[i]) && isfinite(cv->y[i])))
                i++;
            size_t j = i;
            while (j < cv->n && isfinite(cv->x[j]) && isfinite(cv->y[j]))
                j++;
            if (j > i) {
                if (cv->line || !cv->points)
                    plline((PLINT)(j - i), cv->x + i, cv->y + i);
                if (cv->points)
                    plpoin((PLINT)(j - i), cv->x + i, cv->y + i, symbol);
            }
            i = j;
        }
        if (bars && !cv->bars_under) {
            if (cv->bar_colour)
                plcol0(colour_index(cm, cv->bar_colour, colour));
            draw_bars(pn, k, y0);
        }
        if (cv->width > 0)
            plwidth(1);
        if (cv->label && cv->label[0] && n_leg < 64) {
            int li = n_leg++;
            opt[li] = (cv->line || !cv->points ? PL_LEGEND_LINE : 0) |
                      (cv->points ? PL_LEGEND_SYMBOL : 0);
            lcol[li] = scol[li] = colour;
            lsty[li] = 1;
            lwid[li] = cv->width > 0 ? cv->width : 1;
            sscale[li] = 1;
            snum[li] = 3;
            text[li] = cv->label;
            sym[li] = cv->symbol == GS_SYMBOL_CIRCLE ? "#(840)" : "#(850)";
        }
    }
    /* the points' texts over every curve */
    if (any_text) {
        plcol0(1);
        plschr(0, def->text_scale);
        for (size_t k = 0; k < nc; k++)
            for (size_t i = 0; c[k].text && i < c[k].n; i++)
                if (c[k].text[i] && isfinite(c[k].x[i]) && isfinite(c[k].y[i]))
                    plptex(c[k].x[i], c[k].y[i] + def->text_raise, 1, 0, 0.5, c[k].text[i]);
        plschr(0, def->char_scale);
    }
    if (n_leg > 0) {
        PLFLT w, h;
        PLINT tcol[64];
        for (int i = 0; i < n_leg; i++)
            tcol[i] = 1;
        plcol0(1);
        PLINT position = place == GS_LEGEND_OUTSIDE
                             ? PL_POSITION_OUTSIDE | PL_POSITION_RIGHT
                             : PL_POSITION_INSIDE |
                                   (place == GS_LEGEND_TOP_LEFT || place == GS_LEGEND_TOP_RIGHT
                                        ? PL_POSITION_TOP
                                        : PL_POSITION_BOTTOM) |
                                   (place == GS_LEGEND_TOP_RIGHT || place == GS_LEGEND_BOTTOM_RIGHT
                                        ? PL_POSITION_RIGHT
                                        : PL_POSITION_LEFT);
        pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, position, 0.02,
                 place == GS_LEGEND_OUTSIDE ? 0 : 0.02, 0.08, 0, 1, 1, 0, 0, n_leg, opt, 1.0,
                 text_scale, 1.6, 0.0, tcol, text, NULL, NULL, NULL, NULL, lcol, lsty, lwid, scol,
                 sscale, snum, sym);
    }
}

/* What one file shows: its panels, `columns` per row on subpages (or a single plot). */
typedef struct page {
    const panel *panels;
    size_t n;
    int columns, rows;
    int paged; /* 0: one plot on the whole page */
} page;

static void draw(const page *pg)
{
    colours cm = {0};
    for (size_t p = 0; p < pg->n; p++)
        for (size_t k = 0; k < pg->panels[p].n_curves; k++) {
            add_colour(&cm, pg->panels[p].curves[k].colour);
            add_colour(&cm, pg->panels[p].curves[k].bar_colour);
        }
    /* PLplot's colour map 0 holds 16 entries unless told otherwise */
    if (PALETTE + cm.n > 16)
        plscmap0n(PALETTE + cm.n);
    for (int i = 0; i < PALETTE; i++)
        plscol0(i, palette[i][0], palette[i][1], palette[i][2]);
    for (int i = 0; i < cm.n; i++)
        plscol0(PALETTE + i, (int)(cm.rgb[i] >> 16 & 0xff), (int)(cm.rgb[i] >> 8 & 0xff),
                (int)(cm.rgb[i] & 0xff));
    if (pg->paged)
        plssub(pg->columns, pg->rows);
    plinit();
    for (size_t p = 0; p < pg->n; p++)
        draw_panel(&pg->panels[p], &cm);
    plend();
}

static uint32_t big_endian_u32(const unsigned char *p)
{
    return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3];
}

/* A whole PNG: the signature, then chunks whose lengths and CRCs hold, up to an IEND chunk that
   ends the file. */
static int png_whole(const unsigned char *b, size_t n)
{
    static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (n < sizeof signature || memcmp(b, signature, sizeof signature) != 0)
        return 0;
    for (size_t at = sizeof signature; n - at >= 12;) {
        uint32_t len = big_endian_u32(b + at);
        if (len > n - at - 12)
            return 0;
        uLong crc = crc32(crc32(0L, Z_NULL, 0), b + at + 4, (uInt)len + 4);
        if (crc != big_endian_u32(b + at + 8 + len))
            return 0;
        int last = memcmp(b + at + 4, "IEND", 4) == 0;
        at += 12 + (size_t)len;
        if (last)
            return at == n;
    }
    return 0;
}

/* A whole PDF: the header, and a trailer's startxref and %%EOF at the end. */
static int pdf_whole(const unsigned char *b, size_t n)
{
    while (n > 0 && (b[n - 1] == '\n' || b[n - 1] == '\r' || b[n - 1] == ' '))
        n--;
    if (n < 16 || memcmp(b, "%PDF-", 5) != 0 || memcmp(b + n - 5, "%%EOF", 5) != 0)
        return 0;
    size_t tail = n < 1024 ? n : 1024;
    return memmem(b + n - tail, tail, "startxref", 9) != NULL;
}

/* An SVG that cairo finished: its root element and the closing tag at the end. */
static int svg_whole(const unsigned char *b, size_t n)
{
    while (n > 0 && (b[n - 1] == '\n' || b[n - 1] == '\r' || b[n - 1] == ' '))
        n--;
    return n >= 16 && memmem(b, n < 512 ? n : 512, "<svg", 4) != NULL &&
           memcmp(b + n - 6, "</svg>", 6) == 0;
}

/* cairo writes the time of writing into every PDF's information dictionary (cairo 1.16 takes
   no SOURCE_DATE_EPOCH, and PLplot's pdfcairo driver no metadata): the entry becomes blanks of
   its length, so that the offsets in the cross-reference table hold and equal plots are equal
   bytes. Returns the offset of the blanked bytes and their count in `*len`, or -1. */
static long blank_creation_date(unsigned char *b, size_t n, size_t *len)
{
    static const char key[] = "/CreationDate (";
    const unsigned char *found = NULL;
    for (const unsigned char *p = b; (p = memmem(p, n - (size_t)(p - b), key, sizeof key - 1)); p++)
        found = p;
    if (!found)
        return -1;
    const unsigned char *close = memchr(found, ')', n - (size_t)(found - b));
    if (!close)
        return -1;
    *len = (size_t)(close - found) + 1;
    memset((unsigned char *)found, ' ', *len);
    return (long)(found - b);
}

/* Why a file came out cut short: the system's answer to writing more of it ("No space left on
   device" on a full disk, "File too large" at the file-size limit, which is not probed past),
   or NULL when more could be written. */
static const char *short_write_reason(int fd, off_t size)
{
    struct rlimit lim;
    if (getrlimit(RLIMIT_FSIZE, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY &&
        (rlim_t)size + 65536 > lim.rlim_cur)
        return strerror(EFBIG);
    static const char zeros[4096];
    for (off_t at = size; at < size + 65536;) {
        ssize_t w = pwrite(fd, zeros, sizeof zeros, at);
        if (w < 0)
            return strerror(errno);
        at += w;
    }
    return NULL;
}

/* The temporary PLplot wrote, read back: a whole PNG or PDF (with its creation date blanked),
   or an error naming `path` and why it is not whole. */
static gs_status check_plot_file(const char *device, const char *tmp, const char *path)
{
    int pdf = strcmp(device, "pdfcairo") == 0, svg = strcmp(device, "svgcairo") == 0;
    int fd = open(tmp, O_RDWR | O_CLOEXEC);
    struct stat st;
    if (fd < 0 || fstat(fd, &st) != 0) {
        gs_status s = gs_error(GS_ERR_IO, "cannot read back %s: %s", tmp, strerror(errno));
        if (fd >= 0)
            close(fd);
        return s;
    }
    size_t n = (size_t)st.st_size;
    unsigned char *b = malloc(n ? n : 1);
    size_t got = 0;
    while (b && got < n) {
        ssize_t r = pread(fd, b + got, n - got, (off_t)got);
        if (r <= 0)
            break;
        got += (size_t)r;
    }
    gs_status s = GS_OK;
    if (!b)
        s = gs_error(GS_ERR_NOMEM, "cannot read back %s: %zu bytes", tmp, n);
    else if (got != n)
        s = gs_error(GS_ERR_IO, "cannot read back %s: %s", tmp, strerror(errno ? errno : EIO));
    else if (!(pdf ? pdf_whole(b, n) : svg ? svg_whole(b, n) : png_whole(b, n))) {
        const char *why = short_write_reason(fd, st.st_size);
        s = gs_error(GS_ERR_IO, "cannot write %s: %s (PLplot's %s driver left %zu bytes, %s)", path,
                     why ? why : "the plot is cut short", device, n,
                     pdf   ? "no %%EOF at their end"
                     : svg ? "no </svg> at their end"
                           : "no IEND chunk at their end");
    } else if (pdf) {
        size_t len = 0;
        long at = blank_creation_date(b, n, &len);
        if (at >= 0 && pwrite(fd, b + at, len, (off_t)at) != (ssize_t)len)
            s = gs_error(GS_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
    }
    free(b);
    if (close(fd) != 0 && !s)
        s = gs_error(GS_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
    return s;
}

/* PLplot's report of an aborted operation ("\n*** PLPLOT ERROR, ABORTING OPERATION ***\nplvpor:
   Invalid limits, aborting operation\n"), as an error naming the file: its last line. */
static gs_status plplot_error(const char *path, const char *report)
{
    const char *end = report + strlen(report);
    while (end > report && end[-1] == '\n')
        end--;
    const char *line = end;
    while (line > report && line[-1] != '\n')
        line--;
    return gs_error(GS_ERR_IO, "cannot draw %s: PLplot: %.*s", path, (int)(end - line), line);
}

static gs_status render_to(const page *pg, int width, int height, const char *device,
                           const char *path)
{
    /* PLplot writes the file itself: into a temporary named as gs_atomic_open names them,
       checked whole and renamed */
    char tmp[PATH_MAX], geometry[64];
    gs_status s = gs_atomic_temp_name(path, tmp, sizeof tmp);
    if (s)
        return s;
    /* created here first: PLplot ends the program when it cannot open its file */
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
    if (fd < 0)
        return gs_error(GS_ERR_IO, "cannot create %s: %s", tmp, strerror(errno));
    close(fd);
    plsdev(device);
    plsfnam(tmp);
    /* pdfcairo takes the geometry in points; the same numbers keep the aspect */
    snprintf(geometry, sizeof geometry, "%dx%d", width, height);
    plsetopt("geometry", geometry);
    /* PLplot skips an operation it cannot do (a viewport out of range) and draws
       the rest: a figure without its axes or legend that looks whole. Its report is caught
       here and fails the file instead. */
    PLINT aborted = 0;
    char why[1024] = "";
    plsError(&aborted, why);
    draw(pg);
    plsError(NULL, NULL);
    s = aborted ? plplot_error(path, why) : check_plot_file(device, tmp, path);
    if (s) {
        unlink(tmp);
        return s;
    }
    return gs_atomic_adopt(tmp, path);
}

static void csv_value(FILE *out, double v, char end)
{
    if (isfinite(v))
        fprintf(out, "%.17g", v);
    fputc(end, out);
}

static gs_status write_csv(const gs_plot_curve *c, size_t nc, const char *path)
{
    int ends = 0;
    for (size_t k = 0; k < nc; k++)
        ends |= c[k].lo && c[k].hi;
    gs_atomic_file *f;
    gs_status s = gs_atomic_open(path, &f);
    if (s)
        return s;
    FILE *out = gs_atomic_stream(f);
    fprintf(out, ends ? "curve,x,y,err,lo,hi\n" : "curve,x,y,err\n");
    for (size_t k = 0; k < nc; k++)
        for (size_t i = 0; i < c[k].n; i++) {
            /* labels may hold commas (e.g. "scale=1, C"): quote-free CSV wants none */
            char label[256];
            snprintf(label, sizeof label, "%s", c[k].label ? c[k].label : "");
            for (char *p = label; *p; p++)
                if (*p == ',' || *p == '"' || *p == '\n')
                    *p = ';';
            fprintf(out, "%s,", label);
            csv_value(out, c[k].x[i], ',');
            csv_value(out, c[k].y[i], ',');
            csv_value(out, c[k].err ? c[k].err[i] : NAN, ends ? ',' : '\n');
            if (ends) {
                int has = c[k].lo && c[k].hi;
                csv_value(out, has ? c[k].lo[i] : NAN, ',');
                csv_value(out, has ? c[k].hi[i] : NAN, '\n');
            }
        }
    if (ferror(out)) {
        gs_atomic_abort(f);
        return gs_error(GS_ERR_IO, "plot: cannot write %s", path);
    }
    return gs_atomic_commit(f);
}

/* The panel as drawn: on logarithmic axes from a copy in log10 coordinates, made in `lc`. */
static gs_status panel_of(const gs_plot_def *def, const gs_plot_curve *curves, size_t n_curves,
                          const char *message, const char *name, log_copy *lc, panel *out)
{
    *lc = (log_copy){0};
    *out = (panel){.def = def, .curves = curves, .n_curves = n_curves, .message = message};
    if (!def->log_x && !def->log_y && !(def->y_scale > 0 && def->y_scale != 1))
        return GS_OK;
    if (!to_log(def, curves, n_curves, lc))
        return gs_error(GS_ERR_NOMEM, "plot: cannot allocate the logarithmic copy of %s", name);
    out->curves = lc->curves;
    out->lo = lc->lo;
    out->hi = lc->hi;
    return GS_OK;
}

static void log_copy_free(log_copy *lc)
{
    free(lc->curves);
    free(lc->lo);
    free(lc->hi);
    free(lc->values);
}

gs_status gs_plot_write(const gs_plot_def *def, const gs_plot_curve *curves, size_t n_curves,
                        const char *stem)
{
    if (!def || (!curves && n_curves) || !stem)
        return gs_error(GS_ERR_INVALID, "plot: no definition, curves or file stem");
    if (def->width < 16 || def->height < 16)
        return gs_error(GS_ERR_INVALID, "plot: size %dx%d is too small", def->width, def->height);
    char path[PATH_MAX];
    gs_status s = gs_path_format(path, sizeof path, "%s.csv", stem);
    if (!s)
        s = write_csv(curves, n_curves, path);
    int drawing = !s; /* from here on, a failure is the drawings' */
    /* the CSV holds the values; the PNG and the PDF draw them, on logarithmic axes as one copy
       in log10 coordinates for both */
    log_copy lc = {0};
    panel pn;
    if (!s)
        s = panel_of(def, curves, n_curves, NULL, stem, &lc, &pn);
    page pg = {.panels = &pn, .n = 1, .columns = 1, .rows = 1, .paged = 0};
    if (!s)
        s = gs_path_format(path, sizeof path, "%s.png", stem);
    if (!s)
        s = render_to(&pg, def->width, def->height, "pngcairo", path);
    if (!s)
        s = gs_path_format(path, sizeof path, "%s.pdf", stem);
    if (!s)
        s = render_to(&pg, def->width, def->height, "pdfcairo", path);
    /* the SVG is what a report page embeds: sharp at any zoom, the PNG's styles */
    if (!s)
        s = gs_path_format(path, sizeof path, "%s.svg", stem);
    if (!s)
        s = render_to(&pg, def->width, def->height, "svgcairo", path);
    log_copy_free(&lc);
    /* the three drawings stand or fall together: beside a plot that failed, one drawn before
       the failure, or one an earlier run left under the same name, would pass for it */
    static const char *const drawings[] = {"png", "pdf", "svg"};
    for (int k = 0; s && drawing && k < 3; k++)
        if (!gs_path_format(path, sizeof path, "%s.%s", stem, drawings[k]))
            unlink(path);
    return s;
}

gs_status gs_plot_write_panels(const gs_plot_panel *panels, size_t n, int columns, int panel_width,
                               int panel_height, const char *path)
{
    if (!panels || n == 0 || columns <= 0 || !path)
        return gs_error(GS_ERR_INVALID, "plot: no panels, columns or file");
    if (panel_width < 16 || panel_height < 16)
        return gs_error(GS_ERR_INVALID, "plot: panel size %dx%d is too small", panel_width,
                        panel_height);
    int cols = (size_t)columns < n ? columns : (int)n;
    size_t rows = (n + (size_t)cols - 1) / (size_t)cols;
    if ((long)panel_width * cols > 32768 || (long)panel_height * (long)rows > 32768)
        return gs_error(GS_ERR_INVALID, "plot: %zu panels of %dx%d are too large a page", n,
                        panel_width, panel_height);
    for (size_t p = 0; p < n; p++)
        if (!panels[p].curves && panels[p].n_curves)
            return gs_error(GS_ERR_INVALID, "plot: panel %zu has no curves", p);
    panel *pn = calloc(n, sizeof *pn);
    log_copy *lc = calloc(n, sizeof *lc);
    gs_status s = pn && lc ? GS_OK : gs_error(GS_ERR_NOMEM, "plot: %zu panels", n);
    for (size_t p = 0; !s && p < n; p++)
        s = panel_of(&panels[p].def, panels[p].curves, panels[p].n_curves, panels[p].message, path,
                     &lc[p], &pn[p]);
    page pg = {.panels = pn, .n = n, .columns = cols, .rows = (int)rows, .paged = 1};
    if (!s)
        s = render_to(&pg, panel_width * cols, panel_height * (int)rows, "pngcairo", path);
    for (size_t p = 0; lc && p < n; p++)
        log_copy_free(&lc[p]);
    free(lc);
    free(pn);
    return s;
}
