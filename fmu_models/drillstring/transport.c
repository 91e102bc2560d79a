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

/* The same foot by the quadratic through three consecutive nodes of the section: the linear foot
 * minus cfl (1 - cfl) / 2 times their second difference `bend` = f[c - 1] - 2 f[c] + f[c + 1]. With the
 * three centred on `far` (the arrival node and its two upstream neighbours) this is Beam-Warming's
 * scheme, with them centred on `near` Lax-Wendroff's: both second order, exact for a linear profile
 * (so steady states stay at round-off) and at cfl = 1, stable for 0 <= cfl <= 1. The linear foot alone
 * diffuses as c dx (1 - cfl) cfl / 2, first order where 1 - cfl does not shrink with dx. */
static inline double curved_foot(double cfl, double near, double far, double bend) {
    return foot(cfl, near, far) - 0.5 * cfl * (1 - cfl) * bend;
}

/* f at the foot a fraction cfl of a cell from node j toward node j + s (s = -1: the foot of the
 * down-going invariant, +1: of the up-going one), by curved_foot through j, j + s, j + 2 s where
 * `upwind` (Beam-Warming), else through j - s, j, j + s (Lax-Wendroff, where j + 2 s is beyond the
 * section's end). */
static inline double foot_at(double cfl, const double *f, int j, int s, int upwind) {
    const int c = upwind ? j + s : j;
    return curved_foot(cfl, f[j], f[j + s], f[c - 1] - 2 * f[c] + f[c + 1]);
}

/* f at the foot from the end node j of a section of `cells` cells toward its inside (s = +1 at
 * the section's first node, -1 at its last): Beam-Warming's quadratic, linear in a one-cell section
 * (where the two nodes are all it has). */
static inline double end_foot(double cfl, const double *f, int j, int s, int cells) {
    return cells >= 2 ? foot_at(cfl, f, j, s, 1) : foot(cfl, f[j], f[j + s]);
}

/* The cells of section i of a grid whose sections' first nodes are first[] (the axial grid's first
 * or the torsional grid's t_first). */
static inline int section_cells(const int *first, int i) { return first[i + 1] - first[i] - 1; }

/* What the trapezoidal damping takes from an invariant, before -> after, in units of the
 * node's energy per (P^2 + M^2): the string's energy per length is (m/4) (P^2 + M^2), m = A rho
 * (axial) or rho J (torsion). */
static inline double damping_loss(double before, double after) { return (before - after) * (before + after); }

/* One interior node j from the invariants at the feet of its characteristics: Pa and va (P and v)
 * at the foot of the down-going one, Mb and vb at the up-going one's. The trapezoidal damping
 * P_new = Pa - kap (va + v), M_new = Mb - kap (vb + v), with v = (P_new + M_new) / 2, gives
 * v = (Pa + Mb - kap (va + vb)) / (2 (1 + kap)) (inv = 1 / (2 (1 + kap))); Dn = D + the energy the
 * damping took, kap (va + v)(Pa + P_new) + the same for M, times `energy` = kap m dx / 4. */
static inline void interior_node(double kap, double inv, double energy, double Pa, double va, double Mb, double vb,
                                 double D, double *Pn, double *Mn, double *Dn) {
    double v = (Pa + Mb - kap * (va + vb)) * inv;
    double sa = va + v, sb = vb + v, p = Pa - kap * sa, m = Mb - kap * sb;
    *Pn = p;
    *Mn = m;
    *Dn = D + energy * (sa * (Pa + p) + sb * (Mb + m));
}

/* Interior node j at cfl < 1, its feet by foot_at: the down-going invariant's from between j - 1 and j
 * (Beam-Warming where `down` is upwind, i.e. j - 2 is in the section), the up-going's from between j and
 * j + 1 (Beam-Warming where `up`); P and M both interpolated at each foot. */
static inline void interior_foot_node(double lam, double kap, double inv, double energy, int j, int down, int up,
                                      const double *restrict P, const double *restrict M, const double *restrict D,
                                      double *restrict Pn, double *restrict Mn, double *restrict Dn) {
    double Pa = foot_at(lam, P, j, -1, down), va = 0.5 * (Pa + foot_at(lam, M, j, -1, down));
    double Mb = foot_at(lam, M, j, 1, up), vb = 0.5 * (foot_at(lam, P, j, 1, up) + Mb);
    interior_node(kap, inv, energy, Pa, va, Mb, vb, D[j], &Pn[j], &Mn[j], &Dn[j]);
}

/* One section's interior nodes a+1 .. e-1 (nodes a and e are closed by their end conditions), with
 * `energy` = kap m dx / 4 (interior_node). At cfl = 1 the feet are the neighbouring nodes (exact
 * transport); below, the quadratic feet of foot_at, Beam-Warming's upwind stencil at every node but
 * the two next to the section's ends, where it would leave the section: there Lax-Wendroff's. */
WIDE_VECTORS static void step_interior(double lam, double kap, double energy, int a, int e, const double *restrict P,
                                       const double *restrict M, const double *restrict D, double *restrict Pn,
                                       double *restrict Mn, double *restrict Dn) {
    const double inv = 1 / (2 * (1 + kap));
    int j;
    if (lam == 1) {
        for (j = a + 1; j < e; j++)
            interior_node(kap, inv, energy, P[j - 1], 0.5 * (P[j - 1] + M[j - 1]), M[j + 1],
                          0.5 * (P[j + 1] + M[j + 1]), D[j], &Pn[j], &Mn[j], &Dn[j]);
        return;
    }
    if (e - a < 2) return;
    interior_foot_node(lam, kap, inv, energy, a + 1, 0, a + 3 <= e, P, M, D, Pn, Mn, Dn);
    for (j = a + 2; j < e - 1; j++) interior_foot_node(lam, kap, inv, energy, j, 1, 1, P, M, D, Pn, Mn, Dn);
    if (e - 1 > a + 1) interior_foot_node(lam, kap, inv, energy, e - 1, e - 3 >= a, 0, P, M, D, Pn, Mn, Dn);
}

/* The node at a junction of sections s (above, cells_s cells) and t (below, cells_t): v and w~
 * continuous (5), as Omega and tau are; the feet by end_foot inside each section. Writes the two
 * copies e (last of s) and f = e + 1 (first of t); returns the damping losses of the incoming
 * invariants (P into e, M into f). */
static void step_junction(double lam_s, double lam_t, double bs, double bt, double Zs, double Zt, int cells_s,
                          int cells_t, int e, const double *P, const double *M, double *Pn, double *Mn,
                          double *loss_s, double *loss_t) {
    const int f = e + 1;
    double Pa = end_foot(lam_s, P, e, -1, cells_s);
    double va = 0.5 * (Pa + end_foot(lam_s, M, e, -1, cells_s));
    double Mb = end_foot(lam_t, M, f, 1, cells_t);
    double vb = 0.5 * (end_foot(lam_t, P, f, 1, cells_t) + Mb);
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
        step_junction(cfl[i], cfl[i + 1], kappa[i], kappa[i + 1], impedance[i], impedance[i + 1],
                      section_cells(mesh.first, i), section_cells(mesh.first, i + 1), e, P, M, Pn, Mn, &loss_s,
                      &loss_t);
        Dn[e] = D[e] + 0.25 * mass[i] * mesh.dx[i] * loss_s;
        Dn[e + 1] = D[e + 1] + 0.25 * mass[i + 1] * mesh.dx[i + 1] * loss_t;
    }
}

/* The interior nodes and junctions of one kind of wave (axial: P, M with c, Z, k and A rho;
 * torsional: Pt, Mt with c_t, Zt, k_t and rho J), with the damping's energy per node. */
static void step_waves(const DsGrid *g, Mesh mesh, const double *cfl, const double *kappa, const double *impedance,
                       const double *mass, const double *P, const double *M, const double *D, double *Pn, double *Mn,
                       double *Dn) {
    int i;
    for (i = 0; i < g->n_sections; i++)
        step_interior(cfl[i], kappa[i], 0.25 * mass[i] * mesh.dx[i] * kappa[i], mesh.first[i], mesh.first[i + 1] - 1,
                      P, M, D, Pn, Mn, Dn);
    step_junctions(g, mesh, cfl, kappa, impedance, mass, P, M, D, Pn, Mn, Dn);
}
