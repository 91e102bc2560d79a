/* Side friction of the lumped bodies (part of model.c's translation unit; paper section 7.1,
 * eqs. 44-45; docs/model.md, "Side friction"): the top node with the top drive (and the hook block on
 * the drawworks line), each junction (its
 * two half cells one after the other, each at its own section's radius) and the bit node with the
 * BHA take the same implicit Coulomb step as the interior nodes (friction.c), with their own mass
 * and inertia; the rock holds what the bit law holds. */

/* A lumped node body (the top node with the top drive, a junction, the bit node with the
 * BHA): its wall's normal force (N) over its axial half cells, mass (kg), rotary inertia
 * (kg m^2) of its torsional half cells, contact radius (m), the ratio of the normal force
 * over its torsional half cells to that over its axial ones (the two grids' spacings differ),
 * and which of its motions are free (the rock may hold the bit). */
typedef struct {
    double normal, mass, inertia, radius, rotary_share;
    int axial_free, torsion_free;
} Body;

/* Shifts a node's invariants P, M by `change` (its velocity by as much, its force not at all). */
static void shift_velocity(double change, double *P, double *M) {
    *P += change;
    *M += change;
}

/* The wall impulse of a body on its node's trial invariants P, M (Pt, Mt with torsion), which
 * it changes (*dv, *dom: the velocity changes); returns the energy it removed (J). A body whose axial
 * motion is held (the bit the rock holds, at rest; the top node under the rigid velocity top, at the
 * imposed speed) keeps its v: its axial mass is infinite, a1 = 0. Its rotation then takes the step of
 * a1 = a2 (the two agree on it: both slide under 1 - t2, k2 = turn_rotary of either being 0, and stop
 * where t2 >= 1; they differ on the axial factor only), and the wall's axial force on it, resisting,
 * cap v/|u| while it slides, is what holds v: *held_force (N, 0 for a free body), whose work the
 * energy removed includes (the top's work: the hook force at the imposed v). */
static double body_impulse(const DsGrid *g, const Body *b, double *P, double *M, double *Pt, double *Mt, double *dv,
                           double *dom, double *held_force) {
    double v = 0.5 * (*P + *M), om = g->torsion ? 0.5 * (*Pt + *Mt) : 0;
    double cap = coefficient(g, v, b->radius * om) * b->normal;
    double a1 = g->dt / b->mass, f1, f2, h1, h2, axial_removed;
    double a2 = g->torsion ? b->rotary_share * b->radius * b->radius * g->dt / b->inertia : a1; /* see Body */
    *dv = *dom = *held_force = 0;
    if (!(cap > 0) || !(b->axial_free || b->torsion_free)) return 0;
    if (!b->axial_free) a1 = a2;
    if (!b->torsion_free) a2 = a1;
    coulomb(cap, a1, a2, v, b->radius * om, &f1, &f2, &h1, &h2);
    if (b->axial_free) {
        *dv = (f1 - 1) * v;
        shift_velocity(*dv, P, M);
        axial_removed = 0.5 * b->mass * (v * v - f1 * v * f1 * v);
    } else {
        *held_force = (1 - f1) * v / a1;
        axial_removed = *held_force * v * g->dt;
    }
    if (g->torsion) {
        *dom = (f2 - 1) * om;
        *Pt += *dom;
        *Mt += *dom;
    }
    return axial_removed + 0.5 * b->inertia * (om * om - f2 * om * f2 * om);
}

/* Half a cell's wall change of a node's velocity, change / (2 cfl): `change` the wall impulse's of a
 * step (m/s or rad/s), cfl the Courant number of the node's section (the invariants travel cfl dx in
 * a step). A step is the transport, then the wall's impulse at the nodes (a Lie splitting): the state
 * after it is the Strang splitting's (the impulse in two halves around the transport, second order)
 * with the step's last half impulse applied, half the friction of the cell the arriving invariants
 * crossed. */
static inline double half_cell_change(double change, double cfl) { return 0.5 * change / cfl; }

/* The outputs' view of one end node's motion (view_ends): its invariants P, M after the wall's impulse
 * less half a cell's wall change, unless the wall stopped it (at rest after the impulse: it reads at
 * rest). */
static void view_motion(double change, double cfl, double *P, double *M) {
    if (*P + *M != 0) shift_velocity(-half_cell_change(change, cfl), P, M);
}

/* What the top node's torque is off the string's at x = 0 after the wall's impulse of a step, N m (added to
 * the node's; dom the top body's change of Omega in the step): the wall torque on the half cell [0, dx_t/2]
 * (the top body's impulse, I dom/dt with I = I_td + rho J dx_t/2) less what the half cell's own inertia
 * takes, rho J (dx_t/2) dom/dt; the rest, I_td dom/dt, the string at x = 0 takes from the top drive. In
 * steady sliding the top drive's balance leaves the node's torque at T_m + I_td dom/dt, and the output is
 * the motor's torque T_m (docs/decisions.md, "The top's outputs at x = 0"). */
static double top_half_cell_torque(const DsGrid *g, double dom) { return -g->top_drive_inertia * dom / g->dt; }

/* What the top node's force is off the string's at x = 0 after the wall's impulse of a step, N (added to the
 * node's; dv the top body's change of v in the step, held its held force, body_impulse): the wall force on the
 * half cell [0, dx/2] less what the half cell's own mass takes, the share the string at x = 0 passes on to the
 * hook. With the hook block m_d on the drawworks line (hook_block_mass) the body is the block and the half
 * cell, and that share is the block's, -m_d dv/dt (as the top drive's in rotation, top_half_cell_torque): in
 * steady sliding the block's balance m_d dv/dt = F0 + k_d e - w~(0) (drawworks_step) leaves the node's force
 * at the line's force + m_d dv/dt, and the output is the line's force. The rigid velocity top's block is
 * infinite: the whole wall force, `held`. None with the force top. */
static double hook_wall_force(const DsGrid *g, double dv, double held) {
    return held - hook_block_mass(g) * dv / g->dt;
}

/* The outputs' view of the end nodes (docs/model.md, "How the FMU solves it"): their velocities less
 * half a cell's wall change (half_cell_change), from change[] = the wall's changes of the top node's
 * v and Omega, then of the bit node's, in the step (view_motion); the top's wall torque and force at x = 0
 * (top_half_cell_torque, hook_wall_force of the top's held force top_held, N, body_impulse's), the other
 * forces and torques unchanged. What the state is at the output time: the steady state the FMU starts in
 * and the one it reaches are the model's in this view to second order. */
static void view_ends(const DsGrid *g, const double change[4], double top_held, DsEnds *ends) {
    const int s = g->n_sections - 1;
    ends->top_wall_force = hook_wall_force(g, change[0], top_held);
    view_motion(change[0], g->cfl[0], &ends->P_top, &ends->M_top);
    view_motion(change[2], g->cfl[s], &ends->P_bit, &ends->M_bit);
    if (!g->torsion) return;
    ends->top_wall_torque = top_half_cell_torque(g, change[1]);
    view_motion(change[1], g->t_cfl[0], &ends->Pt_top, &ends->Mt_top);
    view_motion(change[3], g->t_cfl[s], &ends->Pt_bit, &ends->Mt_bit);
}

/* The ratio of the wall's normal force over a body's torsional half cells to `normal`, that over its axial ones
 * (N; Body's rotary_share): F_N of torsional node k of section s over its half cell t_dx/2 (t_contact_force, its
 * cell's pieces between the survey points inside it, at the body's w~ = wt: the two grids share the end and
 * junction nodes) plus `extra` (N, the BHA's own contact), 1 without torsion or normal force. Where a survey point
 * cuts the half cells, the two grids' hold the curvature jump in other proportions and their normal forces differ
 * by O(1): t_dx/dx, which took the axial half cell's F_N for the torsional one's, left the body's wall torque O(dx)
 * off, a first-order term in the settled torques (docs/decisions.md, "The sliding direction where the grids'
 * cells differ"). The steady state (steady_state.c, end_wall_torque and steady_node_torque) takes the same. */
static double rotary_share(const DsGrid *g, int k, int s, double wt, double extra, double normal) {
    if (!g->torsion || !(normal > 0)) return 1;
    return (t_contact_force(g, k, wt) * 0.5 * g->t_dx[s] + extra) / normal;
}

/* The top node's body: its half cell (with the top drive in rotation, and the hook block on the
 * drawworks line in the axial motion: hook_block_mass); wt its w~. The rigid velocity top (no drawworks
 * compliance) holds its axial motion at the imposed speed (body_impulse). */
static Body top_body(const DsGrid *g, double wt) {
    Body b;
    b.normal = contact_force(g, 0, wt) * 0.5 * g->dx[0];
    b.mass = g->mass_per_length[0] * 0.5 * g->dx[0] + hook_block_mass(g);
    b.inertia = g->torsion ? g->top_drive_inertia + g->inertia_per_length[0] * 0.5 * g->t_dx[0] : 0;
    b.radius = g->torsion ? g->radius[0] : 0;
    b.rotary_share = rotary_share(g, 0, 0, wt, 0, b.normal);
    b.axial_free = !rigid_velocity_top(g);
    b.torsion_free = g->torsion;
    return b;
}

/* w~ of the string at the middle of the bit's torsional half cell [L - dx_t/2, L] (N), from the bit node's w~ wt
 * and the wall force `wall` (N) on its axial half cell [L - dx/2, L] (string_force_at_bit): w~ runs linearly from
 * the string's at L to the node's at L - dx/2. */
static double bit_rotary_force(const DsGrid *g, double wt, double wall) {
    const int s = g->n_sections - 1;
    return string_force_at_bit(wt, wall) + 0.5 * g->t_dx[s] / g->dx[s] * wall;
}

/* The bit node's body: its half cell with the BHA, whose own wall contact (bha_wall_contact)
 * adds the soft-string normal force of its buoyed weight at the bit's inclination (bha_normal),
 * at the last section's outer radius; the rock holds the motions of `held` (1 axial, 2 rotary;
 * without torsion none). wt is the node's w~, `wall` the wall force on its half cell of the last step (N,
 * S_BIT_WALL_FORCE): the axial normal force is at the node's w~, the rotary one over the torsional half cell at
 * that half cell's own (bit_rotary_force). At the node's w~, the string's at L - dx/2, a short strong kink inside
 * the half cell had its normal force O(dx) off, a first-order term of the settled top_torque (docs/decisions.md,
 * "A short strong kink inside a cell"). */
static Body bit_body(const DsGrid *g, double wt, double wall, int held) {
    const int s = g->n_sections - 1;
    const double fn = contact_force(g, g->n_nodes - 1, wt); /* F_N at the bit node, N/m */
    Body b;
    b.normal = fn * 0.5 * g->dx[s] + g->bha_normal;
    b.mass = g->bha_mass + g->mass_per_length[s] * 0.5 * g->dx[s];
    b.inertia = g->torsion ? g->bha_inertia + g->inertia_per_length[s] * 0.5 * g->t_dx[s] : 0;
    b.radius = g->torsion ? g->radius[s] : 0;
    b.rotary_share = rotary_share(g, g->t_n_nodes - 1, s, bit_rotary_force(g, wt, wall), g->bha_normal, b.normal);
    b.axial_free = !g->torsion || !(held & 1);
    b.torsion_free = g->torsion && !(held & 2);
    return b;
}

/* One half cell of the junction below section i (side 0: section i's, 1: section i + 1's), at its own
 * section's radius; the body's mass and inertia are both half cells' (one node); wt its w~. The
 * junction takes the impulses of its two half cells one after the other. */
static Body junction_half(const DsGrid *g, int i, int side, double wt) {
    const int e = g->first[i + 1] - 1, s = i + side;
    const double hs = 0.5 * g->dx[i], ht = 0.5 * g->dx[i + 1];
    const double hs_t = g->torsion ? 0.5 * g->t_dx[i] : hs, ht_t = g->torsion ? 0.5 * g->t_dx[i + 1] : ht;
    Body b;
    b.normal = contact_force(g, e + side, wt) * 0.5 * g->dx[s];
    b.rotary_share = rotary_share(g, g->t_first[i + 1] - 1 + side, s, wt, 0, b.normal);
    b.mass = g->mass_per_length[i] * hs + g->mass_per_length[i + 1] * ht;
    b.inertia = g->torsion ? g->inertia_per_length[i] * hs_t + g->inertia_per_length[i + 1] * ht_t : 0;
    b.radius = g->torsion ? g->radius[s] : 0;
    b.axial_free = 1;
    b.torsion_free = g->torsion;
    return b;
}

/* One kind of wave's constants per section (axial: the CFL, Z, dx and A E; torsional: the
 * torsional CFL, Zt, dx_t and G J), for the junctions' shares. */
typedef struct {
    const double *cfl, *impedance, *dx, *stiffness;
} Waves;

static Waves axial_waves(const DsGrid *g) {
    Waves w = {g->cfl, g->impedance, g->dx, g->axial_stiffness};
    return w;
}

static Waves torsional_waves(const DsGrid *g) {
    Waves w = {g->t_cfl, g->t_impedance, g->t_dx, g->torsional_stiffness};
    return w;
}

/* The share mu of the wall's velocity change `change` (m/s or rad/s) at the junction below section s
 * per unit of Courant number (junction_shares): change (Zs + Zt) / (Zs lam_s + Zt lam_t), `change`
 * itself when both sections have the same Courant number. */
static double junction_share(const Waves *w, int s, double change) {
    const double Zs = w->impedance[s], Zt = w->impedance[s + 1];
    return change * (Zs + Zt) / (Zs * w->cfl[s] + Zt * w->cfl[s + 1]);
}

/* The wall's velocity change `change` of the junction below section s on its two copies e (the end
 * of section s: Courant number lam_s, impedance Zs) and e + 1 (the start of s + 1: lam_t, Zt), which
 * body_impulse gave copy e alone. The invariants that arrived, P[e] from above and M[e + 1] from
 * below, take mu lam_s and mu lam_t (junction_share), in proportion to the distance each travelled
 * in the step, and those that leave, M[e] and P[e + 1], the rest: the velocity changes by `change` on
 * both copies and the force, continuous, by Zs (mu lam_s - change). A wall impulse lumped at a node
 * is half a cell's friction, lam dx, behind the invariants that arrive there (half_cell_change); with
 * the same change on all four, the steady states the two sides reach would differ by
 * change (1/lam_s - 1/lam_t) / 2 across the junction (the string would not turn as one body). A
 * junction the wall stopped (at rest after body_impulse) takes `change` on all four and stays exactly
 * at rest. Returns the strain energy it removes (J) over the two half cells, the force w~ + shift (the
 * gravity load at the node, 0 in torsion). */
static double junction_shares(const Waves *w, int s, double change, double shift, double *P, double *M, int e) {
    const double mu = junction_share(w, s, change);
    const int moves = P[e] + M[e] != 0;
    const double arrived_s = moves ? mu * w->cfl[s] : change, arrived_t = moves ? mu * w->cfl[s + 1] : change;
    const double force = 0.5 * w->impedance[s] * (P[e] - M[e]) + shift;
    const double after = force + w->impedance[s] * (arrived_s - change);
    P[e] += arrived_s - change;
    M[e] -= arrived_s - change;
    P[e + 1] += 2 * change - arrived_t;
    M[e + 1] += arrived_t;
    return 0.25 * (w->dx[s] / w->stiffness[s] + w->dx[s + 1] / w->stiffness[s + 1]) * (force * force - after * after);
}

/* The impulse of a body at axial node j and torsional node k of the trial state; a junction's
 * (`below`: the section above it plus 1; 0 for an end) also moves their twins j + 1, k + 1
 * (junction_shares). Returns the energy removed, its velocity changes in *dv, *dom and its held axial
 * force in *held_force (body_impulse). */
static double apply_body(const DsGrid *g, const Body *b, DsState *new, int j, int k, int below, double *dv,
                         double *dom, double *held_force) {
    const Waves axial = axial_waves(g), torsional = torsional_waves(g);
    double removed = body_impulse(g, b, &new->P[j], &new->M[j], g->torsion ? &new->Pt[k] : NULL,
                                  g->torsion ? &new->Mt[k] : NULL, dv, dom, held_force);
    if (!below) return removed;
    removed += junction_shares(&axial, below - 1, *dv, g->gravity_load[j], new->P, new->M, j);
    if (g->torsion) removed += junction_shares(&torsional, below - 1, *dom, 0, new->Pt, new->Mt, k);
    return removed;
}

/* w~ at node j (section i) of a state. */
static inline double shifted_force(const DsGrid *g, int i, const DsState *st, int j) {
    return 0.5 * g->impedance[i] * (st->P[j] - st->M[j]);
}

/* What the bit node's force and torque are off the string's at x = L after the wall's impulse of a step,
 * N and N m, into wall[0], wall[1] (subtracted from the node's; b the bit body, dv, dom its velocity
 * changes): the wall force and torque on its half cell [L - dx/2, L] (the bit body's impulse less the BHA's
 * own contact's share, in proportion to the normal forces: Coulomb's force is linear in them) less what of
 * it the half cell's own mass and inertia take, A rho (dx/2) dv/dt and rho J (dx_t/2) dom/dt; the rest the
 * string passes on to the BHA at x = L. In steady sliding the BHA's balance leaves the node's torque at
 * T_b - I_b dom/dt, and the output is T_b (with the BHA's own contact, T_b plus its wall torque). With the
 * impedance's response to half the change, Zt (1 + kt) dom / 2, in place of the half cell's inertia
 * (rho J dx_t / 2 = Zt dt / (2 cfl_t)), the output was (1 - cfl_t) (rho J dx_t/2) |dom|/dt low, a term that
 * followed the collars' torsional Courant number (docs/decisions.md, "The bit's outputs at x = L"). */
static void half_cell_wall(const DsGrid *g, const Body *b, double dv, double dom, double wall[2]) {
    const int s = g->n_sections - 1;
    const double axial = b->normal, rotary = b->rotary_share * b->normal;
    const double half_mass = 0.5 * g->mass_per_length[s] * g->dx[s];
    const double half_inertia = g->torsion ? 0.5 * g->inertia_per_length[s] * g->t_dx[s] : 0;
    const double axial_share = axial > 0 ? 1 - g->bha_normal / axial : 0;
    const double rotary_share = rotary > 0 ? 1 - g->bha_normal / rotary : 0;
    wall[0] = (half_mass - b->mass * axial_share) * dv / g->dt;
    wall[1] = (half_inertia - b->inertia * rotary_share) * dom / g->dt;
}

/* The wall impulse of the bodies; returns the energy removed (J). Writes into new->S what the bit
 * node's force and torque are off the string's at x = L (half_cell_wall), the wall's changes of the
 * end nodes' velocities and the top's held wall force (view_ends). */
static double body_friction(const DsGrid *g, DsState *new, int held) {
    const int s = g->n_sections - 1, b = g->n_nodes - 1;
    double removed = 0, dv, dom, held_force, wall[2];
    Body body;
    int i;
    for (i = 0; i < s; i++) {
        const int e = g->first[i + 1] - 1;
        int side;
        for (side = 0; side < 2; side++) {
            body = junction_half(g, i, side, shifted_force(g, i, new, e));
            removed += apply_body(g, &body, new, e, g->t_first[i + 1] - 1, i + 1, &dv, &dom, &held_force);
        }
    }
    body = top_body(g, shifted_force(g, 0, new, 0));
    removed += apply_body(g, &body, new, 0, 0, 0, &dv, &dom, &held_force);
    new->S[S_TOP_WALL_FORCE] = held_force;
    new->S[S_TOP_WALL_CHANGE] = dv;
    new->S[S_TOP_WALL_CHANGE_T] = dom;
    body = bit_body(g, shifted_force(g, s, new, b), new->S[S_BIT_WALL_FORCE], held); /* the last step's, still */
    removed += apply_body(g, &body, new, b, g->t_n_nodes - 1, 0, &dv, &dom, &held_force);
    new->S[S_BIT_WALL_CHANGE] = dv;
    new->S[S_BIT_WALL_CHANGE_T] = dom;
    half_cell_wall(g, &body, dv, dom, wall);
    new->S[S_BIT_WALL_FORCE] = wall[0];
    new->S[S_BIT_WALL_TORQUE] = wall[1];
    return removed;
}
