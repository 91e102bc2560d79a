/* Coulomb side friction of the interior nodes (part of model.c's translation unit; paper
 * section 7.1, eqs. 44-45; docs/model.md, "Side friction").
 *
 * After the transport, damping and end conditions of a step, every node gets the Coulomb
 * impulse of its wall contact, implicit in the new velocity (coulomb): it sticks (exactly
 * at rest) when the force that stops it lies in the static disk, and slides otherwise. The
 * normal force follows the node's axial force of the step (which the impulse leaves alone),
 * the coefficient its sliding speed before the impulse; a motion the wall holds keeps its
 * force (hold_still). With torsion the rotation's impulse is applied on the torsional grid
 * and the axial one on the axial grid, each with the other motion (and the axial force)
 * interpolated linearly from the other grid, second order in the spacings. The lumped bodies
 * at the ends and junctions are in bodies.c. */

/* 1 for x >= 0, 0 for x < 0 (and NaN): a select the compiler vectorizes (signbit, an integer
 * test of the bits, stops the vectorization of the contact loops; no argument here is -0). */
static inline double step_up(double x) { return x >= 0 ? 1.0 : 0.0; }

/* |x| (-0 for -0), as a product with the sign that step_up selects: fmu_fabs is a conditional
 * expression, which the compiler does not if-convert in the contact loops. */
static inline double magnitude(double x) { return x * (2 * step_up(x) - 1); }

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
    *f1 = slides * 0.5 * (g1 + magnitude(g1)); /* max(g1, 0) */
    *f2 = slides * 0.5 * (g2 + magnitude(g2));
    *held1 = 1 - slides * step_up(g1);
    *held2 = 1 - slides * step_up(g2);
}

/* The friction coefficient of a contact sliding at (v, r_o Omega): static at and below v_c
 * (eq. 44); computed as step_up selects, so that the contact loop vectorizes. */
static inline double coefficient(const DsGrid *g, double v, double rim) {
    double band = step_up(g->static_speed2 - (v * v + rim * rim));
    return g->mu_static * band + g->mu_kinetic * (1 - band);
}

/* F_N (N/m) over the pieces of a cut node's cell (cell_pieces) when the shifted force there is wt; 0 at
 * a node whose cell is one piece. */
static double cut_normal(const CutCells *cut, int j, double wt) {
    const int s = cut->of_node[j] - 1;
    double sum = 0;
    int p;
    for (p = s < 0 ? 0 : cut->first[s]; s >= 0 && p < cut->first[s + 1]; p++)
        sum += cut->weight[p] * fmu_fabs(cut->base[p] + wt * cut->curvature[p]);
    return sum;
}

/* F_N at axial node j (N/m), the mean over its cell, when the shifted force there is wt. */
static inline double contact_force(const DsGrid *g, int j, double wt) {
    return fmu_fabs(g->contact_base[j] + wt * g->curvature[j]) + cut_normal(&g->cut, j, wt);
}

/* F_N at torsional node k (N/m), the mean over its cell, when the shifted force there is wt. */
static inline double t_contact_force(const DsGrid *g, int k, double wt) {
    return fmu_fabs(g->t_contact_base[k] + wt * g->t_curvature[k]) + cut_normal(&g->t_cut, k, wt);
}

/* A section's constants of the wall impulse of a node (per unit length): the mobilities a1 =
 * dt/(A rho) and a2 = r_o^2 dt/(rho J) (a1 without torsion), the contact radius r_o (0 without
 * torsion), Z/2 and the axial and rotary half masses A rho dx/2 and rho J dx_t/2 of its cells. */
typedef struct {
    double a1, a2, r, half_z, half_m, half_i;
} Mobility;

static inline Mobility mobility(const DsGrid *g, int i, const int torsion) {
    Mobility k;
    k.a1 = g->dt / g->mass_per_length[i];
    k.r = torsion ? g->radius[i] : 0;
    k.a2 = torsion ? k.r * k.r * g->dt / g->inertia_per_length[i] : k.a1;
    k.half_z = 0.5 * g->impedance[i];
    k.half_m = 0.5 * g->mass_per_length[i] * g->dx[i];
    k.half_i = torsion ? 0.5 * g->inertia_per_length[i] * g->t_dx[i] : 0;
    return k;
}

/* The wall impulse on the axial motion of one node with normal force `normal` (N/m) sliding at
 * (v, rim) (v from its trial invariants *P, *M, which it changes): the kinetic energy removed goes
 * into *Fn from F; returns 1 if the wall holds the axial motion still. */
static inline double axial_impulse(const DsGrid *g, const Mobility *k, double normal, double rim, double F, double *P,
                                   double *M, double *Fn) {
    double v = 0.5 * (*P + *M), f1, f2, h1, h2, v_new;
    coulomb(coefficient(g, v, rim) * normal, k->a1, k->a2, v, rim, &f1, &f2, &h1, &h2);
    v_new = f1 * v;
    *P += v_new - v;
    *M += v_new - v;
    *Fn = F + k->half_m * (v * v - v_new * v_new);
    return h1;
}

/* The wall impulse on the rotation of one torsional node with normal force `normal` (N/m) sliding at
 * (v, r_o Omega) (Omega from its trial invariants *Pt, *Mt, which it changes): the kinetic energy
 * removed goes into *Ftn from Ft; returns 1 if the wall holds the rotation still. */
static inline double rotary_impulse(const DsGrid *g, const Mobility *k, double normal, double v, double Ft,
                                    double *Pt, double *Mt, double *Ftn) {
    double om = 0.5 * (*Pt + *Mt), f1, f2, h1, h2, om_new;
    coulomb(coefficient(g, v, k->r * om) * normal, k->a1, k->a2, v, k->r * om, &f1, &f2, &h1, &h2);
    om_new = f2 * om;
    *Pt += om_new - om;
    *Mt += om_new - om;
    *Ftn = Ft + k->half_i * (om * om - om_new * om_new);
    return h2;
}

/* The wall impulse on the axial motion of the interior nodes of section i that can touch the
 * wall (paper 7.1; with torsion the coupled law of 7.2 at the sliding velocity (v, r_o Omega),
 * Omega interpolated from the torsional grid into g->omega_at; without it u = v). The
 * coefficient and the normal force come from the node's trial state, after the step's
 * transport and damping (the impulse does not change the force). The kinetic energy removed
 * goes into Fn; `held` marks the axial motions the wall holds still (1), for hold_still; returns
 * a number that is 0 only if it holds none. Inlined with a constant `torsion`: one vectorized
 * loop per case. The nodes of cut cells (contact_base and curvature 0 there) are cut_contacts'. */
static inline int axial_contacts(const DsGrid *g, int i, const int torsion, const double *restrict F,
                                 double *restrict P, double *restrict M, double *restrict Fn, double *restrict held) {
    const double *restrict base = g->contact_base, *restrict curvature = g->curvature;
    const double *restrict omega = g->omega_at;
    const Mobility k = mobility(g, i, torsion);
    double holds = 0; /* a double: an int sum of the doubles would stop the vectorization */
    int j;
    for (j = g->contact_first[i]; j < g->contact_end[i]; j++) {
        double normal = magnitude(base[j] + k.half_z * (P[j] - M[j]) * curvature[j]);
        held[j] = axial_impulse(g, &k, normal, torsion ? k.r * omega[j] : 0, F[j], &P[j], &M[j], &Fn[j]);
        holds += held[j];
    }
    return holds > 0;
}

/* The wall impulse on the rotation of the interior torsional nodes of section i: the coupled
 * law of 7.2 as in axial_contacts, with v and w~ (the normal force) interpolated linearly from
 * the axial grid's trial state into g->velocity_at and g->force_at (axial_at_torsional_nodes).
 * The kinetic energy removed goes into Ftn, `held` marks the rotations the wall holds still (2);
 * returns a number that is 0 only if it holds none. */
static inline int rotary_contacts(const DsGrid *g, int i, const double *restrict Ft, double *restrict Pt,
                                  double *restrict Mt, double *restrict Ftn, double *restrict held) {
    const double *restrict base = g->t_contact_base, *restrict curvature = g->t_curvature;
    const double *restrict velocity = g->velocity_at, *restrict force = g->force_at;
    const Mobility k = mobility(g, i, 1);
    double holds = 0;
    int j;
    for (j = g->t_first[i] + 1; j < g->t_first[i + 1] - 1; j++) {
        double normal = magnitude(base[j] + force[j] * curvature[j]);
        held[j] = 2 * rotary_impulse(g, &k, normal, velocity[j], Ft[j], &Pt[j], &Mt[j], &Ftn[j]);
        holds += held[j];
    }
    return holds > 0;
}

/* The wall impulse of the interior nodes whose cells the survey points cut, which axial_contacts and
 * rotary_contacts left alone: the same law with the normal force over the pieces of the cell
 * (cut_normal). Adds to holds[i] where it holds a node of section i. */
static void cut_contacts(const DsGrid *g, const DsState *old, DsState *new, int holds[DS_MAX_SECTIONS]) {
    int s;
    for (s = 0; s < g->cut.count; s++) {
        const int j = g->cut.node[s], i = g->cut.section[s];
        const Mobility k = mobility(g, i, g->torsion);
        double normal = cut_normal(&g->cut, j, k.half_z * (new->P[j] - new->M[j]));
        if (j == g->first[i] || j == g->first[i + 1] - 1) continue; /* an end: a body's (bodies.c) */
        g->held[j] = axial_impulse(g, &k, normal, g->torsion ? k.r * g->omega_at[j] : 0, old->F[j], &new->P[j],
                                   &new->M[j], &new->F[j]);
        holds[i] += g->held[j] != 0;
    }
    for (s = 0; g->torsion && s < g->t_cut.count; s++) {
        const int j = g->t_cut.node[s], i = g->t_cut.section[s];
        const Mobility k = mobility(g, i, 1);
        if (j == g->t_first[i] || j == g->t_first[i + 1] - 1) continue;
        g->t_held[j] = 2 * rotary_impulse(g, &k, cut_normal(&g->t_cut, j, g->force_at[j]), g->velocity_at[j],
                                          old->Ft[j], &new->Pt[j], &new->Mt[j], &new->Ft[j]);
        holds[i] += g->t_held[j] != 0;
    }
}

/* v and w~ of the axial trial state P, M interpolated linearly at every torsional node, into
 * g->velocity_at and g->force_at (the sliding velocity and normal force of the rotary contacts). */
WIDE_VECTORS static void axial_at_torsional_nodes(const DsGrid *g, const double *restrict P, const double *restrict M) {
    const int *restrict from = g->from_axial;
    const double *restrict weight = g->from_axial_weight;
    double *restrict velocity = g->velocity_at, *restrict force = g->force_at;
    int i, k;
    for (i = 0; i < g->n_sections; i++) {
        const double half_z = 0.5 * g->impedance[i];
        for (k = g->t_first[i]; k < g->t_first[i + 1]; k++) {
            const int j = from[k];
            const double w = weight[k], Pk = (1 - w) * P[j] + w * P[j + 1], Mk = (1 - w) * M[j] + w * M[j + 1];
            velocity[k] = 0.5 * (Pk + Mk);
            force[k] = half_z * (Pk - Mk);
        }
    }
}

/* Omega of the trial state interpolated linearly from the torsional nodes at every axial node,
 * into g->omega_at (the sliding velocity of the axial contacts). */
WIDE_VECTORS static void omega_at_axial_nodes(const DsGrid *g, const double *restrict Pt, const double *restrict Mt) {
    const int *restrict from = g->from_torsional;
    const double *restrict weight = g->from_torsional_weight;
    double *restrict omega = g->omega_at;
    int j;
    for (j = 0; j < g->n_nodes; j++) {
        const int k = from[j];
        const double w = weight[j];
        omega[j] = 0.5 * ((1 - w) * (Pt[k] + Mt[k]) + w * (Pt[k + 1] + Mt[k + 1]));
    }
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

/* The held motions of the interior nodes (marked by axial_contacts on the axial grid and by
 * rotary_contacts on the torsional grid) keep their forces and torques; holds[i] is 0 where
 * section i holds none. */
static void hold_still(const DsGrid *g, const DsState *old, DsState *new, const int holds[DS_MAX_SECTIONS]) {
    int i, j;
    for (i = 0; i < g->n_sections; i++) {
        for (j = g->contact_first[i]; holds[i] && j < g->contact_end[i]; j++)
            if (g->held[j] != 0)
                new->F[j] += hold_force(j, old->P, old->M, g->cfl[i], g->kappa[i], g->impedance[i],
                                        g->axial_stiffness[i], g->dx[i], new->P, new->M);
        for (j = g->t_first[i] + 1; holds[i] && g->torsion && j < g->t_first[i + 1] - 1; j++)
            if (g->t_held[j] != 0)
                new->Ft[j] += hold_force(j, old->Pt, old->Mt, g->t_cfl[i], g->t_kappa[i], g->t_impedance[i],
                                         g->torsional_stiffness[i], g->t_dx[i], new->Pt, new->Mt);
    }
}

/* The wall impulse on the interior nodes of every section, from the trial state of both grids
 * (each interpolated at the other's nodes first); writes which sections hold a node. */
WIDE_VECTORS static void interior_friction(const DsGrid *g, const DsState *old, DsState *new,
                                           int holds[DS_MAX_SECTIONS]) {
    int i;
    if (g->torsion) {
        omega_at_axial_nodes(g, new->Pt, new->Mt);
        axial_at_torsional_nodes(g, new->P, new->M);
    }
    for (i = 0; i < g->n_sections; i++) {
        if (g->torsion) {
            holds[i] = rotary_contacts(g, i, old->Ft, new->Pt, new->Mt, new->Ft, g->t_held);
            holds[i] += axial_contacts(g, i, 1, old->F, new->P, new->M, new->F, g->held);
        } else {
            holds[i] = axial_contacts(g, i, 0, old->F, new->P, new->M, new->F, g->held);
        }
    }
    cut_contacts(g, old, new, holds);
}
