/* Transport along the characteristics with the damping, axial and torsional alike (part of
 * model.c's translation unit; docs/model.md, "The string" and "How the FMU solves it").
 *
 * Along a characteristic, dP/dt = dM/dt = -k v (eqs. 3-4 without gravity, which the shift
 * w~ = w - W_g removes exactly). The damping is integrated by the trapezoidal rule between
 * the foot (old time) and the node (new time), which makes each node update a small linear
 * solve; at the top (6), the junctions (5) and the bit (7)-(8) the boundary condition
 * closes that solve exactly. Steady states are reproduced to round-off: with constant v
 * the trapezoid is exact and w~ is linear in each section. This file holds the interior
 * nodes and the junctions (5); the ends are in top.c and bit.c. */

/* Foot of the characteristic arriving at a node: the value a fraction cfl of a cell
 * upstream, linear between node `near` (the arrival node) and node `far`. */
static inline double foot(double cfl, double near, double far) { return cfl * far + (1 - cfl) * near; }

/* The foot of an interior node j by the quadratic through j and its two neighbours (Lax-Wendroff's
 * scheme along each characteristic): the linear foot minus cfl (1 - cfl) / 2 times the second
 * difference f[j - 1] - 2 f[j] + f[j + 1], i.e. the weights below on f[j], on the upstream neighbour
 * (the linear foot's other node) and on the downstream one. Second order, exact for a linear profile
 * and at cfl = 1 (weights 0, 1, 0), stable for 0 <= cfl <= 1. It reads the nodes the linear feet read,
 * j - 1 to j + 1, so a front still moves at most a cell a step, never ahead of the wave (an upwind
 * quadratic through j, j - 1, j - 2, Beam-Warming's, would let a precursor run ahead of it). The linear
 * foot alone diffuses as c dx cfl (1 - cfl) / 2: first order where 1 - cfl does not shrink with dx. */
typedef struct {
    double node, upstream, downstream;
} FootWeights;

static FootWeights foot_weights(double cfl) {
    const double second = 0.5 * cfl * (1 - cfl); /* the weight of the second difference */
    FootWeights w = {1 - cfl + 2 * second, cfl - second, -second};
    return w;
}

/* The linear foot's weights in the same form (none on the downstream neighbour). */
static FootWeights linear_weights(double cfl) {
    FootWeights w = {1 - cfl, cfl, 0};
    return w;
}

/* The foot by the weights w, its second difference less `kink`: the part of it that the wall's impulses
 * lumped at the nodes make (kinks). */
static inline double quadratic_foot(FootWeights w, double node, double upstream, double downstream, double kink) {
    return w.node * node + w.upstream * upstream + w.downstream * (downstream - kink);
}

/* What the wall's impulses lumped at the nodes make of the second differences of P and M at node j
 * (into *kink_P, *kink_M), from `wall`, their velocity changes in the last step (none where the wall held
 * the node: rotary_contacts), and 1 / cfl (docs/decisions.md, "The quadratic feet read the profile less
 * the wall's kinks"). An impulse
 * dv_j at node j after the transport makes P jump by dv_j / cfl from j - 1 to j, and M by as much from
 * j + 1 to j, in the steady state (the linear feet's: a lumped impulse is half a cell behind the invariants
 * that arrive at its node, bodies.c's half_cell_change): kinks of P and M, the second differences
 * (dv_{j+1} - dv_j) / cfl and (dv_{j-1} - dv_j) / cfl, which the quadratic feet would otherwise
 * interpolate as the profile's curvature. Without them the steady state of the linear feet is the
 * quadratic feet's too: its shifts dv / (2 cfl) at every node, which the outputs' view, the start and the
 * junctions' shares take into account, hold at the nodes of either feet. */
static inline void kinks(const double *restrict wall, double inv_cfl, int j, double *kink_P, double *kink_M) {
    *kink_P = (wall[j + 1] - wall[j]) * inv_cfl;
    *kink_M = (wall[j - 1] - wall[j]) * inv_cfl;
}

/* What the trapezoidal damping takes from an invariant, before -> after, in units of the
 * node's energy per (P^2 + M^2): the string's energy per length is (m/4) (P^2 + M^2), m = A rho
 * (axial) or rho J (torsion). */
static inline double damping_loss(double before, double after) { return (before - after) * (before + after); }

/* One interior node j from the invariants at the feet of its characteristics: Pa and va (P and v)
 * at the foot of the down-going one, Mb and vb at the up-going one's. The trapezoidal damping
 * P_new = Pa - kap (va + v), M_new = Mb - kap (vb + v), with v = (P_new + M_new) / 2, gives
 * v = (Pa + Mb - kap (va + vb)) / (2 (1 + kap)) (inv = 1 / (2 (1 + kap))); Dn = D + the energy the
 * damping took, kap (va + v)(Pa + P_new) + the same for M, times `energy` = kap m dx / 4. */
/* The energy the trapezoidal damping takes from a node's two characteristics: Pa -> p = Pa - kap sa along
 * the down-going one, Mb -> m = Mb - kap sb along the up-going one (sa, sb the sums of the velocities at
 * the foot and at the node), times `energy` = kap m dx / 4: energy (sa (Pa + p) + sb (Mb + m)), J. */
static inline double trapezoid_damping(double energy, double sa, double Pa, double p, double sb, double Mb, double m) {
    return energy * (sa * (Pa + p) + sb * (Mb + m));
}

static inline void interior_node(double kap, double inv, double energy, double Pa, double va, double Mb, double vb,
                                 double D, double *Pn, double *Mn, double *Dn) {
    double v = (Pa + Mb - kap * (va + vb)) * inv;
    double sa = va + v, sb = vb + v, p = Pa - kap * sa, m = Mb - kap * sb;
    *Pn = p;
    *Mn = m;
    *Dn = D + trapezoid_damping(energy, sa, Pa, p, sb, Mb, m);
}

/* One section's interior nodes a+1 .. e-1 on the axial grid (nodes a and e are closed by their end
 * conditions), with `energy` = kap m dx / 4 (interior_node): the feet linear (foot), exact at cfl = 1,
 * first-order upwind below (the paper's scheme; docs/decisions.md, "Linear feet on the axial grid"). */
WIDE_VECTORS static void step_interior_linear(double lam, double kap, double energy, int a, int e,
                                              const double *restrict P, const double *restrict M,
                                              const double *restrict D, double *restrict Pn, double *restrict Mn,
                                              double *restrict Dn) {
    const double inv = 1 / (2 * (1 + kap));
    int j;
    if (lam == 1) { /* exact transport: the feet are the neighbouring nodes */
        for (j = a + 1; j < e; j++)
            interior_node(kap, inv, energy, P[j - 1], 0.5 * (P[j - 1] + M[j - 1]), M[j + 1],
                          0.5 * (P[j + 1] + M[j + 1]), D[j], &Pn[j], &Mn[j], &Dn[j]);
        return;
    }
    for (j = a + 1; j < e; j++) {
        /* Down-going P from the foot between j-1 and j; up-going M from between j and j+1. */
        double Pa = foot(lam, P[j], P[j - 1]), va = 0.5 * (Pa + foot(lam, M[j], M[j - 1]));
        double Mb = foot(lam, M[j], M[j + 1]), vb = 0.5 * (foot(lam, P[j], P[j + 1]) + Mb);
        interior_node(kap, inv, energy, Pa, va, Mb, vb, D[j], &Pn[j], &Mn[j], &Dn[j]);
    }
}

/* Twice what a torsional node's velocities in a step are off the model's where cfl < 1 beyond what they are
 * at cfl = 1, rad/s, from `change` the node's wall change of the angular velocity in the last step (the
 * kinks' `wall`: 0 where the wall held the node) and 1 / cfl. After the wall's impulse a node turns at the
 * model's velocity plus half a cell's wall change, change / (2 cfl) (bodies.c's half_cell_change), its trial
 * velocity at the model's less change (1 - 1 / (2 cfl)): the trial velocity and the trapezoid (va + v) / 2 of
 * the feet's and the trial one are off by change (1 - cfl) / (2 cfl) more than at cfl = 1, where the
 * splitting is second order (docs/decisions.md, "The model's velocity where the Courant number is off 1").
 * Left in, the damping torque rho J k_t change (1 - cfl) / (2 cfl) per length and the axial friction's
 * sliding direction (friction.c's omega_at_nodes) are first order in dx where cfl does not tend to 1. Taken
 * off both va and vb it moves interior_node's kap (va + v) and kap (vb + v) by twice the trapezoid's error,
 * as they should, and off P + M the trial velocity by as much. */
static inline double courant_excess(double change, double inv_cfl) { return change * (inv_cfl - 1); }

/* Interior node j at cfl < 1: P and M at the down-going invariant's foot (between j - 1 and j) by the
 * weights `down`, at the up-going one's (between j and j + 1) by `up` (foot_weights or linear_weights),
 * each quadratic less the kinks of the wall's impulses (kinks: `wall` their velocity changes) and the
 * velocities at the feet less the courant_excess of the node's, if `kinked` (a constant where it is inlined):
 * where the wall changed none of j - 1 .. j + 1 both are 0, and the feet without them the same to the last
 * bit (x - 0 is x). */
static inline void interior_foot_node(FootWeights down, FootWeights up, double inv_lam, double kap, double inv,
                                      double energy, int j, const int kinked, const double *restrict wall,
                                      const double *restrict P, const double *restrict M, const double *restrict D,
                                      double *restrict Pn, double *restrict Mn, double *restrict Dn) {
    double kP = 0, kM = 0, excess = 0;
    if (kinked) {
        kinks(wall, inv_lam, j, &kP, &kM);
        excess = courant_excess(wall[j], inv_lam);
    }
    double Pa = quadratic_foot(down, P[j], P[j - 1], P[j + 1], kP);
    double va = 0.5 * (Pa + quadratic_foot(down, M[j], M[j - 1], M[j + 1], kM));
    double Mb = quadratic_foot(up, M[j], M[j + 1], M[j - 1], kM);
    double vb = 0.5 * (quadratic_foot(up, P[j], P[j + 1], P[j - 1], kP) + Mb);
    interior_node(kap, inv, energy, Pa, va - excess, Mb, vb - excess, D[j], &Pn[j], &Mn[j], &Dn[j]);
}

/* The nodes j0 <= j < j1 of a section by the quadratic feet on both sides (interior_foot_node), kinked or
 * not (a constant where it is inlined: one vector loop each). */
static inline void quadratic_nodes(FootWeights w, double inv_lam, double kap, double inv, double energy, int j0,
                                   int j1, const int kinked, const double *restrict wall, const double *restrict P,
                                   const double *restrict M, const double *restrict D, double *restrict Pn,
                                   double *restrict Mn, double *restrict Dn) {
    int j;
    for (j = j0; j < j1; j++) interior_foot_node(w, w, inv_lam, kap, inv, energy, j, kinked, wall, P, M, D, Pn, Mn, Dn);
}

/* c clamped to [lo, hi]. */
static inline int clamped(int c, int lo, int hi) { return c < lo ? lo : c > hi ? hi : c; }

/* One section's interior nodes a+1 .. e-1 on the torsional grid, with `energy` = kap m dx / 4
 * (interior_node) and `wall` the wall's velocity changes at the nodes in the last step (kinks; zeros
 * without friction), which are 0 but at the section's nodes that can touch the wall, touch_first <= j <
 * touch_end (friction.c; an empty range without friction): the feet read the kinks at those nodes and their
 * neighbours only. At cfl = 1 the feet are the neighbouring nodes (exact transport); below, the
 * quadratic feet of foot_weights, but where a quadratic would read an end node downstream of its foot (the
 * down-going foot of e - 1 reads e, the up-going one of a + 1 reads a): there the foot is linear, as at
 * the ends, so that the jump the end's own condition and wall impulse make between an end node and its
 * neighbour does not enter the section's interior against the waves. */
WIDE_VECTORS static void step_interior_quadratic(double lam, double kap, double energy, int a, int e,
                                                 int touch_first, int touch_end, const double *restrict wall,
                                                 const double *restrict P, const double *restrict M,
                                                 const double *restrict D, double *restrict Pn,
                                                 double *restrict Mn, double *restrict Dn) {
    const double inv = 1 / (2 * (1 + kap)), inv_lam = 1 / lam;
    const FootWeights w = foot_weights(lam), linear = linear_weights(lam);
    const int kinked_first = clamped(touch_first - 1, a + 2, e - 1);
    const int kinked_end = clamped(touch_end + 1, kinked_first, e - 1);
    if (lam == 1) {
        step_interior_linear(lam, kap, energy, a, e, P, M, D, Pn, Mn, Dn);
        return;
    }
    if (e - a < 3) { /* one interior node at most: both its feet read an end node downstream */
        if (e - a == 2) step_interior_linear(lam, kap, energy, a, e, P, M, D, Pn, Mn, Dn);
        return;
    }
    quadratic_nodes(w, inv_lam, kap, inv, energy, a + 2, kinked_first, 0, wall, P, M, D, Pn, Mn, Dn);
    quadratic_nodes(w, inv_lam, kap, inv, energy, kinked_first, kinked_end, 1, wall, P, M, D, Pn, Mn, Dn);
    quadratic_nodes(w, inv_lam, kap, inv, energy, kinked_end, e - 1, 0, wall, P, M, D, Pn, Mn, Dn);
    interior_foot_node(w, linear, inv_lam, kap, inv, energy, a + 1, 1, wall, P, M, D, Pn, Mn, Dn);
    interior_foot_node(linear, w, inv_lam, kap, inv, energy, e - 1, 1, wall, P, M, D, Pn, Mn, Dn);
}

/* The node at a junction of sections s (above) and t (below): v and w~ continuous (5), as
 * Omega and tau are. Writes the two copies e (last of s) and f = e + 1 (first of t); returns
 * the damping losses of the incoming invariants (P into e, M into f). */
static void step_junction(double lam_s, double lam_t, double bs, double bt, double Zs, double Zt, int e,
                          const double *P, const double *M, double *Pn, double *Mn, double *loss_s,
                          double *loss_t) {
    const int f = e + 1;
    double Pa = foot(lam_s, P[e], P[e - 1]);
    double va = 0.5 * (Pa + foot(lam_s, M[e], M[e - 1]));
    double Mb = foot(lam_t, M[f], M[f + 1]);
    double vb = 0.5 * (foot(lam_t, P[f], P[f + 1]) + Mb);
    double alpha = Pa - bs * va, gamma = Mb - bt * vb; /* P_s = alpha - bs v, M_t = gamma - bt v */
    double v = (gamma + alpha * Zs / Zt) / ((1 + bt) + (1 + bs) * Zs / Zt);
    double w = Zs * (alpha - (1 + bs) * v);
    Pn[e] = alpha - bs * v;
    Mn[e] = v - w / Zs;
    Pn[f] = v + w / Zt;
    Mn[f] = gamma - bt * v;
    *loss_s = damping_loss(Pa, Pn[e]);
    *loss_t = damping_loss(Mb, Mn[f]);
}

/* The nodes of one kind of wave: the first node of each section (first[n_sections] the number of
 * nodes) and the node spacing, m. The axial grid's are the grid's first and dx, the torsional
 * grid's t_first and t_dx. */
typedef struct {
    const int *first;
    const double *dx;
} Mesh;

static Mesh axial_mesh(const DsGrid *g) {
    Mesh m = {g->first, g->dx};
    return m;
}

static Mesh torsional_mesh(const DsGrid *g) {
    Mesh m = {g->t_first, g->t_dx};
    return m;
}

/* The junctions of one kind of wave (axial: P, M with c, Z, k; torsional: Pt, Mt with c_t,
 * Zt, k_t), with their damping's energy: Dn = D + loss at both copies (the arriving invariant's,
 * counted over a whole cell as at the ends: see step). */
static void step_junctions(const DsGrid *g, Mesh mesh, const double *cfl, const double *kappa,
                           const double *impedance, const double *mass, const double *P, const double *M,
                           const double *D, double *Pn, double *Mn, double *Dn) {
    int i;
    for (i = 0; i + 1 < g->n_sections; i++) {
        const int e = mesh.first[i + 1] - 1;
        double loss_s, loss_t;
        step_junction(cfl[i], cfl[i + 1], kappa[i], kappa[i + 1], impedance[i], impedance[i + 1], e, P, M, Pn, Mn,
                      &loss_s, &loss_t);
        Dn[e] = D[e] + 0.25 * mass[i] * mesh.dx[i] * loss_s;
        Dn[e + 1] = D[e + 1] + 0.25 * mass[i + 1] * mesh.dx[i + 1] * loss_t;
    }
}

/* The damping's energy factor kap m dx / 4 of section i's nodes (interior_node's `energy`), J per
 * (P^2 + M^2) change: axial (m = A rho) and torsional (m = rho J). */
static double axial_damping_energy(const DsGrid *g, int i) {
    return 0.25 * g->mass_per_length[i] * g->dx[i] * g->kappa[i];
}

static double torsional_damping_energy(const DsGrid *g, int i) {
    return 0.25 * g->inertia_per_length[i] * g->t_dx[i] * g->t_kappa[i];
}

/* The interior nodes and junctions of the axial waves (P, M with c, Z, k and A rho), with the damping's
 * energy per node: linear feet. */
static void step_axial_waves(const DsGrid *g, const DsState *old, DsState *new) {
    const Mesh mesh = axial_mesh(g);
    int i;
    for (i = 0; i < g->n_sections; i++)
        step_interior_linear(g->cfl[i], g->kappa[i], axial_damping_energy(g, i), mesh.first[i], mesh.first[i + 1] - 1,
                             old->P, old->M, old->D, new->P, new->M, new->D);
    step_junctions(g, mesh, g->cfl, g->kappa, g->impedance, g->mass_per_length, old->P, old->M, old->D, new->P,
                   new->M, new->D);
}

/* The same of the torsional waves (Pt, Mt with c_t, Zt, k_t and rho J): quadratic feet, less the kinks of
 * the last step's wall impulses (old->Wt). */
static void step_torsional_waves(const DsGrid *g, const DsState *old, DsState *new) {
    const Mesh mesh = torsional_mesh(g);
    int i;
    for (i = 0; i < g->n_sections; i++)
        step_interior_quadratic(g->t_cfl[i], g->t_kappa[i], torsional_damping_energy(g, i), mesh.first[i],
                                mesh.first[i + 1] - 1, g->t_contact_first[i], g->t_contact_end[i], old->Wt, old->Pt,
                                old->Mt, old->Dt, new->Pt, new->Mt, new->Dt);
    step_junctions(g, mesh, g->t_cfl, g->t_kappa, g->t_impedance, g->inertia_per_length, old->Pt, old->Mt, old->Dt,
                   new->Pt, new->Mt, new->Dt);
}
