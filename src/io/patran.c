/* moldseg — Patran neutral mesh reader (see patran.h). */
#include "io/patran.h"

#include "common/fileio.h"
#include "common/table.h"
#include "moldseg/error.h"

#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct reader {
    const char *name;
    const char *buf;
    size_t len, pos, line;
    const char *cur;     /* current line (not NUL-terminated) */
    size_t curlen;
};

static int next_line(struct reader *r)
{
    if (r->pos >= r->len)
        return 0;
    const char *s = r->buf + r->pos;
    const char *nl = memchr(s, '\n', r->len - r->pos);
    size_t n = nl ? (size_t)(nl - s) : r->len - r->pos;
    r->pos += n + (nl ? 1 : 0);
    if (n && s[n - 1] == '\r')
        n--;
    r->cur = s;
    r->curlen = n;
    r->line++;
    return 1;
}

/* Field [start, start + width) of the current line as text (trimmed). */
static void field(const struct reader *r, size_t start, size_t width, char *out, size_t nout)
{
    size_t a = start < r->curlen ? start : r->curlen;
    size_t b = start + width < r->curlen ? start + width : r->curlen;
    while (a < b && isspace((unsigned char)r->cur[a]))
        a++;
    while (b > a && isspace((unsigned char)r->cur[b - 1]))
        b--;
    size_t n = b - a < nout - 1 ? b - a : nout - 1;
    memcpy(out, r->cur + a, n);
    out[n] = '\0';
}

static int int_field(const struct reader *r, size_t start, size_t width, const char *what,
                     long *v)
{
    char t[32];
    field(r, start, width, t, sizeof t);
    char *end;
    errno = 0;
    long x = strtol(t, &end, 10);
    *v = 0;
    if (!t[0] || *end || errno)
        return ms_error(MS_ERR_INPUT, "%s:%zu: %s '%s' (columns %zu-%zu) is not an integer",
                        r->name, r->line, what, t, start + 1, start + width);
    *v = x;
    return MS_OK;
}

static int real_field(const struct reader *r, size_t start, const char *what, double *v)
{
    char t[32];
    field(r, start, 16, t, sizeof t);
    int rc = ms_parse_number(t, 0, v);
    if (rc)
        return ms_error(MS_ERR_INPUT, "%s:%zu: %s '%s' (columns %zu-%zu) is not %s", r->name,
                        r->line, what, t, start + 1, start + 16,
                        rc == -2 ? "a finite number" : "a number");
    return MS_OK;
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

void ms_mesh_clear(struct ms_mesh *m)
{
    if (!m)
        return;
    free(m->id);
    free(m->xyz);
    free(m->eoff);
    free(m->enode);
    free(m->eid);
    memset(m, 0, sizeof *m);
}

static long find_sorted(const long *v, size_t n, long id)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (v[mid] < id)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && v[lo] == id ? (long)lo : -1;
}

long ms_mesh_node(const struct ms_mesh *m, long id) { return find_sorted(m->id, m->nnodes, id); }
long ms_mesh_element(const struct ms_mesh *m, long id) { return find_sorted(m->eid, m->nelems, id); }

struct node_rec {
    long id;
    double x, y, z;
    size_t line;
};

struct elem_rec {
    long id;
    size_t first, count, line; /* into the raw node-id list */
};

static int cmp_node(const void *a, const void *b)
{
    return cmp_long(&((const struct node_rec *)a)->id, &((const struct node_rec *)b)->id);
}

static int cmp_elem(const void *a, const void *b)
{
    return cmp_long(&((const struct elem_rec *)a)->id, &((const struct elem_rec *)b)->id);
}

#define GROW(ptr, n, cap, fail) \
    do { \
        if ((n) == (cap)) { \
            size_t c_ = (cap) ? 2 * (cap) : 1024; \
            void *p_ = realloc((ptr), c_ * sizeof *(ptr)); \
            if (!p_) \
                goto fail; \
            (ptr) = p_; \
            (cap) = c_; \
        } \
    } while (0)

int ms_patran_read_buffer(const char *name, const char *buf, size_t len, struct ms_mesh *m)
{
    memset(m, 0, sizeof *m);
    struct reader r = {.name = name, .buf = buf, .len = len};
    struct node_rec *nodes = NULL;
    struct elem_rec *elems = NULL;
    long *raw = NULL;
    size_t nn = 0, capn = 0, ne = 0, cape = 0, nraw = 0, capraw = 0;
    int rc = MS_OK, ended = 0;
    while (!ended && next_line(&r)) {
        if (r.curlen == 0)
            continue;
        long it = 0, id = 0, iv = 0, kc = 0;
        if ((rc = int_field(&r, 0, 2, "packet type", &it)))
            goto out;
        if (it == 99) {
            ended = 1;
            break;
        }
        if ((rc = int_field(&r, 2, 8, "ID", &id)) || (rc = int_field(&r, 10, 8, "IV", &iv)) ||
            (rc = int_field(&r, 18, 8, "card count", &kc)))
            goto out;
        if (kc < 0 || kc > 100000) {
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: card count %ld is out of range", name, r.line, kc);
            goto out;
        }
        size_t header_line = r.line;
        if (it == 1) {
            if (kc < 1 || !next_line(&r)) {
                rc = ms_error(MS_ERR_INPUT, "%s:%zu: node %ld has no coordinate card", name,
                              header_line, id);
                goto out;
            }
            GROW(nodes, nn, capn, nomem);
            struct node_rec *nd = &nodes[nn];
            nd->id = id;
            nd->line = header_line;
            if ((rc = real_field(&r, 0, "x", &nd->x)) || (rc = real_field(&r, 16, "y", &nd->y)) ||
                (rc = real_field(&r, 32, "z", &nd->z)))
                goto out;
            nn++;
            for (long k = 1; k < kc; k++)
                if (!next_line(&r)) {
                    rc = ms_error(MS_ERR_INPUT, "%s:%zu: node %ld: file ends inside the packet",
                                  name, r.line, id);
                    goto out;
                }
        } else if (it == 2) {
            if (kc < 2 || !next_line(&r)) {
                rc = ms_error(MS_ERR_INPUT, "%s:%zu: element %ld has no node cards", name,
                              header_line, id);
                goto out;
            }
            long count = 0;
            if ((rc = int_field(&r, 0, 8, "node count", &count)))
                goto out;
            if (count < 1 || count > 64) {
                rc = ms_error(MS_ERR_INPUT, "%s:%zu: element %ld: node count %ld", name, r.line,
                              id, count);
                goto out;
            }
            GROW(elems, ne, cape, nomem);
            elems[ne] = (struct elem_rec){.id = id, .first = nraw, .count = (size_t)count,
                                          .line = header_line};
            long got = 0;
            for (long k = 1; k < kc; k++) {
                if (!next_line(&r)) {
                    rc = ms_error(MS_ERR_INPUT, "%s:%zu: element %ld: file ends inside the packet",
                                  name, r.line, id);
                    goto out;
                }
                for (size_t c = 0; c < 10 && got < count && c * 8 < r.curlen; c++) {
                    long v = 0;
                    if ((rc = int_field(&r, c * 8, 8, "node ID", &v)))
                        goto out;
                    GROW(raw, nraw, capraw, nomem);
                    raw[nraw++] = v;
                    got++;
                }
            }
            if (got != count) {
                rc = ms_error(MS_ERR_INPUT, "%s:%zu: element %ld lists %ld of its %ld nodes", name,
                              header_line, id, got, count);
                goto out;
            }
            ne++;
        } else {
            for (long k = 0; k < kc; k++)
                if (!next_line(&r)) {
                    rc = ms_error(MS_ERR_INPUT, "%s:%zu: file ends inside packet %ld", name,
                                  r.line, it);
                    goto out;
                }
        }
    }
    if (!ended) {
        rc = ms_error(MS_ERR_INPUT, "%s:%zu: no end packet 99: the file is truncated", name, r.line);
        goto out;
    }
    if (nn == 0) {
        rc = ms_error(MS_ERR_INPUT, "%s: no nodes (packet 1)", name);
        goto out;
    }
    qsort(nodes, nn, sizeof *nodes, cmp_node);
    for (size_t i = 1; i < nn; i++)
        if (nodes[i].id == nodes[i - 1].id) {
            rc = ms_error(MS_ERR_INPUT, "%s:%zu: node %ld defined twice (first on line %zu)", name,
                          nodes[i].line > nodes[i - 1].line ? nodes[i].line : nodes[i - 1].line,
                          nodes[i].id,
                          nodes[i].line < nodes[i - 1].line ? nodes[i].line : nodes[i - 1].line);
            goto out;
        }
    m->nnodes = nn;
    m->id = malloc(nn * sizeof *m->id);
    m->xyz = malloc(3 * nn * sizeof *m->xyz);
    if (!m->id || !m->xyz)
        goto nomem;
    for (size_t i = 0; i < nn; i++) {
        m->id[i] = nodes[i].id;
        m->xyz[3 * i] = nodes[i].x;
        m->xyz[3 * i + 1] = nodes[i].y;
        m->xyz[3 * i + 2] = nodes[i].z;
    }
    if (ne) {
        qsort(elems, ne, sizeof *elems, cmp_elem);
        m->nelems = ne;
        m->eid = malloc(ne * sizeof *m->eid);
        m->eoff = malloc((ne + 1) * sizeof *m->eoff);
        m->enode = malloc((nraw ? nraw : 1) * sizeof *m->enode);
        if (!m->eid || !m->eoff || !m->enode)
            goto nomem;
        size_t k = 0;
        for (size_t e = 0; e < ne; e++) {
            if (e && elems[e].id == elems[e - 1].id) {
                rc = ms_error(MS_ERR_INPUT, "%s:%zu: element %ld defined twice", name,
                              elems[e].line, elems[e].id);
                goto out;
            }
            m->eid[e] = elems[e].id;
            m->eoff[e] = k;
            for (size_t c = 0; c < elems[e].count; c++) {
                long idx = ms_mesh_node(m, raw[elems[e].first + c]);
                if (idx < 0) {
                    rc = ms_error(MS_ERR_INPUT, "%s:%zu: element %ld uses node %ld, which is not "
                                                "in the mesh",
                                  name, elems[e].line, elems[e].id, raw[elems[e].first + c]);
                    goto out;
                }
                m->enode[k++] = (size_t)idx;
            }
        }
        m->eoff[ne] = k;
    }
    goto out;
nomem:
    rc = ms_error(MS_ERR_NOMEM, "%s: out of memory", name);
out:
    free(nodes);
    free(elems);
    free(raw);
    if (rc)
        ms_mesh_clear(m);
    return rc;
}

int ms_patran_read(const char *path, struct ms_mesh *m)
{
    size_t n;
    char *buf = ms_file_read_all(path, &n);
    if (!buf)
        return ms_file_status(errno); /* the message is ms_file_read_all's */
    int rc = ms_patran_read_buffer(path, buf, n, m);
    free(buf);
    return rc;
}

int ms_patran_probe(const char *path)
{
    size_t n = strlen(path);
    if (n >= 4 && (strcmp(path + n - 4, ".pat") == 0 || strcmp(path + n - 4, ".PAT") == 0))
        return 1;
    char head[16];
    size_t got = ms_file_head(path, head, sizeof head);
    /* a title (25) or node (1) packet header in columns 1-2 */
    return got >= 10 && (strncmp(head, "25", 2) == 0 || strncmp(head, " 1", 2) == 0) &&
           isdigit((unsigned char)head[9]);
}
