/* The signal table's model (see model.h): the table read at model_new, played at the output time.
 *
 * Time. The output is the table at the time of the values the layer gives (ModelValues.time: the
 * communication point), so the model has no state of its own; its internal step (ST_TICK) only
 * paces the layer's grid. A row counts as reached from ST_TIME_TOLERANCE before its time on, so
 * that a communication point that is a row's time to round-off (a master counting time in integer
 * nanoseconds against the table's t0 + n h) gets that row's value exactly, in both interpolations. */
#define FMU_MATH_LAYER_ONLY /* no sqrt, sin, cos here (fmu_math.h, which the layer includes) */
#include "model.h"

#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define ST_TICK 1.0            /* s: the internal step (the output does not depend on it) */
#define ST_TABLE_FILE "table.csv" /* in resources/: fmu_models.signal_table.variables.TABLE_FILE */
#define ST_HEADER "t,value"
#define ST_LINE 512 /* longest line of the table, characters */

struct Model {
    double *time, *value; /* the rows: time (s), the signal */
    int rows;
    int hold; /* 1: each row's value held until the next row; 0: linear */
};

/* The text as strtod of this locale reads it: '.' replaced by the locale's decimal point. */
static void localize_decimal_point(char *text) {
    char point = localeconv()->decimal_point[0];
    char *p;
    if (point == '.') return;
    for (p = text; *p; p++)
        if (*p == '.') *p = point;
}

/* One row "t,value" of line into *t and *v: 0, or 1 if it is not two finite numbers. */
static int parse_row(char *line, double *t, double *v) {
    char *end;
    localize_decimal_point(line);
    *t = strtod(line, &end);
    if (end == line || *end != ',') return 1;
    line = end + 1;
    *v = strtod(line, &end);
    if (end == line) return 1;
    while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n') end++;
    return *end != 0 || !isfinite(*t) || !isfinite(*v);
}

/* Append a row, growing the arrays; 0, or 1 out of memory. */
static int append_row(Model *m, int *capacity, double t, double v) {
    if (m->rows == *capacity) {
        int grown = *capacity ? 2 * *capacity : 1024;
        double *time = (double *)realloc(m->time, (size_t)grown * sizeof(double)), *value;
        if (!time) return 1;
        m->time = time;
        value = (double *)realloc(m->value, (size_t)grown * sizeof(double));
        if (!value) return 1;
        m->value = value;
        *capacity = grown;
    }
    m->time[m->rows] = t;
    m->value[m->rows] = v;
    m->rows++;
    return 0;
}

/* Whether line is only white space (a blank line, skipped). */
static int blank(const char *line) {
    for (; *line; line++)
        if (*line != ' ' && *line != '\t' && *line != '\r' && *line != '\n') return 0;
    return 1;
}

/* Read one line of file into line (at most ST_LINE - 1 characters and its newline): 1 if read whole, 0 at the
 * end of the file, -1 for a line longer than that (the buffer filled before its newline). */
static int read_line(FILE *file, char *line) {
    size_t n;
    int next;
    if (!fgets(line, ST_LINE, file)) return 0;
    n = strlen(line);
    if (n < ST_LINE - 1 || line[n - 1] == '\n') return 1;
    next = fgetc(file); /* the buffer is full: the line ends here only if its newline (or the file) follows */
    if (next == '\n' || next == EOF) return 1;
    return -1;
}

/* Read the table file at path into m: 0, or 1 with a message naming the file, the line and what
 * is allowed. */
static int read_table(Model *m, const char *path, char *msg, size_t size) {
    char line[ST_LINE];
    int number = 1, capacity = 0, got;
    FILE *file = fopen(path, "r");
    if (!file) {
        snprintf(msg, size, "resources/" ST_TABLE_FILE ": cannot open %.900s", path);
        return 1;
    }
    got = read_line(file, line);
    line[strcspn(line, "\r\n")] = 0;
    if (got != 1 || strcmp(line, ST_HEADER) != 0) {
        snprintf(msg, size, "resources/" ST_TABLE_FILE " line 1: expected the header '" ST_HEADER "' alone");
        fclose(file);
        return 1;
    }
    while ((got = read_line(file, line)) != 0) {
        double t, v;
        number++;
        if (got < 0) {
            snprintf(msg, size, "resources/" ST_TABLE_FILE " line %d: longer than %d characters (allowed: at "
                     "most %d)", number, ST_LINE - 1, ST_LINE - 1);
            break;
        }
        if (blank(line)) continue;
        if (parse_row(line, &t, &v)) {
            snprintf(msg, size, "resources/" ST_TABLE_FILE " line %d: expected two finite numbers 't,value'",
                     number);
            break;
        }
        if (m->rows > 0 && !(t - m->time[m->rows - 1] > ST_ROW_SPACING)) {
            snprintf(msg, size, "resources/" ST_TABLE_FILE " line %d: t = %.17g s (allowed: more than %g s after "
                     "%.17g s, the previous row's: times strictly increasing)", number, t, ST_ROW_SPACING,
                     m->time[m->rows - 1]);
            break;
        }
        if (m->rows == ST_MAX_ROWS) {
            snprintf(msg, size, "resources/" ST_TABLE_FILE ": more than %d rows (allowed: 1 to %d)", ST_MAX_ROWS,
                     ST_MAX_ROWS);
            break;
        }
        if (append_row(m, &capacity, t, v)) {
            snprintf(msg, size, "out of memory for %d rows of resources/" ST_TABLE_FILE, m->rows + 1);
            break;
        }
    }
    fclose(file);
    if (msg[0]) return 1;
    if (m->rows == 0) {
        snprintf(msg, size, "resources/" ST_TABLE_FILE ": no rows (allowed: 1 to %d)", ST_MAX_ROWS);
        return 1;
    }
    return 0;
}

Model *model_new(const ModelValues *v, const char *resource_dir, char *msg, size_t size) {
    char path[4200];
    Model *m;
    msg[0] = 0;
    if (!resource_dir) {
        snprintf(msg, size, "no resources/ directory: the table is resources/" ST_TABLE_FILE);
        return NULL;
    }
    m = (Model *)calloc(1, sizeof(Model));
    if (!m) {
        snprintf(msg, size, "out of memory for the model");
        return NULL;
    }
    m->hold = v->booleans[ST_B_HELD];
    snprintf(path, sizeof path, "%s/" ST_TABLE_FILE, resource_dir);
    if (read_table(m, path, msg, size)) {
        model_free(m);
        return NULL;
    }
    return m;
}

void model_free(Model *m) {
    if (!m) return;
    free(m->time);
    free(m->value);
    free(m);
}

double model_step_size(const Model *m) {
    (void)m;
    return ST_TICK;
}

int model_check_inputs(const ModelValues *values, char *msg, size_t size) {
    (void)values, (void)msg, (void)size; /* the model has no inputs */
    return 0;
}

void model_initialize(Model *m, const ModelValues *values, ModelLogger log, void *environment) {
    char text[256];
    (void)values;
    snprintf(text, sizeof text, "table: %d rows from t = %.17g s to %.17g s, %s", m->rows, m->time[0],
             m->time[m->rows - 1], m->hold ? "held" : "linear");
    log(environment, MODEL_INFO, text);
}

void model_calculated_parameters(const Model *m, double *reals, int *integers) {
    reals[ST_R_FIRST_TIME] = m->time[0];
    reals[ST_R_LAST_TIME] = m->time[m->rows - 1];
    integers[ST_I_ROWS] = m->rows;
}

void model_step(Model *m, const ModelValues *values) { (void)m, (void)values; /* no state: see the top */ }

void model_outputs_changed(Model *m) { (void)m; }

/* The index of the last row reached at time t (ST_TIME_TOLERANCE early), -1 before the first. */
static int row_reached(const Model *m, double t) {
    int low = -1, high = m->rows - 1; /* row low is reached (or -1), rows after high are not */
    while (low < high) {
        int mid = low + (high - low + 1) / 2;
        if (m->time[mid] <= t + ST_TIME_TOLERANCE) low = mid;
        else high = mid - 1;
    }
    return low;
}

/* The table's value at time t (s). */
static double table_value(const Model *m, double t) {
    int i = row_reached(m, t);
    double w;
    if (i < 0) return m->value[0];
    if (m->hold || i == m->rows - 1 || t - m->time[i] <= ST_TIME_TOLERANCE) return m->value[i]; /* at row i */
    w = (t - m->time[i]) / (m->time[i + 1] - m->time[i]);
    return m->value[i] + w * (m->value[i + 1] - m->value[i]);
}

double model_output(Model *m, int index, double theta, const ModelValues *next, const ModelValues *now) {
    (void)index, (void)theta, (void)next; /* value is the one output, the table at the output time */
    return table_value(m, now->time);
}

void model_state(Model *m, double *arrays[MODEL_STATE_ARRAYS], size_t lengths[MODEL_STATE_ARRAYS]) {
    arrays[MODEL_STATE_NONE] = m->value; /* empty: any valid address */
    lengths[MODEL_STATE_NONE] = 0;
}
