/* Coulomb side friction of the interior nodes (part of model.c's translation unit; paper
 * section 7.1, eqs. 44-45; docs/model.md, "Side friction").
 *
 * After the transport, damping and end conditions of a step, every node gets the Coulomb
 * impulse of its wall contact, implicit in the new velocity (coulomb): it sticks (exactly
 * at rest) when the force that stops it lies in the static disk, and slides otherwise. The
 * normal force follows the node's axial force of the step (which the impulse leaves alone),
 * the coefficient its sliding speed before the impulse; a motion the wall holds keeps its
 * force (hold_still). The lumped bodies at the ends and junctions are in bodies.c. */

/* 1 for x > 0 (and +0), 0 for x < 0 (and -0): a select the compiler vectorizes (it does not
 * if-convert the conditional expressions of the contact loop). */
static inline double step_up(double x) { return signbit(x) ? 0.0 : 1.0; }

/* 1/fmu_sqrt(x) for x >= 0 to 3.2e-11 relative (three Newton steps from the bit-level first
 * guess, whose error is at most 3.4 %); 1e150 for x = 0. It is sqrt and a division without
 * either: the C library's sqrt may set errno, and a loop that calls it does not vectorize
 * unless the compiler is told it need not (-fno-math-errno). The wall force it scales is
 * then right to 3e-11, and the energy the contact removes is booked from the velocities it
 * leaves, so the balance is exact whatever that error. */
static inline double inverse_sqrt(double x) {
    const double half = 0.5 * (x + 1e-300); /* the floor keeps 0 finite: 1/fmu_sqrt(1e-300) = 1e150 */
    uint64_t bits;
    double y, floored = x + 1e-300;
    memcpy(&bits, &floored, sizeof bits);
    bits = 0x5FE6EB50C7B537A9ULL - (bits >> 1);
    memcpy(&y, &bits, sizeof y);
    y *= 1.5 - half * y * y;
    y *= 1.5 - half * y * y;
    return y * (1.5 - half * y * y);
}

/* The implicit Coulomb step of a wall contact (eqs. 44-45): its velocity u = (u1, u2) =
 * (v, r_o Omega) after the step's other terms, mobilities a1, a2 (the change of u1, u2 per
 * unit of wall force: dt over mass, r_o^2 dt over inertia) and the static disk's radius
 * cap = mu F_N. The contact sticks (both factors 0) when the force that stops it,
 * (-u1/a1, -u2/a2), lies in the disk, exactly as the backward Euler inclusion; otherwise the
 * wall force cap, opposite the trial velocity, slows it: u_i (1 - cap a_i/|u|). The trial
 * velocity's direction is the new one's to first order in dt (they agree when a1 = a2); a
 * component that this would reverse stops instead (near the stop of an anisotropic
 * contact), which keeps the force in the disk and the work negative. Branch free, so that
 * the loops that call it vectorize. Writes the factors of u1 and u2. */
static inline void coulomb(double cap, double a1, double a2, double u1, double u2, double *f1, double *f2,
                           double *held1, double *held2) {
    const double b1 = cap * a1, b2 = cap * a2, q1 = u1 * u1, q2 = u2 * u2, inverse = inverse_sqrt(q1 + q2);
    const double g1 = 1 - b1 * inverse, g2 = 1 - b2 * inverse; /* finite: 1/|u| is at most 1e150 */
    const double excess = (q1 - b1 * b1) * (a2 * a2) + q2 * (a1 * a1); /* > 0: it slides */
    const double slides = step_up(excess);
    *f1 = slides * 0.5 * (g1 + fmu_fabs(g1)); /* max(g1, 0) */
    *f2 = slides * 0.5 * (g2 + fmu_fabs(g2));
    *held1 = 1 - slides * step_up(g1);
    *held2 = 1 - slides * step_up(g2);
}

/* The friction coefficient of a contact sliding at (v, r_o Omega): static at and below v_c
 * (eq. 44); computed as step_up selects, so that the contact loop vectorizes. */
static inline double coefficient(const DsGrid *g, double v, double rim) {
    double band = step_up(g->static_speed2 - (v * v + rim * rim));
    return g->mu_static * band + g->mu_kinetic * (1 - band);
}

/* F_N at node j (N/m) when the shifted force there is wt. */
static inline double contact_force(const DsGrid *g, int j, double wt) {
    return fmu_fabs(g->contact_base[j] + wt * g->curvature[j]);
}

/* The wall impulse on the interior nodes of section i that can touch the wall (paper 7.1;
 * with torsion the coupled law of 7.2, without it u = v). The coefficient and the normal
 * force come from the node's trial state, after the step's transport and damping (the
 * impulse does not change the force). Per unit length the mobilities are dt/(A rho) and
 * r_o^2 dt/(rho J). The kinetic energy removed goes into Fn; `held` marks the motions the
 * wall holds still (1 axial, 2 rotary), for hold_still; returns a number that is 0 only if
 * it holds none. Inlined with a constant `torsion`: one vectorized loop per case. */
static inline int contact_nodes(const DsGrid *g, int i, const int torsion, const double *restrict F,
                                double *restrict P, double *restrict M, double *restrict Pt, double *restrict Mt,
                                double *restrict Fn, double *restrict held) {
    const double *restrict base = g->contact_base, *restrict curvature = g->curvature;
    const double half_z = 0.5 * g->impedance[i], a1 = g->dt / g->mass_per_length[i];
    const double r = torsion ? g->radius[i] : 0, a2 = torsion ? r * r * g->dt / g->inertia_per_length[i] : a1;
    const double half_m = 0.5 * g->mass_per_length[i] * g->dx[i];
    const double half_i = torsion ? 0.5 * g->inertia_per_length[i] * g->dx[i] : 0;
    int j, holds = 0;
    for (j = g->contact_first[i]; j < g->contact_end[i]; j++) {
        double v = 0.5 * (P[j] + M[j]), om = torsion ? 0.5 * (Pt[j] + Mt[j]) : 0, f1, f2, h1, h2;
        double cap = coefficient(g, v, r * om) * fmu_fabs(base[j] + half_z * (P[j] - M[j]) * curvature[j]);
        double v_new, om_new;
        coulomb(cap, a1, a2, v, r * om, &f1, &f2, &h1, &h2);
        v_new = f1 * v;
        P[j] += v_new - v;
        M[j] += v_new - v;
        Fn[j] = F[j] + half_m * (v * v - v_new * v_new);
        held[j] = h1 + (torsion ? 2 * h2 : 0);
        holds += (int)held[j];
        if (torsion) {
            om_new = f2 * om;
            Pt[j] += om_new - om;
            Mt[j] += om_new - om;
            Fn[j] += half_i * (om * om - om_new * om_new);
        }
    }
    return holds;
}

/* A motion the wall holds still keeps its force: w_t = -A E v_x with v = 0 at the node,
 * w_new = w_old + Z (1 - kap) (v_a - v_b) / 2 from the velocities at the feet of its
 * characteristics (the same for tau). The transport alone averages the forces of the
 * neighbours instead, a diffusion that would let a held load creep through a stuck zone.
 * Node j's invariants P, M of the motion (old and new), its section's cfl, kap, Z and
 * stiffness A E or G J (per length of the cell dx); returns the strain energy this removes. */
static double hold_force(int j, const double *Po, const double *Mo, double lam, double kap, double Z, double stiffness,
                         double dx, double *P, double *M) {
    double va = 0.5 * (foot(lam, Po[j], Po[j - 1]) + foot(lam, Mo[j], Mo[j - 1]));
    double vb = 0.5 * (foot(lam, Po[j], Po[j + 1]) + foot(lam, Mo[j], Mo[j + 1]));
    double w = 0.5 * Z * (P[j] - M[j]), held = 0.5 * Z * (Po[j] - Mo[j]) + 0.5 * Z * (1 - kap) * (va - vb);
    P[j] = held / Z;
    M[j] = -held / Z;
    return 0.5 * dx / stiffness * (w * w - held * held);
}

/* The held motions of the interior nodes (marked by contact_nodes) keep their forces and
 * torques; holds[i] is 0 where section i holds none. */
static void hold_still(const DsGrid *g, const DsState *old, DsState *new, const int holds[DS_MAX_SECTIONS]) {
    int i, j;
    for (i = 0; i < g->n_sections; i++) {
        const double dx = g->dx[i];
        for (j = g->contact_first[i]; holds[i] && j < g->contact_end[i]; j++) {
            int mark;
            if (g->held[j] == 0) continue;
            mark = (int)g->held[j];
            if (mark & 1)
                new->F[j] += hold_force(j, old->P, old->M, g->cfl[i], g->kappa[i], g->impedance[i],
                                        g->axial_stiffness[i], dx, new->P, new->M);
            if ((mark & 2) && g->torsion)
                new->F[j] += hold_force(j, old->Pt, old->Mt, g->t_cfl[i], g->t_kappa[i], g->t_impedance[i],
                                        g->torsional_stiffness[i], dx, new->Pt, new->Mt);
        }
    }
}

/* The wall impulse on the interior nodes of every section; writes which sections hold a node. */
WIDE_VECTORS static void interior_friction(const DsGrid *g, const DsState *old, DsState *new,
                                           int holds[DS_MAX_SECTIONS]) {
    int i;
    for (i = 0; i < g->n_sections; i++) {
        if (g->torsion) holds[i] = contact_nodes(g, i, 1, old->F, new->P, new->M, new->Pt, new->Mt, new->F, g->held);
        else holds[i] = contact_nodes(g, i, 0, old->F, new->P, new->M, NULL, NULL, new->F, g->held);
    }
}
