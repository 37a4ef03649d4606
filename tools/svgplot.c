/* SPDX-License-Identifier: MIT */
#include "svgplot.h"

#include "cli.h"
#include "strbuf.h"
#include "ambler/text.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_HLINES 8

struct series {
	char name[64];
	char colour[16];
	int dashed;
	int n;
	double *x, *y;
};

struct hline {
	double y;
	char label[64];
};

struct svgplot {
	char title[128], xl[64], xu[32], yl[64], yu[32];
	int width, height;
	int n_series;
	struct series *s;
	int n_hlines;
	struct hline hl[MAX_HLINES];
	int fixed_x, fixed_y;
	double x0, x1, y0, y1;
};

/* Distinguishable on white, colour-blind friendlier first (Okabe-Ito), then more. */
static const char *const palette[] = {
    "#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#000000", "#f0e442",
    "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
};

static void copy(char *dst, size_t cap, const char *src)
{
	snprintf(dst, cap, "%s", src ? src : "");
}

struct svgplot *svgplot_new(const char *title, const char *x_label, const char *x_unit,
			    const char *y_label, const char *y_unit)
{
	struct svgplot *p = calloc(1, sizeof *p);
	if (!p)
		return NULL;
	copy(p->title, sizeof p->title, title);
	copy(p->xl, sizeof p->xl, x_label);
	copy(p->xu, sizeof p->xu, x_unit);
	copy(p->yl, sizeof p->yl, y_label);
	copy(p->yu, sizeof p->yu, y_unit);
	p->width = 900;
	p->height = 500;
	return p;
}

void svgplot_free(struct svgplot *p)
{
	if (!p)
		return;
	for (int i = 0; i < p->n_series; i++) {
		free(p->s[i].x);
		free(p->s[i].y);
	}
	free(p->s);
	free(p);
}

int svgplot_add(struct svgplot *p, const char *name, const double *x, const double *y, int n)
{
	if (!p || !x || !y || n < 1) {
		errno = EINVAL;
		return -1;
	}
	struct series *ns = realloc(p->s, (size_t)(p->n_series + 1) * sizeof *ns);
	if (!ns)
		return -1;
	p->s = ns;
	struct series *s = &p->s[p->n_series];
	memset(s, 0, sizeof *s);
	s->x = malloc((size_t)n * sizeof *s->x);
	s->y = malloc((size_t)n * sizeof *s->y);
	if (!s->x || !s->y) {
		free(s->x);
		free(s->y);
		errno = ENOMEM;
		return -1;
	}
	memcpy(s->x, x, (size_t)n * sizeof *x);
	memcpy(s->y, y, (size_t)n * sizeof *y);
	s->n = n;
	copy(s->name, sizeof s->name, name);
	copy(s->colour, sizeof s->colour,
	     palette[p->n_series % (int)(sizeof palette / sizeof palette[0])]);
	return p->n_series++;
}

void svgplot_style(struct svgplot *p, int series, const char *colour, int dashed)
{
	if (!p || series < 0 || series >= p->n_series)
		return;
	if (colour)
		copy(p->s[series].colour, sizeof p->s[series].colour, colour);
	p->s[series].dashed = dashed;
}

void svgplot_hline(struct svgplot *p, double y, const char *label)
{
	if (!p || p->n_hlines >= MAX_HLINES || !isfinite(y))
		return;
	p->hl[p->n_hlines].y = y;
	copy(p->hl[p->n_hlines].label, sizeof p->hl[p->n_hlines].label, label);
	p->n_hlines++;
}

void svgplot_xrange(struct svgplot *p, double lo, double hi)
{
	if (p && lo < hi && isfinite(lo) && isfinite(hi)) {
		p->fixed_x = 1;
		p->x0 = lo;
		p->x1 = hi;
	}
}

void svgplot_yrange(struct svgplot *p, double lo, double hi)
{
	if (p && lo < hi && isfinite(lo) && isfinite(hi)) {
		p->fixed_y = 1;
		p->y0 = lo;
		p->y1 = hi;
	}
}

void svgplot_size(struct svgplot *p, int width, int height)
{
	if (p && width >= 200 && height >= 150 && width <= 10000 && height <= 10000) {
		p->width = width;
		p->height = height;
	}
}

/* A 1, 2 or 5 times a power of ten near range / target. */
static double nice_step(double range, int target)
{
	double raw = range / target, mag = pow(10, floor(log10(raw))), f = raw / mag;
	return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
}

static void axis_label(char *out, size_t cap, const char *label, const char *unit)
{
	if (unit[0])
		snprintf(out, cap, "%s (%s)", label, unit);
	else
		snprintf(out, cap, "%s", label);
}

char *svgplot_svg(const struct svgplot *p, size_t *len)
{
	double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
	struct strbuf b;
	char lab[128];
	if (!p) {
		errno = EINVAL;
		return NULL;
	}
	for (int i = 0; i < p->n_series; i++)
		for (int k = 0; k < p->s[i].n; k++) {
			double x = p->s[i].x[k], y = p->s[i].y[k];
			if (!isfinite(x) || !isfinite(y))
				continue;
			x0 = fmin(x0, x), x1 = fmax(x1, x);
			y0 = fmin(y0, y), y1 = fmax(y1, y);
		}
	for (int i = 0; i < p->n_hlines; i++)
		y0 = fmin(y0, p->hl[i].y), y1 = fmax(y1, p->hl[i].y);
	if (p->fixed_x)
		x0 = p->x0, x1 = p->x1;
	if (p->fixed_y)
		y0 = p->y0, y1 = p->y1;
	if (!(x0 <= x1) || !(y0 <= y1)) {
		errno = EINVAL;
		return NULL;
	}
	if (x1 - x0 < 1e-12)
		x0 -= 0.5, x1 += 0.5;
	if (y1 - y0 < 1e-12)
		y0 -= 0.5, y1 += 0.5;
	if (!p->fixed_y) {
		double pad = 0.05 * (y1 - y0);
		y0 -= pad, y1 += pad;
	}

	/* plot area */
	const double left = 80, right = 170, top = 50, bottom = 60;
	const double pw = p->width - left - right, ph = p->height - top - bottom;
#define PX(v) (left + ((v)-x0) / (x1 - x0) * pw)
#define PY(v) (top + (y1 - (v)) / (y1 - y0) * ph)

	strbuf_init(&b);
	strbuf_printf(&b,
		      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
		      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
		      "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"13\">\n"
		      "<rect width=\"100%%\" height=\"100%%\" fill=\"#ffffff\"/>\n",
		      p->width, p->height, p->width, p->height);
	strbuf_printf(&b, "<text x=\"%g\" y=\"28\" font-size=\"16\" font-weight=\"bold\">", left);
	strbuf_xml(&b, p->title);
	strbuf_printf(&b, "</text>\n");

	/* grid and ticks */
	double xs = nice_step(x1 - x0, 8), ys = nice_step(y1 - y0, 6);
	strbuf_printf(&b, "<g stroke=\"#e0e0e0\" stroke-width=\"1\">\n");
	for (double v = ceil(x0 / xs) * xs; v <= x1 + 1e-9 * xs; v += xs)
		strbuf_printf(&b, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n",
			      PX(v), top, PX(v), top + ph);
	for (double v = ceil(y0 / ys) * ys; v <= y1 + 1e-9 * ys; v += ys)
		strbuf_printf(&b, "<line x1=\"%.2f\" y1=\"%.2f\" x2=\"%.2f\" y2=\"%.2f\"/>\n", left,
			      PY(v), left + pw, PY(v));
	strbuf_printf(&b, "</g>\n<g fill=\"#333333\">\n");
	for (double v = ceil(x0 / xs) * xs; v <= x1 + 1e-9 * xs; v += xs)
		strbuf_printf(&b, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\">%g</text>\n",
			      PX(v), top + ph + 18, fabs(v) < 1e-9 * xs ? 0.0 : v);
	for (double v = ceil(y0 / ys) * ys; v <= y1 + 1e-9 * ys; v += ys)
		strbuf_printf(&b, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"end\">%g</text>\n",
			      left - 6, PY(v) + 4, fabs(v) < 1e-9 * ys ? 0.0 : v);
	strbuf_printf(&b, "</g>\n");
	strbuf_printf(&b,
		      "<rect x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\" fill=\"none\" "
		      "stroke=\"#333333\"/>\n",
		      left, top, pw, ph);
	axis_label(lab, sizeof lab, p->xl, p->xu);
	strbuf_printf(&b, "<text x=\"%.2f\" y=\"%.2f\" text-anchor=\"middle\">", left + pw / 2,
		      (double)p->height - 15);
	strbuf_xml(&b, lab);
	strbuf_printf(&b, "</text>\n");
	axis_label(lab, sizeof lab, p->yl, p->yu);
	strbuf_printf(&b,
		      "<text transform=\"translate(20 %.2f) rotate(-90)\" text-anchor=\"middle\">",
		      top + ph / 2);
	strbuf_xml(&b, lab);
	strbuf_printf(&b, "</text>\n");

	/* reference lines */
	for (int i = 0; i < p->n_hlines; i++) {
		double y = PY(p->hl[i].y);
		if (p->hl[i].y < y0 || p->hl[i].y > y1)
			continue;
		strbuf_printf(
		    &b,
		    "<line x1=\"%g\" y1=\"%.2f\" x2=\"%g\" y2=\"%.2f\" stroke=\"#555555\" "
		    "stroke-dasharray=\"2 3\"/>\n",
		    left, y, left + pw, y);
		strbuf_printf(&b, "<text x=\"%g\" y=\"%.2f\" fill=\"#555555\" font-size=\"11\">",
			      left + 4, y - 4);
		strbuf_xml(&b, p->hl[i].label);
		strbuf_printf(&b, "</text>\n");
	}

	/* series, clipped to the plot area */
	strbuf_printf(
	    &b,
	    "<clipPath id=\"area\"><rect x=\"%g\" y=\"%g\" width=\"%g\" height=\"%g\"/>"
	    "</clipPath>\n<g clip-path=\"url(#area)\" fill=\"none\" stroke-width=\"1.8\">\n",
	    left, top, pw, ph);
	for (int i = 0; i < p->n_series; i++) {
		const struct series *s = &p->s[i];
		int open = 0;
		for (int k = 0; k < s->n; k++) {
			int ok = isfinite(s->x[k]) && isfinite(s->y[k]);
			if (ok && !open) {
				strbuf_printf(&b, "<polyline stroke=\"%s\"%s points=\"", s->colour,
					      s->dashed ? " stroke-dasharray=\"6 4\"" : "");
				open = 1;
			}
			if (ok)
				strbuf_printf(&b, "%.2f,%.2f ", PX(s->x[k]), PY(s->y[k]));
			if (open && (!ok || k == s->n - 1)) {
				strbuf_printf(&b, "\"/>\n");
				open = 0;
			}
		}
	}
	strbuf_printf(&b, "</g>\n");

	/* legend */
	strbuf_printf(&b, "<g font-size=\"12\">\n");
	for (int i = 0; i < p->n_series; i++) {
		double ly = top + 8 + 18 * i, lx = left + pw + 15;
		if (ly > p->height - 10)
			break;
		strbuf_printf(&b,
			      "<line x1=\"%.1f\" y1=\"%.1f\" x2=\"%.1f\" y2=\"%.1f\" stroke=\"%s\" "
			      "stroke-width=\"2.5\"%s/>\n",
			      lx, ly, lx + 24, ly, p->s[i].colour,
			      p->s[i].dashed ? " stroke-dasharray=\"6 4\"" : "");
		strbuf_printf(&b, "<text x=\"%.1f\" y=\"%.1f\">", lx + 30, ly + 4);
		strbuf_xml(&b, p->s[i].name);
		strbuf_printf(&b, "</text>\n");
	}
	strbuf_printf(&b, "</g>\n</svg>\n");
#undef PX
#undef PY
	if (b.failed) {
		strbuf_free(&b);
		errno = ENOMEM;
		return NULL;
	}
	if (len)
		*len = b.len;
	return b.data;
}

int svgplot_write(const struct svgplot *p, const char *path)
{
	size_t len;
	char *svg = svgplot_svg(p, &len);
	if (!svg)
		return -1;
	int rc = amb_write_file(path, svg, len);
	int e = errno;
	free(svg);
	errno = e;
	return rc;
}
