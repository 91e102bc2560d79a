/* The characteristic grid and the constants of the parameters (part of model.c's translation
 * unit; docs/model.md, "How the FMU solves it").
 *
 * Section i has travel time tau_i = L_i / c_i and n_i cells; the time step dt is common,
 * so the Courant number CFL_i = c_i dt / dx_i = dt n_i / tau_i. Section lengths and wave
 * speeds rarely allow CFL = 1 everywhere: the grid (choose_grid) has CFL = 1 in one
 * section, the largest CFL <= 1 in the others, and about the requested number of cells
 * (within cells/20 + 1), chosen to minimise the interpolation diffusion. Where CFL = 1 the transport
 * is exact (the foot of every characteristic is a node); where CFL < 1 the foot value is
 * interpolated linearly between the two nodes around it, which adds numerical diffusion of
 * order c dx (1 - CFL) / 2 in that section only (first-order upwind, the paper's scheme).
 * The cells and CFL of each section are reported as the calculated parameters
 * section[i].cells and section[i].cfl. The grid also holds the buoyed weight W_g at each
 * node (eq. 4 integrated along the survey), the bit's constants (eq. 8), the torsion's
 * (section 7.2) and the wall contact of each node (section 7.1). */

/* Choose cells per section and dt (see the file comment): among grids with about `cells`
 * cells in all (within cells/20 + 1) on which some section b runs at CFL = 1 (dt = tau_b / n_b)
 * and every other at the largest CFL <= 1 (n_i = fmu_floor(tau_i / dt)), take the one with
 * the least interpolation diffusion, scored by sum (1 - CFL_i) tau_i. */
static int choose_grid(const double *tau, int n, int cells, int *ncells, double *dt_out) {
    double total = 0, best = HUGE_VAL;
    int b, i, found = 0, slack = cells / 20 + 1;
    for (i = 0; i < n; i++) total += tau[i];
    for (b = 0; b < n; b++) {
        int nb, nb0 = (int)fmu_floor(cells * tau[b] / total + 0.5);
        for (nb = nb0 - slack; nb <= nb0 + slack; nb++) {
            double dt = tau[b] / nb, score = 0;
            int trial[DS_MAX_SECTIONS], sum = 0, ok = nb >= 1;
            for (i = 0; ok && i < n; i++) {
                double fit = tau[i] / dt * (1 + 1e-12); /* cells at CFL = 1; checked before it becomes an int */
                trial[i] = (i == b) ? nb : (fit < DS_MAX_CELLS + 1 ? (int)fmu_floor(fit) : DS_MAX_CELLS + 1);
                if (trial[i] < 1 || trial[i] > DS_MAX_CELLS) ok = 0;
                else {
                    double cfl = dt * trial[i] / tau[i];
                    score += (1 - (cfl < 1 ? cfl : 1)) * tau[i];
                    sum += trial[i];
                }
            }
            if (!ok || abs(sum - cells) > slack) continue;
            score += 1e-12 * total * abs(sum - cells); /* ties: closest to the requested count */
            if (score < best) {
                best = score;
                found = 1;
                *dt_out = dt;
                memcpy(ncells, trial, (size_t)n * sizeof(int));
            }
        }
    }
    return !found;
}

/* The bit law's constants (eq. 8; docs/model.md, "The bit (7.2)" and "The regenerative bit law").
 * Both laws are written with the depth of cut per radian d: W = w_f g + a zeta eps d' and
 * T = (mu gamma a / 2) w_f g + (a^2 / 2) eps d', where the linear law's d' = d = v/Omega and the
 * regenerative law's d' = N d_n = 2 pi d (d_n the depth one blade cuts, N d_n per revolution):
 * the regenerative law's cutting factors carry the 2 pi, its w_f = a l sigma and its mu gamma
 * the product of bit_friction_coefficient and bit_geometry. */
static void bit_build(DsGrid *g, const double *r, const int *k) {
    const double a = r[DS_R_BIT_RADIUS], zeta = r[DS_R_BIT_ZETA];
    double per_radian = 1, mu_gamma = r[DS_R_BIT_MU_GAMMA];
    g->friction_weight = r[DS_R_BIT_FRICTION_WEIGHT];
    g->regenerative = k[DS_I_BIT_LAW] == 1;
    g->blades = k[DS_I_BIT_BLADES];
    if (g->regenerative) {
        per_radian = 2 * FMU_PI;
        g->friction_weight = a * r[DS_R_BIT_WEAR_FLAT_LENGTH] * r[DS_R_BIT_CONTACT_STRESS];
        mu_gamma = r[DS_R_BIT_FRICTION_COEFFICIENT] * r[DS_R_BIT_GEOMETRY];
        g->sample_angle = 2 * FMU_PI / (g->blades * (double)HISTORY_SAMPLES);
    }
    g->cutting_factor = per_radian * a * zeta;
    g->torque_factor = per_radian * 0.5 * a * a;
    g->contact_torque_per_weight = 0.5 * mu_gamma * a;
    g->friction_torque = g->contact_torque_per_weight * g->friction_weight;
    g->cutting_torque_per_weight = 0.5 * a / zeta;
}

/* Torsion constants of section i, the torsional grid and the torsional travel time. The
 * torsional waves have their own characteristic grid with the axial time step dt: section i
 * gets n_t = floor(tau_t / dt) cells (tau_t = L_i / c_t its torsional travel time), the most at
 * which CFL_t = c_t dt / dx_t <= 1, so that 1 - CFL_t < 1 / n_t and the quadratic feet of the
 * torsional transport (transport.c) err little (exactly nothing where tau_t is a multiple of dt). */
static int torsion_build(DsGrid *g, const double *r, char *msg, size_t size) {
    int i;
    g->t_first[0] = 0;
    for (i = 0; i < g->n_sections; i++) {
        double G = REAL(r, SECTION_SHEAR_MODULUS, i), rho = REAL(r, SECTION_DENSITY, i);
        double J = REAL(r, SECTION_POLAR_MOMENT, i), length = REAL(r, SECTION_LENGTH, i);
        double speed = fmu_sqrt(G / rho), fit = length / speed / g->dt * (1 + 1e-12);
        int cells = fit < DS_MAX_CELLS + 1 ? (int)fmu_floor(fit) : DS_MAX_CELLS + 1;
        if (cells < 1 || cells > DS_MAX_CELLS) {
            snprintf(msg, size, "section[%d]: %g torsional cells of sqrt(G/rho) dt = %g m (allowed: 1 to %d; "
                     "lower cells or raise G)", i + 1, fit, speed * g->dt, DS_MAX_CELLS);
            return 1;
        }
        g->t_first[i + 1] = g->t_first[i] + cells + 1;
        g->t_dx[i] = length / cells;
        g->t_impedance[i] = J * fmu_sqrt(G * rho);
        g->t_cfl[i] = speed * g->dt / g->t_dx[i];
        if (fmu_fabs(g->t_cfl[i] - 1) < 1e-12) g->t_cfl[i] = 1;
        g->t_kappa[i] = 0.5 * REAL(r, SECTION_TORSIONAL_DAMPING, i) * g->dt;
        g->inertia_per_length[i] = rho * J;
        g->torsional_stiffness[i] = G * J;
        g->radius[i] = REAL(r, SECTION_OUTER_RADIUS, i);
        g->t_travel_time += length / speed;
    }
    g->top_drive_inertia = r[DS_R_TOP_DRIVE_INERTIA];
    g->kp = r[DS_R_TOP_DRIVE_KP];
    g->ki = r[DS_R_TOP_DRIVE_KI];
    g->bha_inertia = r[DS_R_BHA_INERTIA];
    g->t_n_nodes = g->t_first[g->n_sections];
    return 0;
}

/* Depth of node k of a section of `cells` cells of dx (either grid), from the section's top x0,
 * m (the last node exactly at the section's end). */
static double mesh_depth(int k, int cells, double dx, double x0, double length) {
    return x0 + (k == cells ? length : k * dx);
}

/* W_g (N) at depth x inside section i (x0 its top), linear between the axial nodes around x. */
static double gravity_at_depth(const DsGrid *g, int i, double x0, double x) {
    const int cells = g->first[i + 1] - g->first[i] - 1;
    const double at = (x - x0) / g->dx[i];
    int left = (int)fmu_floor(at);
    if (left > cells - 1) left = cells - 1;
    if (left < 0) left = 0;
    left += g->first[i];
    return g->gravity_load[left] + (at - (left - g->first[i])) * (g->gravity_load[left + 1] - g->gravity_load[left]);
}

/* The pieces of the cell [lo, hi] of a node of section i (x0 the section's top, q its buoyed weight
 * per length) between the survey points inside it, into weight (a piece's length over the cell's),
 * base and curvature: on a piece theta is linear, so theta' is its slope there, and F_N = |base +
 * w~ theta'| with base = q sin(theta) + W_g theta' at the piece's midpoint. The mean of the pieces'
 * F_N, each inside its own |.|, integrates the wall force over the cell to second order in dx where
 * the curvature jumps, and where the contact force changes sign, at a survey point. Returns the
 * number of pieces (1 when no survey point is inside the cell). */
static int cell_pieces(const DsGrid *g, const Survey *sv, int i, double q, double x0, double lo, double hi,
                       double *weight, double *base, double *curvature) {
    const double margin = 1e-9 * (hi - lo);
    double from = lo;
    int n = 0, p;
    for (p = 0; p <= sv->n; p++) {
        const double to = p < sv->n ? sv->md[p] : hi;
        if (p < sv->n && !(to > lo + margin && to < hi - margin)) continue;
        curvature[n] = (survey_inclination(sv, to) - survey_inclination(sv, from)) / (to - from);
        base[n] = q * fmu_sin(survey_inclination(sv, 0.5 * (from + to))) +
                  gravity_at_depth(g, i, x0, 0.5 * (from + to)) * curvature[n];
        weight[n++] = (to - from) / (hi - lo);
        from = to;
    }
    return n;
}

/* The contact of node j, of section i, at depth x with `cells` cells of dx in its section (half a
 * cell at the section's ends): one piece into base[j] and curvature[j]; a cut cell's pieces into
 * cut, with 0 in base[j] and curvature[j] (so that the vector loops leave the node to cut_contacts).
 * Returns 1 if the node can touch the wall. */
static int node_contact(const DsGrid *g, const Survey *sv, int i, double q, double x0, double x, int k, int cells,
                        double dx, int j, double *base, double *curvature, CutCells *cut) {
    double weight[DS_MAX_SURVEY_POINTS + 1], b[DS_MAX_SURVEY_POINTS + 1], c[DS_MAX_SURVEY_POINTS + 1];
    const int n = cell_pieces(g, sv, i, q, x0, x - (k == 0 ? 0 : 0.5 * dx), x + (k == cells ? 0 : 0.5 * dx), weight,
                              b, c);
    int p;
    if (n == 1) {
        base[j] = b[0];
        curvature[j] = c[0];
        return b[0] != 0 || c[0] != 0;
    }
    base[j] = curvature[j] = 0;
    cut->node[cut->count] = j;
    cut->section[cut->count] = i;
    cut->of_node[j] = ++cut->count;
    for (p = 0; p < n; p++) {
        const int at = cut->first[cut->count - 1] + p;
        cut->weight[at] = weight[p];
        cut->base[at] = b[p];
        cut->curvature[at] = c[p];
    }
    cut->first[cut->count] = cut->first[cut->count - 1] + n;
    return 1;
}

/* The linear interpolation from the nodes first[i] .. (grid `from`, spacing dx_from) to the
 * nodes of the other grid (first_to, dx_to) inside each section: index and weight per node. */
static void interpolation_build(const DsGrid *g, const int *first_from, const double *dx_from, const int *first_to,
                                const double *dx_to, int *index, double *weight) {
    int i, k;
    for (i = 0; i < g->n_sections; i++) {
        const int cells_to = first_to[i + 1] - first_to[i] - 1, cells_from = first_from[i + 1] - first_from[i] - 1;
        for (k = 0; k <= cells_to; k++) {
            double at = k == cells_to ? cells_from : k * dx_to[i] / dx_from[i]; /* in cells of `from` */
            int left = (int)fmu_floor(at);
            if (left > cells_from - 1) left = cells_from - 1;
            if (left < 0) left = 0;
            index[first_to[i] + k] = first_from[i] + left;
            weight[first_to[i] + k] = at - left;
        }
    }
}

/* The windows of an interpolation (see DsGrid) to the nodes first_to[i] .. of each section, from a
 * grid of n_from nodes, index[] the left source node of each target node (nondecreasing inside a
 * section); 0 if a block reads beyond its window (a source grid much coarser than the target's). */
static int windows_build(const DsGrid *g, const int *first_to, int n_from, const int *index, int *window,
                         long long *lane) {
    int i, k, l;
    for (i = 0; i < g->n_sections; i++) {
        for (k = first_to[i]; k + WINDOW_LANES <= first_to[i + 1]; k += WINDOW_LANES) {
            int start = index[k] < n_from - 2 * WINDOW_LANES ? index[k] : n_from - 2 * WINDOW_LANES;
            if (start < 0 || index[k + WINDOW_LANES - 1] + 1 >= start + 2 * WINDOW_LANES) return 0;
            window[k] = start;
            for (l = 0; l < WINDOW_LANES; l++) lane[k + l] = index[k + l] - start;
        }
    }
    return 1;
}

/* 1 if the interpolations run by windows on this CPU (WINDOWS). */
static int cpu_has_windows(void) {
#if WINDOWS
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f");
#else
    return 0;
#endif
}

/* The range first <= j < end of a section's interior nodes that can touch the wall (empty while
 * first = end), widened to node j if it touches (node_contact) and is interior (a < j < e, a and e
 * the section's end nodes: their contacts are the bodies'). The contact loops and the interpolations
 * they read run over this range only: a node outside it has no normal force, so its impulse is 0. */
static void widen_contact_range(int j, int a, int e, int touches, int *first, int *end) {
    if (!touches || j <= a || j >= e) return;
    if (*end == *first) *first = j;
    *end = j + 1;
}

/* The arrays of cut for a grid of `nodes` nodes (CutCells); 1 if out of memory. */
static int cut_cells_alloc(CutCells *cut, size_t nodes) {
    const size_t pieces = nodes + DS_MAX_SURVEY_POINTS;
    cut->node = (int *)calloc(nodes, sizeof(int));
    cut->section = (int *)calloc(nodes, sizeof(int));
    cut->first = (int *)calloc(nodes + 1, sizeof(int));
    cut->weight = (double *)calloc(pieces, sizeof(double));
    cut->base = (double *)calloc(pieces, sizeof(double));
    cut->curvature = (double *)calloc(pieces, sizeof(double));
    cut->of_node = (int *)calloc(nodes, sizeof(int));
    return !cut->node || !cut->section || !cut->first || !cut->weight || !cut->base || !cut->curvature ||
           !cut->of_node;
}

static void cut_cells_free(CutCells *cut) {
    free(cut->interior_entry);
    free(cut->lane);
    free(cut->node);
    free(cut->section);
    free(cut->first);
    free(cut->weight);
    free(cut->base);
    free(cut->curvature);
    free(cut->of_node);
}

/* A value of the axial nodes' f at torsional node k (linear inside the section). */
static inline double at_torsional(const DsGrid *g, const double *f, int k) {
    const int j = g->from_axial[k];
    const double w = g->from_axial_weight[k];
    return (1 - w) * f[j] + w * f[j + 1];
}

/* The soft-string contact at the torsional nodes (F_N over their cells as at the axial nodes, with
 * w~ there interpolated from the axial nodes) and the interpolations between the two grids. */
static int torsional_contact_build(DsGrid *g, const double *r, const Survey *sv, char *msg, size_t size) {
    const size_t n = (size_t)g->n_nodes, nt = (size_t)g->t_n_nodes;
    int i, k;
    double x0 = 0;
    g->t_contact_base = (double *)calloc(nt, sizeof(double));
    g->t_curvature = (double *)calloc(nt, sizeof(double));
    g->t_held = (double *)calloc(nt, sizeof(double));
    g->omega_at = (double *)calloc(n, sizeof(double));
    g->velocity_at = (double *)calloc(nt, sizeof(double));
    g->force_at = (double *)calloc(nt, sizeof(double));
    g->from_axial = (int *)calloc(nt, sizeof(int));
    g->from_axial_weight = (double *)calloc(nt, sizeof(double));
    g->from_torsional = (int *)calloc(n, sizeof(int));
    g->from_torsional_weight = (double *)calloc(n, sizeof(double));
    g->from_axial_window = (int *)calloc(nt, sizeof(int));
    g->from_torsional_window = (int *)calloc(n, sizeof(int));
    g->from_axial_lane = (long long *)calloc(nt, sizeof(long long));
    g->from_torsional_lane = (long long *)calloc(n, sizeof(long long));
    if (cut_cells_alloc(&g->t_cut, nt) || !g->t_contact_base || !g->t_curvature || !g->t_held || !g->omega_at ||
        !g->velocity_at || !g->force_at || !g->from_axial || !g->from_axial_weight || !g->from_torsional ||
        !g->from_torsional_weight || !g->from_axial_window || !g->from_torsional_window || !g->from_axial_lane ||
        !g->from_torsional_lane) {
        snprintf(msg, size, "out of memory for %d torsional grid nodes", g->t_n_nodes);
        return 1;
    }
    interpolation_build(g, g->first, g->dx, g->t_first, g->t_dx, g->from_axial, g->from_axial_weight);
    interpolation_build(g, g->t_first, g->t_dx, g->first, g->dx, g->from_torsional, g->from_torsional_weight);
    g->windowed = cpu_has_windows() &&
                  windows_build(g, g->t_first, g->n_nodes, g->from_axial, g->from_axial_window, g->from_axial_lane) &&
                  windows_build(g, g->first, g->t_n_nodes, g->from_torsional, g->from_torsional_window,
                                g->from_torsional_lane);
    for (i = 0; i < g->n_sections; i++) {
        double length = REAL(r, SECTION_LENGTH, i);
        double q = REAL(r, SECTION_AREA, i) * (REAL(r, SECTION_DENSITY, i) - r[DS_R_MUD_DENSITY]) * r[DS_R_GRAVITY];
        const int cells = g->t_first[i + 1] - g->t_first[i] - 1;
        g->t_contact_first[i] = g->t_contact_end[i] = g->t_first[i] + 1;
        for (k = g->t_first[i]; k < g->t_first[i + 1]; k++) {
            double x = mesh_depth(k - g->t_first[i], cells, g->t_dx[i], x0, length);
            int touches = node_contact(g, sv, i, q, x0, x, k - g->t_first[i], cells, g->t_dx[i], k, g->t_contact_base,
                                       g->t_curvature, &g->t_cut);
            widen_contact_range(k, g->t_first[i], g->t_first[i + 1] - 1, touches, &g->t_contact_first[i],
                                &g->t_contact_end[i]);
        }
        x0 += length;
    }
    return 0;
}

/* Moves node j's one-piece contact (base[j], curvature[j]) of section i into cut (cut_contacts takes its impulse;
 * see mixed_contacts). */
static void move_to_cut(CutCells *cut, int i, int j, double *base, double *curvature) {
    const int at = cut->first[cut->count];
    cut->node[cut->count] = j;
    cut->section[cut->count] = i;
    cut->of_node[j] = ++cut->count;
    cut->weight[at] = 1;
    cut->base[at] = base[j];
    cut->curvature[at] = curvature[j];
    cut->first[cut->count] = at + 1;
    base[j] = curvature[j] = 0;
}

/* 1 if a survey point cuts node j's cell (its contact is in cut in more than one piece, node_contact). */
static int cell_is_cut(const CutCells *cut, int j) {
    const int s = cut->of_node[j] - 1;
    return s >= 0 && cut->first[s + 1] - cut->first[s] > 1;
}

/* The interior nodes of one grid (first .. end of each section, contacts base and curvature, cut) that can touch
 * the wall and interpolate from a node of the other grid (index[j] and index[j] + 1) whose cell a survey point
 * cuts (other): their contacts too go to cut_contacts (friction.c), whose sliding direction takes the node's own
 * wall change, not the other grid's nodes' (own_omega, own_velocity: the two grids' cells hold the curvature
 * jump in different proportions). A node whose own cell is cut is there already. */
static void mixed_contacts(const int *first, const int *end, int n_sections, const int *index, const CutCells *other,
                           double *base, double *curvature, CutCells *cut) {
    int i, j;
    for (i = 0; i < n_sections; i++)
        for (j = first[i]; j < end[i]; j++)
            if (!cut->of_node[j] && (cell_is_cut(other, index[j]) || cell_is_cut(other, index[j] + 1)) &&
                (base[j] != 0 || curvature[j] != 0))
                move_to_cut(cut, i, j, base, curvature);
}

static void mobilities_build(DsGrid *g); /* friction.c: the sections' constants of the wall impulse */
static int cut_lanes_build(const DsGrid *g, const int *first, int torsional, CutCells *cut); /* friction.c */

/* The soft-string contact of each node (Johancsik et al. 1984): F_N = |q_b sin(theta) + w theta'|
 * with w (compression positive) = -T, from the buoyed weight per length q_b and the survey, the mean
 * over the node's cell (cell_pieces); with w = w~ + W_g, F_N = |contact_base + w~ theta'| on each
 * piece, w~ the node's. */
static int contact_build(DsGrid *g, const double *r, const Survey *sv, char *msg, size_t size) {
    int i, j;
    double x0 = 0;
    g->contact_base = (double *)calloc((size_t)g->n_nodes, sizeof(double));
    g->curvature = (double *)calloc((size_t)g->n_nodes, sizeof(double));
    g->held = (double *)calloc((size_t)g->n_nodes, sizeof(double));
    if (cut_cells_alloc(&g->cut, (size_t)g->n_nodes) || !g->contact_base || !g->curvature || !g->held) {
        snprintf(msg, size, "out of memory for %d grid nodes", g->n_nodes);
        return 1;
    }
    for (i = 0; i < g->n_sections; i++) {
        double length = REAL(r, SECTION_LENGTH, i);
        double q = REAL(r, SECTION_AREA, i) * (REAL(r, SECTION_DENSITY, i) - r[DS_R_MUD_DENSITY]) * r[DS_R_GRAVITY];
        g->contact_first[i] = g->contact_end[i] = g->first[i] + 1;
        for (j = g->first[i]; j < g->first[i + 1]; j++) {
            const int cells = g->first[i + 1] - g->first[i] - 1;
            double x = mesh_depth(j - g->first[i], cells, g->dx[i], x0, length);
            int touches = node_contact(g, sv, i, q, x0, x, j - g->first[i], cells, g->dx[i], j, g->contact_base,
                                       g->curvature, &g->cut);
            widen_contact_range(j, g->first[i], g->first[i + 1] - 1, touches, &g->contact_first[i],
                                &g->contact_end[i]);
        }
        x0 += length;
    }
    if (g->torsion && torsional_contact_build(g, r, sv, msg, size)) return 1;
    if (g->torsion) {
        mixed_contacts(g->contact_first, g->contact_end, g->n_sections, g->from_torsional, &g->t_cut, g->contact_base,
                       g->curvature, &g->cut);
        mixed_contacts(g->t_contact_first, g->t_contact_end, g->n_sections, g->from_axial, &g->cut,
                       g->t_contact_base, g->t_curvature, &g->t_cut);
    }
    g->mu_static = r[DS_R_SIDE_FRICTION_STATIC];
    g->mu_kinetic = r[DS_R_SIDE_FRICTION_KINETIC];
    g->static_speed2 = r[DS_R_SIDE_FRICTION_VELOCITY] * r[DS_R_SIDE_FRICTION_VELOCITY];
    mobilities_build(g);
    if (cut_lanes_build(g, g->first, 0, &g->cut) || (g->torsion && cut_lanes_build(g, g->t_first, 1, &g->t_cut))) {
        snprintf(msg, size, "out of memory for the %d and %d cut cells' contacts", g->cut.count, g->t_cut.count);
        return 1;
    }
    return 0;
}

/* Parameters each in range can still give products beyond the range of a double: 1 (with
 * a message) if a constant of the grid is not finite, or zero where the scheme divides. */
static int grid_out_of_range(const DsGrid *g, char *msg, size_t size) {
    int i;
    for (i = 0; i < g->n_sections; i++) {
        double Z = g->impedance[i], mass = g->mass_per_length[i], stiffness = g->axial_stiffness[i];
        if (!(Z > 0 && isfinite(Z) && mass > 0 && isfinite(mass) && stiffness > 0 && isfinite(stiffness) &&
              isfinite(g->kappa[i]))) {
            snprintf(msg, size, "section[%d]: A sqrt(E rho) = %g N s/m, A rho = %g kg/m, A E = %g N, k dt/2 = %g "
                     "(allowed: finite, > 0)", i + 1, Z, mass, stiffness, g->kappa[i]);
            return 1;
        }
    }
    for (i = 0; i < g->n_nodes; i++) {
        if (!isfinite(g->gravity_load[i])) {
            snprintf(msg, size, "the buoyed weight of the string is not finite (%g N at node %d)", g->gravity_load[i],
                     i);
            return 1;
        }
    }
    if (!(isfinite(g->gravity_at_bit) && isfinite(g->damping_load) && isfinite(g->cutting_factor) &&
          isfinite(g->bha_mass / g->dt))) {
        snprintf(msg, size, "weight at the bit %g N, string damping %g N s/m, bit_radius bit_zeta %g m and "
                 "bha_mass/dt %g kg/s must be finite", g->gravity_at_bit, g->damping_load, g->cutting_factor,
                 g->bha_mass / g->dt);
        return 1;
    }
    return 0;
}

static int grid_build(DsGrid *g, const double *r, const int *k, const int *b, char *msg, size_t size) {
    int n, i, j, cells, ncells[DS_MAX_SECTIONS];
    double tau[DS_MAX_SECTIONS], total = 0, rho_mud, gravity, above = 0, x0 = 0, tvd0;
    Survey sv;

    memset(g, 0, sizeof *g);
    if (check_parameters(r, k, b, msg, size)) return 1;
    n = g->n_sections = k[DS_I_N_SECTIONS];
    cells = k[DS_I_CELLS];
    rho_mud = r[DS_R_MUD_DENSITY];
    gravity = r[DS_R_GRAVITY];
    sv.n = k[DS_I_N_SURVEY];
    sv.md = &r[DS_R_SURVEY_MD];
    sv.inclination = &r[DS_R_SURVEY_INCLINATION];

    for (i = 0; i < n; i++) {
        double c = fmu_sqrt(REAL(r, SECTION_YOUNGS_MODULUS, i) / REAL(r, SECTION_DENSITY, i));
        tau[i] = REAL(r, SECTION_LENGTH, i) / c;
        total += tau[i];
        if (!(tau[i] > 0 && isfinite(total))) { /* E/rho or length/c beyond the range of a double */
            snprintf(msg, size, "section[%d]: travel time length/sqrt(E/rho) = %g s is out of range (allowed: "
                     "finite, > 0, and so are E/rho and the sum over the sections)", i + 1, tau[i]);
            return 1;
        }
    }
    if (choose_grid(tau, n, cells, ncells, &g->dt)) {
        snprintf(msg, size, "cells = %d is too few for %d sections with these travel times", cells, n);
        return 1;
    }
    g->first[0] = 0;
    for (i = 0; i < n; i++) g->first[i + 1] = g->first[i] + ncells[i] + 1;
    g->n_nodes = g->first[n];
    g->travel_time = total;

    g->gravity_load = (double *)calloc((size_t)g->n_nodes, sizeof(double));
    if (!g->gravity_load) {
        snprintf(msg, size, "out of memory for %d grid nodes", g->n_nodes);
        return 1;
    }
    tvd0 = 0;
    for (i = 0; i < n; i++) {
        double E = REAL(r, SECTION_YOUNGS_MODULUS, i), rho = REAL(r, SECTION_DENSITY, i);
        double A = REAL(r, SECTION_AREA, i), length = REAL(r, SECTION_LENGTH, i);
        int ni = g->first[i + 1] - g->first[i] - 1;
        double weight = A * (rho - rho_mud) * gravity; /* buoyed weight per unit vertical depth, N/m */
        g->impedance[i] = A * fmu_sqrt(E * rho);
        g->dx[i] = length / ni;
        g->cfl[i] = g->dt * ni / tau[i];
        if (fmu_fabs(g->cfl[i] - 1) < 1e-12) g->cfl[i] = 1; /* the section that sets dt, exactly */
        g->kappa[i] = 0.5 * REAL(r, SECTION_DAMPING, i) * g->dt;
        g->mass_per_length[i] = A * rho;
        g->axial_stiffness[i] = A * E;
        g->damping_load += A * rho * REAL(r, SECTION_DAMPING, i) * length;
        for (j = 0; j <= ni; j++) {
            double x = mesh_depth(j, ni, g->dx[i], x0, length);
            g->gravity_load[g->first[i] + j] = above + weight * (survey_cos_integral(&sv, x) - tvd0);
        }
        x0 += length;
        tvd0 = survey_cos_integral(&sv, x0);
        above = g->gravity_load[g->first[i + 1] - 1];
    }
    {
        double rho_last = REAL(r, SECTION_DENSITY, n - 1);
        g->bha_weight_buoyed = (1 - rho_mud / rho_last) * r[DS_R_BHA_MASS] * gravity;
        g->gravity_at_bit = above + g->bha_weight_buoyed * fmu_cos(survey_inclination(&sv, x0));
    }
    g->bha_mass = r[DS_R_BHA_MASS];
    bit_build(g, r, k);
    g->bha_normal = b[DS_B_BHA_WALL_CONTACT] ? g->bha_weight_buoyed * fmu_sin(survey_inclination(&sv, x0)) : 0;
    g->velocity_top = k[DS_I_TOP_BOUNDARY] == 1;
    g->imposed_speed = k[DS_I_TOP_DRIVE_MODE] == 1;
    g->drawworks_stiffness = r[DS_R_DRAWWORKS_STIFFNESS];
    g->drawworks_mass = r[DS_R_DRAWWORKS_MASS];
    g->torque_max = r[DS_R_TOP_DRIVE_TORQUE_MAX];
    g->power_max = r[DS_R_TOP_DRIVE_POWER_MAX];
    g->torsion = b[DS_B_TORSION] ? 1 : 0;
    if (g->torsion && torsion_build(g, r, msg, size)) return 1;
    g->friction = r[DS_R_SIDE_FRICTION_STATIC] > 0;
    if (grid_out_of_range(g, msg, size)) return 1;
    return g->friction && contact_build(g, r, &sv, msg, size);
}

static void grid_free(DsGrid *g) {
    free(g->gravity_load);
    free(g->contact_base);
    free(g->curvature);
    free(g->held);
    cut_cells_free(&g->cut);
    cut_cells_free(&g->t_cut);
    free(g->t_contact_base);
    free(g->t_curvature);
    free(g->t_held);
    free(g->omega_at);
    free(g->velocity_at);
    free(g->force_at);
    free(g->from_axial);
    free(g->from_axial_weight);
    free(g->from_torsional);
    free(g->from_torsional_weight);
    free(g->from_axial_window);
    free(g->from_torsional_window);
    free(g->from_axial_lane);
    free(g->from_torsional_lane);
    memset(g, 0, sizeof *g);
}
