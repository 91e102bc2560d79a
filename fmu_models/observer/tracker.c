/* Algorithm 2 online inside the observer (paper section 5.1.2; the same operations, in the same
 * order, as Python's estimators.direct.OnlineDirectEstimator.update): eps from the bit balance
 * (37) by least squares over a sliding window of the streamed bit estimates. Part of model.c's
 * translation unit.
 *
 * Per valid estimate (w(L), v_b): the causal band-pass of both (a high-pass and a low-pass
 * section, started at rest on the first estimate, taken relative to it); the last three filtered
 * samples; one sample late, psi = Mb (v_{n+1} - v_{n-1}) / (2 dt) - w_n (38) and the regressor
 * x = -a zeta v_n / omega; the running sums of x psi and x^2 over the last N samples (a ring of the
 * products, the sums recomputed exactly once per window), less the noise's share n R; eps =
 * sum(x psi) / sum(x^2) once the window is half full and the noise under half the regressor's
 * power, else not ready. */

/* The tracker's scalar state: the samples taken, the band-pass started, its origin (force,
 * velocity), the recent filtered samples held, the last three (force, velocity) oldest first, the
 * two sums, the band-pass's state (2 sections x 2 channels x 2), the estimate and whether ready. */
enum {
    TR_COUNT,
    TR_STARTED,
    TR_ORIGIN,
    TR_RECENT_N = TR_ORIGIN + 2,
    TR_RECENT,
    TR_SUMS = TR_RECENT + 6,
    TR_FILTER = TR_SUMS + 2,
    TR_ESTIMATE = TR_FILTER + 8,
    TR_READY,
    TR_STATE
};

/* The products (x psi, x^2) the ring holds over the window, the one at slot replaced by p. */
static void ring_sums(const double *ring, int n, int slot, const double p[2], double sums[2]) {
    int k;
    sums[0] = sums[1] = 0;
    for (k = 0; k < n; k++) {
        sums[0] += k == slot ? p[0] : ring[2 * k];
        sums[1] += k == slot ? p[1] : ring[2 * k + 1];
    }
}

/* One streamed estimate into the state st (TR_STATE doubles); the ring (window x 2) is written only
 * with `commit` (else st is a scratch copy and the ring is read). */
static void tracker_update(const TrackerTable *k, double dt, double *st, double *ring, double force, double velocity,
                           int commit) {
    double f[2];
    int c, s;
    if (st[TR_STARTED] == 0) {
        memset(st + TR_FILTER, 0, 8 * sizeof(double));
        st[TR_ORIGIN] = force, st[TR_ORIGIN + 1] = velocity;
        st[TR_STARTED] = 1;
    }
    f[0] = force - st[TR_ORIGIN], f[1] = velocity - st[TR_ORIGIN + 1];
    for (c = 0; c < 2; c++)
        for (s = 0; s < 2; s++) f[c] = sos_step(k->sos + 6 * s, st + TR_FILTER + 4 * s + 2 * c, f[c]);
    if (st[TR_RECENT_N] < 3) {
        int n = (int)st[TR_RECENT_N] >= 0 ? (int)st[TR_RECENT_N] : 0;
        st[TR_RECENT + 2 * n] = f[0], st[TR_RECENT + 2 * n + 1] = f[1];
        st[TR_RECENT_N] = n + 1;
    } else {
        memmove(st + TR_RECENT, st + TR_RECENT + 2, 4 * sizeof(double));
        st[TR_RECENT + 4] = f[0], st[TR_RECENT + 5] = f[1];
    }
    if (st[TR_RECENT_N] == 3) {
        double v0 = st[TR_RECENT + 1], w1 = st[TR_RECENT + 2], v1 = st[TR_RECENT + 3], v2 = st[TR_RECENT + 5];
        double psi = k->mass * (v2 - v0) / (2.0 * dt) - w1, x = -k->radius * k->zeta * v1 / k->omega;
        double p[2], count = st[TR_COUNT], samples, numerator, denominator;
        int slot = state_index(count - k->window * (double)(long long)(count / k->window), k->window);
        p[0] = x * psi, p[1] = x * x;
        st[TR_SUMS] = st[TR_SUMS] + (p[0] - ring[2 * slot]);
        st[TR_SUMS + 1] = st[TR_SUMS + 1] + (p[1] - ring[2 * slot + 1]);
        if (commit) ring[2 * slot] = p[0], ring[2 * slot + 1] = p[1];
        st[TR_COUNT] = count = count + 1;
        if (slot == k->window - 1) ring_sums(ring, k->window, slot, p, st + TR_SUMS); /* exact once per window */
        samples = count < k->window ? count : k->window;
        numerator = st[TR_SUMS] - samples * k->noise[0];
        denominator = st[TR_SUMS + 1] - samples * k->noise[1];
        st[TR_READY] = 2 * samples >= k->window && denominator > 0.5 * st[TR_SUMS + 1];
        st[TR_ESTIMATE] = st[TR_READY] != 0 ? numerator / denominator : 0;
    }
}
