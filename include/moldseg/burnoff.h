/* moldseg — burnoff sheets: lab measurements of filler content.
 *
 * Rows: sample, quarter (1-4 from the gate), m_cup, m_sample_cup, m_ash in
 * grams (m_ash is the cup plus residue); optional mixture,
 * injection_rate_cm3_s, note. Eq. (1):
 *   phi = (m_ash - m_cup) / (m_sample_cup - m_cup) * 100 %.
 * Rows are grouped by (mixture, injection rate); per group and quarter:
 * mean and sample standard deviation over the specimens.
 */
#ifndef MOLDSEG_BURNOFF_H
#define MOLDSEG_BURNOFF_H

#include "moldseg/api.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define MS_QUARTERS 4
#define MS_BURNOFF_LABEL_MAX 128

/* Eq. (1), in percent. */
MS_API double ms_burnoff_phi(double m_cup_g, double m_sample_cup_g, double m_ash_g);

struct ms_burnoff_row {
    size_t line;                       /* line of a CSV file; sheet row of an .xlsx */
    char sample[MS_BURNOFF_LABEL_MAX];
    int quarter;                       /* 1..4 */
    double m_cup_g, m_sample_cup_g, m_ash_g;
    double phi_percent;                /* Eq. (1) */
    char mixture[MS_BURNOFF_LABEL_MAX];/* "" when the sheet has none */
    double rate_cm3_s;                 /* < 0 when the sheet has none */
};

struct ms_burnoff_group {
    char mixture[MS_BURNOFF_LABEL_MAX];
    double rate_cm3_s;                 /* < 0: none */
    size_t count[MS_QUARTERS];         /* specimens per quarter */
    double mean_percent[MS_QUARTERS];
    double sd_percent[MS_QUARTERS];    /* sample standard deviation (n - 1); 0 for n = 1 */
};

struct ms_burnoff {
    size_t nrows;
    struct ms_burnoff_row *rows;       /* owned */
    size_t ngroups;
    struct ms_burnoff_group *groups;   /* owned */
    size_t nskipped;
    char (*skipped)[512];              /* one message per skipped row; owned */
    char sheet[MS_BURNOFF_LABEL_MAX];  /* the workbook's sheet read; "" for CSV */
};

/* Read a sheet: a CSV table, or an Excel workbook (.xlsx: by its ZIP magic
 * "PK\3\4" or its name), of which sheet `sheet` (NULL: the first; Excel's
 * names, case ignored). In a workbook the header is the first row that
 * holds all required columns (title rows above it are skipped); text cells
 * may hold decimal commas. A row that cannot be used (missing mass, m_ash <
 * m_cup, m_sample_cup <= m_cup, phi outside 0-100 %, quarter not 1-4) is an
 * error naming its row ("FILE:LINE: ..."; "FILE: Sheet1!C7: ..." in a
 * workbook), or — with `skip_bad` — is skipped and listed. A sheet name for
 * a CSV file is refused. */
MS_API int ms_burnoff_read_sheet(const char *path, const char *sheet, int skip_bad,
                                 struct ms_burnoff **out);
/* ms_burnoff_read_sheet of the first sheet. */
MS_API int ms_burnoff_read(const char *path, int skip_bad, struct ms_burnoff **out);
/* The rows (row, sample, quarter, masses in g, phi, mixture, rate) and the
 * groups (mixture, rate, per quarter mean, sd, n) as JSON; the per-group,
 * per-quarter table as CSV (mixture, injection_rate_cm3_s, quarter,
 * mean_wt_percent, sd_wt_percent, n). Written whole or not at all ("-":
 * standard output). */
MS_API int ms_burnoff_write_json(const struct ms_burnoff *b, const char *source, const char *path);
MS_API int ms_burnoff_write_csv(const struct ms_burnoff *b, const char *path);
MS_API void ms_burnoff_free(struct ms_burnoff *b);

/* The group to compare with: the only one; else the one whose mixture
 * (when given, non-empty) and rate (when > 0) match. MS_ERR_INPUT when none
 * or several match. */
MS_API int ms_burnoff_select(const struct ms_burnoff *b, const char *path, const char *mixture,
                             double rate_cm3_s, const struct ms_burnoff_group **out);

#ifdef __cplusplus
}
#endif
#endif /* MOLDSEG_BURNOFF_H */
