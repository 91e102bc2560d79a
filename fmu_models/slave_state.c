/* FMU states of the co-simulation slave (see slave.h): getting, setting and freeing a copy
 * of the slave (its Snapshot and the model's state arrays), and the serialized form of such
 * a copy, written and read field by field and checked before it becomes an FMU state.
 * Part of the FMU's one translation unit: included after slave.c, whose slave, model
 * handling and grid time it uses. */

/* A copy of the slave: everything sl_state_set needs to put the slave back where it was. */
struct SlaveState {
    Snapshot s;
    size_t lengths[MODEL_STATE_ARRAYS]; /* 0 when not initialized */
    double *values;                     /* the model's state arrays one after the other */
};

static size_t state_values(const size_t lengths[MODEL_STATE_ARRAYS]) {
    size_t total = 0;
    int k;
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) total += lengths[k];
    return total;
}

static SlaveState *new_state(const size_t lengths[MODEL_STATE_ARRAYS]) {
    SlaveState *copy = (SlaveState *)calloc(1, sizeof(SlaveState));
    size_t total = state_values(lengths);
    if (!copy) return NULL;
    memcpy(copy->lengths, lengths, sizeof copy->lengths);
    if (total > 0) {
        copy->values = (double *)malloc(total * sizeof(double));
        if (!copy->values) {
            sl_state_free(copy);
            return NULL;
        }
    }
    return copy;
}

static void sl_state_free(SlaveState *copy) {
    if (!copy) return;
    free(copy->values);
    free(copy);
}

static SlStatus sl_state_get(Slave *s, const char *function, SlaveState **state) {
    SlaveState *copy;
    double *arrays[MODEL_STATE_ARRAYS];
    size_t lengths[MODEL_STATE_ARRAYS] = {0}, offset = 0;
    int k;
    if (sl_bad_pointer(s, function, "FMUstate", state, 1)) return SL_ERROR;
    if (s->s.initialized) model_state(s->model, arrays, lengths);
    copy = *state;
    if (copy && memcmp(copy->lengths, lengths, sizeof lengths) != 0) { /* reuse the caller's state only if it fits */
        sl_state_free(copy);
        copy = NULL;
    }
    if (!copy) copy = new_state(lengths);
    if (!copy) {
        LOG_ERROR(s, "%s: out of memory", function);
        return SL_ERROR;
    }
    copy->s = s->s;
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) {
        if (lengths[k] > 0) memcpy(copy->values + offset, arrays[k], lengths[k] * sizeof(double));
        offset += lengths[k];
    }
    *state = copy;
    return SL_OK;
}

static SlStatus sl_state_set(Slave *s, const char *function, const SlaveState *copy) {
    if (sl_bad_pointer(s, function, "FMUstate", copy, 1)) return SL_ERROR;
    free_model(s);
    s->s = copy->s;
    s->s.initialized = 0;
    if (copy->s.initialized) {
        double *arrays[MODEL_STATE_ARRAYS];
        size_t lengths[MODEL_STATE_ARRAYS], offset = 0;
        int k;
        if (build_model(s) || (model_state(s->model, arrays, lengths),
                               memcmp(lengths, copy->lengths, sizeof lengths) != 0)) {
            free_model(s);
            LOG_ERROR(s, "%s: the state does not fit this FMU's grid", function);
            s->s.state = ST_ERROR;
            return SL_ERROR;
        }
        for (k = 0; k < MODEL_STATE_ARRAYS; k++) {
            if (lengths[k] > 0) memcpy(arrays[k], copy->values + offset, lengths[k] * sizeof(double));
            offset += lengths[k];
        }
    }
    invalidate_outputs(s);
    return SL_OK;
}

/* ---- Serialized FMU states.
 *
 * Layout, each field in the byte order and format of the machine (no padding): magic,
 * format version, the fingerprint of the model (FMU_STATE_FINGERPRINT: the sources and
 * the variable table, not the start values, so a state moves between FMUs built with
 * other start values), the total size in bytes, every field of the Snapshot, the length
 * of each model state array, the arrays one after the other, and a checksum (64-bit
 * FNV-1a) of all the bytes before it. Reading checks each of them: the size, the magic,
 * version and fingerprint, the checksum, and then every field (state_fields_valid);
 * the first problem is logged and the state refused with SL_ERROR. */

#define STATE_MAGIC 0x53534446u /* "FDSS" */
#define STATE_VERSION 4u
#define FINGERPRINT_BYTES (FMU_STATE_FINGERPRINT_SIZE - 1)

/* Writes fields to `out`, reads them from `in`, or (both NULL) only counts their bytes. */
typedef struct {
    unsigned char *out;
    const unsigned char *in;
    size_t at, size; /* bytes done; bytes available when reading */
    int short_read;  /* a field went past `size` */
} Codec;

static void field(Codec *c, void *value, size_t n) {
    if (c->in) {
        if (c->short_read || n > c->size - c->at) {
            c->short_read = 1;
            memset(value, 0, n);
            return;
        }
        memcpy(value, c->in + c->at, n);
    } else if (c->out) {
        memcpy(c->out + c->at, value, n);
    }
    c->at += n;
}

typedef struct {
    unsigned int magic, version;
    char fingerprint[FMU_STATE_FINGERPRINT_SIZE];
    unsigned long long size;
} StateHeader;

static void header_fields(Codec *c, StateHeader *h) {
    field(c, &h->magic, sizeof h->magic);
    field(c, &h->version, sizeof h->version);
    field(c, h->fingerprint, FINGERPRINT_BYTES);
    field(c, &h->size, sizeof h->size);
}

/* The Snapshot and the array lengths, field by field. */
static void body_fields(Codec *c, Snapshot *s, unsigned long long lengths[MODEL_STATE_ARRAYS]) {
    int state = (int)s->state, k;
    field(c, &state, sizeof state);
    s->state = (SlState)state;
    field(c, s->reals, sizeof s->reals);
    field(c, s->integers, sizeof s->integers);
    field(c, s->booleans, sizeof s->booleans);
    for (k = 0; k < FMU_N_REAL_INPUTS; k++) {
        field(c, &s->inputs[k].slope, sizeof(double));
        field(c, &s->inputs[k].curvature, sizeof(double));
        field(c, &s->inputs[k].anchor, sizeof(double));
        field(c, &s->inputs[k].since, sizeof(double));
        field(c, &s->inputs[k].carried, sizeof(double));
    }
    field(c, &s->start_time, sizeof s->start_time);
    field(c, &s->stop_time, sizeof s->stop_time);
    field(c, &s->time, sizeof s->time);
    field(c, &s->stop_time_defined, sizeof s->stop_time_defined);
    field(c, &s->steps, sizeof s->steps);
    field(c, &s->initialized, sizeof s->initialized);
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) field(c, &lengths[k], sizeof lengths[k]);
}

static unsigned long long fnv1a(const unsigned char *bytes, size_t n) {
    unsigned long long hash = 14695981039346656037ull;
    size_t i;
    for (i = 0; i < n; i++) hash = (hash ^ bytes[i]) * 1099511628211ull;
    return hash;
}

/* Bytes of a serialized state before its arrays and checksum. */
static size_t fixed_bytes(void) {
    Codec count = {NULL, NULL, 0, 0, 0};
    StateHeader h;
    Snapshot s;
    unsigned long long lengths[MODEL_STATE_ARRAYS];
    memset(&h, 0, sizeof h);
    memset(&s, 0, sizeof s);
    memset(lengths, 0, sizeof lengths);
    header_fields(&count, &h);
    body_fields(&count, &s, lengths);
    return count.at;
}

static size_t serialized_size(const size_t lengths[MODEL_STATE_ARRAYS]) {
    return fixed_bytes() + state_values(lengths) * sizeof(double) + sizeof(unsigned long long);
}

static SlStatus sl_state_size(Slave *s, const char *function, const SlaveState *state, size_t *size) {
    if (sl_bad_pointer(s, function, "FMUstate", state, 1) || sl_bad_pointer(s, function, "size", size, 1))
        return SL_ERROR;
    *size = serialized_size(state->lengths);
    return SL_OK;
}

static SlStatus sl_state_serialize(Slave *s, const char *function, const SlaveState *copy, unsigned char *bytes,
                                   size_t size) {
    Codec c = {NULL, NULL, 0, 0, 0};
    StateHeader h;
    Snapshot body;
    unsigned long long lengths[MODEL_STATE_ARRAYS], checksum;
    size_t needed, total;
    int k;
    if (sl_bad_pointer(s, function, "FMUstate", copy, 1) || sl_bad_pointer(s, function, "serializedState", bytes, 1))
        return SL_ERROR;
    needed = serialized_size(copy->lengths);
    if (size < needed) {
        LOG_ERROR(s, "%s: buffer of %lu bytes is too small (need %lu)", function, (unsigned long)size,
                  (unsigned long)needed);
        return SL_ERROR;
    }
    memset(&h, 0, sizeof h);
    h.magic = STATE_MAGIC;
    h.version = STATE_VERSION;
    memcpy(h.fingerprint, FMU_STATE_FINGERPRINT, FINGERPRINT_BYTES);
    h.size = needed;
    body = copy->s;
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) lengths[k] = copy->lengths[k];
    c.out = bytes;
    header_fields(&c, &h);
    body_fields(&c, &body, lengths);
    total = state_values(copy->lengths);
    if (total > 0) memcpy(bytes + c.at, copy->values, total * sizeof(double));
    c.at += total * sizeof(double);
    checksum = fnv1a(bytes, c.at);
    memcpy(bytes + c.at, &checksum, sizeof checksum);
    return SL_OK;
}

static int is_flag(int value) { return value == 0 || value == 1; }

/* 1 if every field of a deserialized state is one the slave can be in; else writes what is
 * wrong into msg and returns 0. `model` is the model its parameters build (NULL when the
 * state has none), `lengths` its arrays' lengths and `values` their contents. */
static int state_fields_valid(const Snapshot *s, const Model *model, const size_t lengths[MODEL_STATE_ARRAYS],
                              const double *values, char *msg, size_t size) {
    size_t i, total = state_values(lengths);
    double dt, tolerance;
    int k;
    if (s->state != ST_INSTANTIATED && s->state != ST_INIT_MODE && s->state != ST_STEP && s->state != ST_TERMINATED &&
        s->state != ST_ERROR) {
        snprintf(msg, size, "state = %d is none of the slave's states", (int)s->state);
        return 0;
    }
    if (!is_flag(s->initialized) || !is_flag(s->stop_time_defined)) {
        snprintf(msg, size, "initialized = %d, stop_time_defined = %d (allowed: 0 or 1)", s->initialized,
                 s->stop_time_defined);
        return 0;
    }
    for (k = 0; k < FMU_N_BOOLEAN; k++) {
        if (!is_flag(s->booleans[k])) {
            snprintf(msg, size, "%s = %d (allowed: 0 or 1)", FMU_BOOLEAN_INFO[k].name, s->booleans[k]);
            return 0;
        }
    }
    for (k = 0; k < FMU_N_REAL; k++) {
        if (!isfinite(s->reals[k])) {
            snprintf(msg, size, "%s = %g (allowed: a finite number)", FMU_REAL_INFO[k].name, s->reals[k]);
            return 0;
        }
    }
    for (k = 0; k < FMU_N_REAL_INPUTS; k++) {
        const InputPolynomial *p = &s->inputs[k];
        if (!isfinite(p->slope) || !isfinite(p->curvature) || !isfinite(p->anchor)) {
            snprintf(msg, size, "the derivatives of %s (%g, %g at %g s) are not finite",
                     FMU_REAL_INFO[FMU_REAL_INPUTS[k]].name, p->slope, p->curvature, p->anchor);
            return 0;
        }
    }
    if (!isfinite(s->start_time) || !isfinite(s->time) || !(s->time >= s->start_time) ||
        (s->stop_time_defined && !(isfinite(s->stop_time) && s->stop_time >= s->start_time))) {
        snprintf(msg, size, "start time %g s, time %g s, stop time %g s (defined: %d) (allowed: finite, start <= time, "
                 "start <= stop)", s->start_time, s->time, s->stop_time, s->stop_time_defined);
        return 0;
    }
    for (k = 0; k < FMU_N_REAL_INPUTS; k++) {
        const InputPolynomial *p = &s->inputs[k];
        if (!isfinite(p->since) || !isfinite(p->carried) || !(p->since <= s->time)) {
            snprintf(msg, size, "%s was set at %g s with %g carried into the step (allowed: finite, set at or "
                     "before the time %g s)", FMU_REAL_INFO[FMU_REAL_INPUTS[k]].name, p->since, p->carried, s->time);
            return 0;
        }
    }
    if (((s->state == ST_STEP || s->state == ST_TERMINATED) && !s->initialized) ||
        (s->state == ST_INSTANTIATED && s->initialized)) {
        snprintf(msg, size, "state '%s' with initialized = %d", state_name(s->state), s->initialized);
        return 0;
    }
    if (!model) {
        if (s->steps != 0 || s->time != s->start_time || total != 0) {
            snprintf(msg, size, "a state with no model has steps = %lld, time %g s (start %g s), %lu values",
                     s->steps, s->time, s->start_time, (unsigned long)total);
            return 0;
        }
        return 1;
    }
    dt = model_step_size(model);
    if (s->steps != grid_steps(s->start_time, s->time, dt)) {
        snprintf(msg, size, "steps = %lld does not match time %.17g s on the grid start %.17g s + m %.9g s", s->steps,
                 s->time, s->start_time, dt);
        return 0;
    }
    /* doStep reaches stopTime to within the time_tolerance of the time before its step */
    tolerance = time_tolerance(s->start_time, s->stop_time, dt);
    if (s->stop_time_defined && !(s->time <= s->stop_time + tolerance)) {
        snprintf(msg, size, "time %.17g s is past stopTime = %.17g s", s->time, s->stop_time);
        return 0;
    }
    for (i = 0; i < total; i++) {
        if (!isfinite(values[i])) {
            snprintf(msg, size, "model state value %lu = %g (allowed: a finite number)", (unsigned long)i, values[i]);
            return 0;
        }
    }
    return 1;
}

/* The model the parameters of a deserialized state build (with the resources in resource_dir),
 * if it has one: *model is NULL when the state has none. 0 when its array lengths fit that
 * model, else 1 with msg. */
static int state_model(const Snapshot *s, const char *resource_dir, const size_t lengths[MODEL_STATE_ARRAYS],
                       Model **model, char *msg, size_t size) {
    double *arrays[MODEL_STATE_ARRAYS];
    size_t built[MODEL_STATE_ARRAYS];
    ModelValues v;
    char why[MODEL_TEXT];
    int k;
    *model = NULL;
    if (!s->initialized) return 0;
    v.reals = v.means = s->reals;
    v.integers = s->integers;
    v.booleans = s->booleans;
    v.time = s->start_time;
    *model = model_new(&v, resource_dir, why, sizeof why);
    if (!*model) {
        snprintf(msg, size, "its parameters build no model: %s", why);
        return 1;
    }
    model_state(*model, arrays, built);
    for (k = 0; k < MODEL_STATE_ARRAYS; k++) {
        if (built[k] != lengths[k]) {
            snprintf(msg, size, "model state array %d has %lu values; the grid of its parameters has %lu", k,
                     (unsigned long)lengths[k], (unsigned long)built[k]);
            return 1;
        }
    }
    return 0;
}

static SlStatus sl_state_deserialize(Slave *s, const char *function, const unsigned char *bytes, size_t size,
                                     SlaveState **state) {
    Codec c = {NULL, NULL, 0, 0, 0};
    StateHeader h;
    Snapshot body;
    SlaveState *copy;
    Model *model = NULL;
    unsigned long long stored_lengths[MODEL_STATE_ARRAYS], checksum;
    size_t lengths[MODEL_STATE_ARRAYS], total = 0;
    char msg[LONG_TEXT];
    int k;
    if (sl_bad_pointer(s, function, "serializedState", bytes, 1) || sl_bad_pointer(s, function, "FMUstate", state, 1))
        return SL_ERROR;
    memset(&h, 0, sizeof h);
    memset(&body, 0, sizeof body);
    c.in = bytes;
    c.size = size;
    header_fields(&c, &h);
    if (c.short_read || h.magic != STATE_MAGIC) {
        LOG_ERROR(s, "%s: the %lu bytes are not a serialized " FMU_MODEL_IDENTIFIER " state", function,
                  (unsigned long)size);
        return SL_ERROR;
    }
    if (h.size != size) {
        LOG_ERROR(s, "%s: the state is %lu bytes long, but its header says %llu (truncated or extended)", function,
                  (unsigned long)size, h.size);
        return SL_ERROR;
    }
    memcpy(&checksum, bytes + size - sizeof checksum, sizeof checksum); /* size >= the header, which is longer */
    if (checksum != fnv1a(bytes, size - sizeof checksum)) {
        LOG_ERROR(s, "%s: the state's checksum does not match its bytes: they are corrupted", function);
        return SL_ERROR;
    }
    if (h.version != STATE_VERSION || memcmp(h.fingerprint, FMU_STATE_FINGERPRINT, FINGERPRINT_BYTES) != 0) {
        for (k = 0; k < (int)FINGERPRINT_BYTES; k++) /* shown as text: hex digits, '?' for anything else */
            if (!strchr("0123456789abcdef", h.fingerprint[k]) || !h.fingerprint[k]) h.fingerprint[k] = '?';
        LOG_ERROR(s, "%s: the state is of another " FMU_MODEL_IDENTIFIER " build (format %u, model %s; this FMU: "
                  "format %u, model %s)", function, h.version, h.fingerprint, STATE_VERSION, FMU_STATE_FINGERPRINT);
        return SL_ERROR;
    }
    c.size = size - sizeof checksum;
    body_fields(&c, &body, stored_lengths);
    for (k = 0; k < MODEL_STATE_ARRAYS && !c.short_read; k++) {
        /* each length is checked against the bytes left before it joins a sum that could overflow */
        if (stored_lengths[k] > (c.size - c.at) / sizeof(double) - total) {
            c.short_read = 1;
            break;
        }
        lengths[k] = (size_t)stored_lengths[k];
        total += lengths[k];
    }
    if (c.short_read || c.at + total * sizeof(double) != c.size) {
        LOG_ERROR(s, "%s: the state's fields do not fill its %lu bytes", function, (unsigned long)size);
        return SL_ERROR;
    }
    copy = new_state(lengths);
    if (!copy) {
        LOG_ERROR(s, "%s: out of memory", function);
        return SL_ERROR;
    }
    copy->s = body;
    if (total > 0) memcpy(copy->values, bytes + c.at, total * sizeof(double));
    if (state_model(&copy->s, s->resource_dir, copy->lengths, &model, msg, sizeof msg) ||
        !state_fields_valid(&copy->s, model, copy->lengths, copy->values, msg, sizeof msg)) {
        model_free(model);
        sl_state_free(copy);
        LOG_ERROR(s, "%s: invalid state: %s", function, msg);
        return SL_ERROR;
    }
    model_free(model);
    sl_state_free(*state);
    *state = copy;
    return SL_OK;
}
