/* The observer's resource file resources/observer.bin (its format:
 * fmu_models/observer/resource.py): read, checked (size, CRC-32, every field in range) and
 * decoded into an ObserverTable. Part of model.c's translation unit. */

/* The online rock tracker's part of the resource (see resource.py): absent when on is 0. */
typedef struct {
    int on, window;                   /* the least-squares window, samples */
    double mass, radius, zeta, omega; /* Mb (kg), a (m), zeta, omega (rad/s) */
    double noise[2];                  /* per-sample noise share of the sums (x psi, x^2) */
    double sos[2 * 6];                /* the band-pass: high-pass, then low-pass section */
} TrackerTable;

/* Everything the resource holds (see resource.py), and per (output, input) channel pair the
 * range [first, last) of its weights that are not zero, so the dot product skips the rest. */
typedef struct {
    int channels, window, delay, sections;
    double dt, gravity, cutoff, latency;
    double *sos;     /* sections x 6: b0 b1 b2 a0 a1 a2 */
    double *zi;      /* sections x 2 */
    double *weights; /* channels x channels x window, the window's oldest sample first */
    int first[OB_MAX_CHANNELS][OB_MAX_CHANNELS], last[OB_MAX_CHANNELS][OB_MAX_CHANNELS];
    TrackerTable tracker;
} ObserverTable;

#define RESOURCE_HEAD 56  /* magic 8, four 32-bit integers, four doubles */
#define TRACKER_BYTES 152 /* two 32-bit integers, 6 + 12 doubles */

static unsigned long crc32_of(const unsigned char *p, size_t n) {
    unsigned long crc = 0xFFFFFFFFul;
    size_t i;
    int k;
    for (i = 0; i < n; i++) {
        crc ^= p[i];
        for (k = 0; k < 8; k++) crc = (crc >> 1) ^ (0xEDB88320ul & (0ul - (crc & 1ul)));
    }
    return crc ^ 0xFFFFFFFFul;
}

static unsigned long u32_at(const unsigned char *p) {
    return (unsigned long)p[0] | (unsigned long)p[1] << 8 | (unsigned long)p[2] << 16 | (unsigned long)p[3] << 24;
}

static double f64_at(const unsigned char *p) {
    unsigned long long bits = 0;
    double value;
    int k;
    for (k = 7; k >= 0; k--) bits = bits << 8 | p[k];
    memcpy(&value, &bits, sizeof value);
    return value;
}

static void table_free(ObserverTable *t) {
    free(t->sos);
    free(t->zi);
    free(t->weights);
    t->sos = t->zi = t->weights = NULL;
}

/* The whole file at path into *bytes (malloc'd), its size in *n. 0 on success, else 1 with msg. */
static int read_file(const char *path, unsigned char **bytes, size_t *n, char *msg, size_t size) {
    FILE *f = fopen(path, "rb");
    long length;
    *bytes = NULL;
    if (!f) {
        snprintf(msg, size, "resource %.600s: cannot be opened (is the FMU's resources/ unpacked?)", path);
        return 1;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (length = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        fclose(f);
        snprintf(msg, size, "resource %.600s: cannot be read", path);
        return 1;
    }
    *n = (size_t)length;
    *bytes = (unsigned char *)malloc(*n > 0 ? *n : 1);
    if (!*bytes || fread(*bytes, 1, *n, f) != *n) {
        fclose(f);
        free(*bytes);
        *bytes = NULL;
        snprintf(msg, size, "resource %.600s: cannot be read (%lu bytes)", path, (unsigned long)*n);
        return 1;
    }
    fclose(f);
    return 0;
}

static double *doubles_at(const unsigned char *p, size_t count) {
    double *out = (double *)malloc((count > 0 ? count : 1) * sizeof(double));
    size_t k;
    if (!out) return NULL;
    for (k = 0; k < count; k++) out[k] = f64_at(p + 8 * k);
    return out;
}

static int all_finite(const double *x, size_t n) {
    size_t k;
    for (k = 0; k < n; k++)
        if (!isfinite(x[k])) return 0;
    return 1;
}

/* The nonzero range of each channel pair's weights. */
static void trim_weights(ObserverTable *t) {
    int i, j;
    for (i = 0; i < t->channels; i++)
        for (j = 0; j < t->channels; j++) {
            const double *w = t->weights + ((size_t)i * t->channels + j) * t->window;
            int first = 0, last = t->window;
            while (first < last && w[first] == 0) first++;
            while (last > first && w[last - 1] == 0) last--;
            t->first[i][j] = first;
            t->last[i][j] = last;
        }
}

/* The tracker's part (its size checked). 0 on success, else 1 with msg. */
static int tracker_decode(TrackerTable *k, const unsigned char *b, const char *path, char *msg, size_t size) {
    unsigned long on = u32_at(b), window;
    int i;
    memset(k, 0, sizeof *k);
    if (on == 0) return 0;
    window = u32_at(b + 4);
    k->on = 1, k->window = (int)window;
    k->mass = f64_at(b + 8), k->radius = f64_at(b + 16), k->zeta = f64_at(b + 24), k->omega = f64_at(b + 32);
    k->noise[0] = f64_at(b + 40), k->noise[1] = f64_at(b + 48);
    for (i = 0; i < 12; i++) k->sos[i] = f64_at(b + 56 + 8 * i);
    if (on != 1 || window < 2 || window > OB_MAX_TRACKER_WINDOW || !(k->mass > 0) || !isfinite(k->mass) ||
        !(k->radius > 0) || !isfinite(k->radius) || !isfinite(k->zeta) || !(k->omega > 0) || !isfinite(k->omega) ||
        !all_finite(k->noise, 2) || !all_finite(k->sos, 12)) {
        snprintf(msg, size, "resource %.600s: rock tracker = %lu, window = %lu samples, mass = %g kg, radius = %g m, "
                 "zeta = %g, omega = %g rad/s (allowed: tracker 0 or 1, window 2 to %d, mass, radius, omega > 0, "
                 "all finite)", path, on, window, k->mass, k->radius, k->zeta, k->omega, OB_MAX_TRACKER_WINDOW);
        return 1;
    }
    return 0;
}

/* The low-pass and the latency of a decoded table: sections exactly when a cut-off is given; each section
 * normalized (a0 = 1, as sos_step takes it); the sections passing a constant with gain 1 to 1e-6 (the Python
 * builder's check, estimators.reconstruction.filtering.butterworth); the latency at least the FIR's advance,
 * delay dt, and equal to it without a low-pass (to 1e-9 of it). 0 if so, else 1 with msg. */
static int filter_check(const ObserverTable *t, const char *path, char *msg, size_t size) {
    double gain = 1, advance = t->delay * t->dt;
    int k;
    if ((t->sections > 0) != (t->cutoff > 0)) {
        snprintf(msg, size, "resource %.600s: %d low-pass sections with cutoff = %g Hz (allowed: sections exactly "
                 "when cutoff > 0)", path, t->sections, t->cutoff);
        return 1;
    }
    for (k = 0; k < t->sections; k++) {
        const double *c = t->sos + 6 * k;
        if (c[3] != 1) {
            snprintf(msg, size, "resource %.600s: low-pass section %d has a0 = %.17g (allowed: 1, normalized)", path,
                     k + 1, c[3]);
            return 1;
        }
        gain *= (c[0] + c[1] + c[2]) / (c[3] + c[4] + c[5]);
    }
    if (!(gain - 1 <= 1e-6 && 1 - gain <= 1e-6)) {
        snprintf(msg, size, "resource %.600s: the low-pass passes a constant with gain %.17g (allowed: 1 to 1e-6; "
                 "cutoff = %g Hz is too low for sample_interval = %g s)", path, gain, t->cutoff, t->dt);
        return 1;
    }
    if (!(t->latency >= advance * (1 - 1e-9)) || (t->sections == 0 && !(t->latency <= advance * (1 + 1e-9)))) {
        snprintf(msg, size, "resource %.600s: latency = %.17g s (allowed: delay sample_interval = %.17g s, plus the "
                 "low-pass's group delay when it has one)", path, t->latency, advance);
        return 1;
    }
    return 0;
}

/* Decode the checked bytes of the resource. 0 on success, else 1 with msg (naming the field). */
static int table_decode(ObserverTable *t, const unsigned char *b, size_t n, const char *path, char *msg,
                        size_t size) {
    unsigned long channels, window, delay, sections;
    size_t expected, weights, rock;
    if (n < RESOURCE_HEAD + 4) {
        snprintf(msg, size, "resource %.600s: %lu bytes, shorter than its header (%d)", path, (unsigned long)n,
                 RESOURCE_HEAD + 4);
        return 1;
    }
    if (crc32_of(b, n - 4) != u32_at(b + n - 4)) {
        snprintf(msg, size, "resource %.600s: checksum mismatch (CRC-32 %08lx, stored %08lx): the file is corrupt", path,
                 crc32_of(b, n - 4), u32_at(b + n - 4));
        return 1;
    }
    if (memcmp(b, OB_RESOURCE_MAGIC, 8) != 0) {
        snprintf(msg, size, "resource %.600s: not an observer table of this version (magic)", path);
        return 1;
    }
    channels = u32_at(b + 8), window = u32_at(b + 12), delay = u32_at(b + 16), sections = u32_at(b + 20);
    if ((channels != 2 && channels != OB_MAX_CHANNELS) || delay > OB_MAX_DELAY || window != 2 * delay + 1 ||
        sections > OB_MAX_LOWPASS_SECTIONS) {
        snprintf(msg, size, "resource %.600s: channels = %lu, window = %lu, delay = %lu, sections = %lu (allowed: "
                 "channels 2 or %d, delay 0 to %d, window 2 delay + 1, sections 0 to %d)", path, channels, window,
                 delay, sections, OB_MAX_CHANNELS, OB_MAX_DELAY, OB_MAX_LOWPASS_SECTIONS);
        return 1;
    }
    weights = (size_t)channels * channels * window;
    rock = RESOURCE_HEAD + 8 * (8 * sections + weights); /* where the tracker's part starts */
    expected = rock + 4 + 4;
    if (n >= expected && u32_at(b + rock) == 1) expected = rock + TRACKER_BYTES + 4;
    if (n != expected) {
        snprintf(msg, size, "resource %.600s: %lu bytes, expected %lu for its header", path, (unsigned long)n,
                 (unsigned long)expected);
        return 1;
    }
    t->channels = (int)channels, t->window = (int)window, t->delay = (int)delay, t->sections = (int)sections;
    t->dt = f64_at(b + 24), t->gravity = f64_at(b + 32), t->cutoff = f64_at(b + 40), t->latency = f64_at(b + 48);
    if (!(t->dt > 0) || !isfinite(t->dt) || !isfinite(t->gravity) || !(t->cutoff >= 0) || !isfinite(t->cutoff) ||
        !(t->latency >= 0) || !isfinite(t->latency)) {
        snprintf(msg, size, "resource %.600s: sample_interval = %g s, gravity = %g N, cutoff = %g Hz, latency = %g s "
                 "(allowed: finite, sample_interval > 0, cutoff and latency >= 0)", path, t->dt, t->gravity,
                 t->cutoff, t->latency);
        return 1;
    }
    t->sos = doubles_at(b + RESOURCE_HEAD, 6 * sections);
    t->zi = doubles_at(b + RESOURCE_HEAD + 48 * sections, 2 * sections);
    t->weights = doubles_at(b + RESOURCE_HEAD + 64 * sections, weights);
    if (!t->sos || !t->zi || !t->weights) {
        table_free(t);
        snprintf(msg, size, "out of memory for the observer's table (%lu weights)", (unsigned long)weights);
        return 1;
    }
    if (!all_finite(t->sos, 6 * sections) || !all_finite(t->zi, 2 * sections) || !all_finite(t->weights, weights)) {
        table_free(t);
        snprintf(msg, size, "resource %.600s: a filter coefficient or a weight is not finite", path);
        return 1;
    }
    if (filter_check(t, path, msg, size)) {
        table_free(t);
        return 1;
    }
    if (tracker_decode(&t->tracker, b + rock, path, msg, size)) {
        table_free(t);
        return 1;
    }
    trim_weights(t);
    return 0;
}

/* Read resources/<OB_RESOURCE> of resource_dir into t. 0 on success, else 1 with msg. */
static int table_read(ObserverTable *t, const char *resource_dir, char *msg, size_t size) {
    char path[4096];
    unsigned char *bytes;
    size_t n;
    int failed;
    if (!resource_dir) {
        snprintf(msg, size, "no resource directory: the importer gave none, and the observer reads "
                 "resources/" OB_RESOURCE);
        return 1;
    }
    if ((size_t)snprintf(path, sizeof path, "%s/%s", resource_dir, OB_RESOURCE) >= sizeof path) {
        snprintf(msg, size, "resource directory path too long (%lu characters)", (unsigned long)strlen(resource_dir));
        return 1;
    }
    if (read_file(path, &bytes, &n, msg, size)) return 1;
    failed = table_decode(t, bytes, n, path, msg, size);
    free(bytes);
    return failed;
}
