/* moldseg — what a Moldflow XML dataset is taken as: the known results
 * (their IDs, names and units), the scene's map, and the check of a
 * dataset's unit against them. Shared by the accumulation (xml_dataset.c)
 * and `inspect` (xml_inspect.c); it calls neither.
 */
#include "io/xml_private.h"

#include "io/units.h"
#include "moldseg/constants.h"
#include "moldseg/error.h"

#include <string.h>
#include <strings.h>

/* Moldflow result IDs (the same in every language of the program, as the
 * public Moldflow API tooling lists them) with their dimensions and, as a
 * fallback, result names: English and a few localized spellings (Chinese,
 * German, Japanese). quantity 0: recognised (its unit is checked) but not
 * used by any stage. */
static const struct {
    long id;
    unsigned quantity;
    enum ms_dimension dim;
    const char *default_unit;
    const char *names[4];
} known_results[] = {
    {1610, MS_Q_FILL_TIME, MS_DIM_TIME, "s", {"Fill time", "充填时间", "Füllzeit", "充填時間"}},
    {1750, MS_Q_VELOCITY, MS_DIM_SPEED, "cm/s", {"Velocity", "速度", "Geschwindigkeit", NULL}},
    {1491, MS_Q_FROZEN, MS_DIM_ONE, "", {"Frozen layer fraction", "冻结层因子",
                                          "Anteil erstarrte Schicht", NULL}},
    {5620, MS_Q_FROZEN, MS_DIM_ONE, "%", {"Percentage frozen layer", "冻结层百分比",
                                           "Prozentsatz erstarrte Schicht", NULL}},
    {1233, 0, MS_DIM_ONE, "", {"Frozen layer fraction at end of fill", "充填结束时的冻结层因子",
                                "Anteil erstarrte Schicht am Ende der Füllung", NULL}},
    {1540, MS_Q_TEMPERATURE, MS_DIM_TEMPERATURE, "C", {"Temperature", "温度", "Temperatur", NULL}},
    {1584, MS_Q_SHEAR_RATE, MS_DIM_RATE, "1/s", {"Shear rate", "剪切速率", "Schergeschwindigkeit",
                                                 NULL}},
    {1597, 0, MS_DIM_RATE, "1/s", {"Shear rate, maximum", "剪切速率，最大值",
                                   "Schergeschwindigkeit, maximal", NULL}},
    {1595, MS_Q_VISCOSITY, MS_DIM_VISCOSITY, "Pa-s", {"Viscosity", "粘度", "Viskosität", NULL}},
    {7050, 0, MS_DIM_PRESSURE, "MPa", {"Shear stress at wall", "壁上剪切应力",
                                       "Schubspannung an der Wand", NULL}},
    {1180, 0, MS_DIM_PRESSURE, "MPa", {"Pressure", "压力", "Druck", NULL}},
};
#define N_KNOWN (sizeof known_results / sizeof known_results[0])

void ms_xml_target(const struct xml_ctx *c, const char *name, long id, struct xml_target *out)
{
    memset(out, 0, sizeof *out);
    for (size_t i = 0; i < c->opt->n_map; i++)
        if (strcasecmp(c->opt->map_name[i], name) == 0) {
            out->quantity = c->opt->map_quantity[i];
            out->known = 1;
            out->dim = ms_quantity_dimension(out->quantity);
            out->label = ms_quantity_label(out->quantity);
            out->why = "by --map / [export] map";
            return;
        }
    size_t hit = N_KNOWN;
    for (size_t k = 0; k < N_KNOWN && hit == N_KNOWN; k++)
        if (known_results[k].id == id) {
            hit = k;
            out->why = "by its ID";
        }
    for (size_t k = 0; k < N_KNOWN && hit == N_KNOWN; k++)
        for (int j = 0; j < 4 && known_results[k].names[j] && hit == N_KNOWN; j++)
            if (!strcasecmp(name, known_results[k].names[j])) {
                hit = k;
                out->why = "by its name";
            }
    if (hit == N_KNOWN)
        return;
    out->quantity = known_results[hit].quantity;
    out->known = 1;
    out->dim = known_results[hit].dim;
    out->label = known_results[hit].names[0];
    out->default_unit = known_results[hit].default_unit;
}

unsigned ms_xml_target_of(const struct xml_ctx *c, const char *name, long id)
{
    struct xml_target t;
    ms_xml_target(c, name, id, &t);
    return t.quantity;
}

const char *ms_xml_unit_of(const struct xml_dataset *d, const struct xml_target *t)
{
    return d->unit[0] || !t->default_unit ? d->unit : t->default_unit;
}

int ms_xml_check_unit(struct xml_ctx *c)
{
    const struct xml_dataset *d = &c->ds;
    struct xml_target t;
    ms_xml_target(c, d->name, d->id, &t);
    if (!t.known || ms_unit_find(t.dim, ms_xml_unit_of(d, &t)))
        return MS_OK;
    char known[256];
    ms_unit_list(t.dim, known, sizeof known);
    return ms_error(MS_ERR_INPUT, "%s:%zu: dataset '%s' (ID %ld, taken as %s %s): unit '%s' is not "
                                  "a unit of %s (known: %s)",
                    c->rd.path, ms_xml_line(&c->rd), d->name, d->id, t.label, t.why, d->unit,
                    t.quantity ? ms_quantity_label(t.quantity) : t.label, known);
}
