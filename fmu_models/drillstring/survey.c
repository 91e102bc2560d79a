/* Survey (part of model.c's translation unit): the well's inclination theta(x) along the
 * measured depth x, linear between the survey points and constant outside them, its slope
 * theta'(x), and the integral I(x) = int_0^x cos(theta) that gives the buoyed weight W_g of
 * the string above x exactly (docs/model.md, "The string": h of eq. 4). */

typedef struct {
    int n;
    const double *md;
    const double *inclination;
} Survey;

static double segment_cos_integral(double s0, double s1, double t0, double t1, double s) {
    double b = (t1 - t0) / (s1 - s0);
    if (fmu_fabs(b) * (s - s0) < 1e-9) return (s - s0) * fmu_cos(t0 + 0.5 * b * (s - s0));
    return (fmu_sin(t0 + b * (s - s0)) - fmu_sin(t0)) / b;
}

static double survey_cos_integral(const Survey *sv, double x) {
    double total;
    int j;
    if (x <= sv->md[0]) return x * fmu_cos(sv->inclination[0]);
    total = sv->md[0] * fmu_cos(sv->inclination[0]);
    for (j = 1; j < sv->n; j++) {
        double end = x < sv->md[j] ? x : sv->md[j];
        total += segment_cos_integral(sv->md[j - 1], sv->md[j], sv->inclination[j - 1], sv->inclination[j], end);
        if (x <= sv->md[j]) return total;
    }
    return total + (x - sv->md[sv->n - 1]) * fmu_cos(sv->inclination[sv->n - 1]);
}

static double survey_inclination(const Survey *sv, double x) {
    int j;
    if (x <= sv->md[0]) return sv->inclination[0];
    for (j = 1; j < sv->n; j++) {
        if (x <= sv->md[j]) {
            double f = (x - sv->md[j - 1]) / (sv->md[j] - sv->md[j - 1]);
            return sv->inclination[j - 1] + f * (sv->inclination[j] - sv->inclination[j - 1]);
        }
    }
    return sv->inclination[sv->n - 1];
}
