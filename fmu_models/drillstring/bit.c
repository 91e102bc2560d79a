/* The bit's boundary condition (part of model.c's translation unit): the BHA's balance (7)
 * with the bit law (8) of the axial model (docs/model.md, "The bit"), and with torsion the
 * coupled axial and rotary balances with the weight and torque on bit of Detournay and
 * Defourny (1992), sticking and lift-off (paper section 7.2; docs/model.md, "The bit (7.2)"). */

static double cutting_coefficient(const DsGrid *g, const DsInputs *in) {
    return g->cutting_factor * in->intrinsic_energy / in->bit_omega; /* a zeta eps / omega, N s/m */
}

/* Bit of the axial model (7)-(8), trapezoidal in time:
 * Mb dv/dt = -w_f - (a zeta eps/omega) v + w~(L) + W_g(L) + W_bha, w~(L) = Z (P - v).
 * Returns the damping loss of P; *work the work of the bit law over the step (the
 * trapezoidal mean force times the mean velocity, which the BHA's energy balance takes). */
static double step_bit(const DsGrid *g, const DsInputs *in, const double *P, const double *M, double *Pnb,
                       double *Mnb, double *work) {
    const int b = g->n_nodes - 1, s = g->n_sections - 1;
    const double lam = g->cfl[s], kap = g->kappa[s], Z = g->impedance[s];
    const double K = cutting_coefficient(g, in), mdt = g->bha_mass / g->dt;
    const double load = g->gravity_at_bit - g->friction_weight;
    double v_old = 0.5 * (P[b] + M[b]);
    double force_old = -K * v_old + 0.5 * Z * (P[b] - M[b]) + load;
    double Pa = foot(lam, P[b], P[b - 1]);
    double va = 0.5 * (Pa + foot(lam, M[b], M[b - 1]));
    double alpha = Pa - kap * va; /* P_new = alpha - kap v_new */
    double v = (mdt * v_old + 0.5 * force_old + 0.5 * (load + Z * alpha)) / (mdt + 0.5 * (K + Z * (1 + kap)));
    *Pnb = alpha - kap * v;
    *Mnb = 2 * v - *Pnb;
    *work = g->dt * 0.5 * (v + v_old) * (g->friction_weight + 0.5 * K * (v + v_old));
    return damping_loss(Pa, *Pnb);
}

/* The bit law with torsion: the weight and torque on bit, and the motion they leave. */
typedef struct {
    double v, omega;           /* m/s, rad/s */
    double weight, torque;     /* N, N m: on the bit from the rock */
    double cut;                /* m/rad: depth of cut per radian */
    BitMode mode;
    int held;                  /* the motions the rock holds: 1 axial, 2 rotary */
} BitResult;

/* The rotation of a bit that does not cut: it turns forward against the torque `forward` if the
 * holding torque Aw/Bw exceeds it, backward against `backward` if -Aw/Bw exceeds that, and
 * sticks (Omega = 0, the rock holds the rotation) in between. */
static void rotary_contact(BitResult *r, double forward, double backward, double Aw, double Bw) {
    const double hold_t = Aw / Bw;
    if (hold_t > forward) {
        r->torque = forward;
        r->omega = Aw - Bw * forward;
        r->mode = BIT_ROTATING;
        r->held &= 1;
    } else if (hold_t < -backward) {
        r->torque = -backward;
        r->omega = Aw + Bw * backward;
        r->mode = BIT_ROTATING;
        r->held &= 1;
    } else {
        r->torque = hold_t;
        r->omega = 0;
        r->mode = BIT_STUCK;
        r->held |= 2;
    }
}

/* The bit on the hole bottom, implicit in the new time: the trial relations v = Av - Bv W,
 * Omega = Aw - Bw T (the BHA's inertia and the arriving waves) closed by the rock.
 * Cutting (Detournay and Defourny 1992, the paper's (8) for W): W = w_f + a zeta eps d,
 * T = mu gamma a w_f / 2 + a^2 eps d / 2, with v = d Omega; eliminating v and Omega leaves
 * the quadratic Bw Kt d^2 - (Omega0 + Bv Kw) d + v0 = 0 (v0, Omega0 the velocities under the
 * friction parts alone), whose smaller root is the cut that continues the motion. As d grows
 * from 0, v = v0 - Bv Kw d and Omega = Omega0 - Bw Kt d fall along a line. If v reaches 0
 * first, the line crosses v = d Omega once: there is exactly one cut with v > 0 and Omega > 0
 * when the weight that holds the bit still, W_h = Av/Bv, exceeds w_f and the torque that holds
 * it still, T_h = Aw/Bw, exceeds the static limit T_s(W_h) = mu gamma a w_f / 2 + (a / (2 zeta))
 * (W_h - w_f): the torque the bit transmits while cutting under W_h, whatever its speed. Then the
 * bit cannot stick (T_h is beyond the static limit) and cuts. If Omega reaches 0 first (T_h <=
 * T_s(W_h): for the cut's own state, a cut deeper than (Bv / Bw) (2 zeta / a), which a soft rock
 * under a large weight reaches), the quadratic has either no root with Omega > 0 or two; then
 * the rock could also hold the bit. A bit that moved down and forward in the last step
 * (`moving`: it cut, or it lands from free flight) goes on with the smaller root, the
 * continuation of its motion (the law's forces are finite at any v, Omega > 0: no impact stops
 * it), and one that did not (held, at rest, on its wear flats) stays held until T_h reaches T_s.
 * Otherwise the bit cannot cut: the rock holds it axially (v = 0, W = W_h); it turns forward
 * with the contact torque mu gamma a min(W_h, w_f)/2 if T_h exceeds T_s (possible only for
 * W_h <= w_f), backward with mu gamma a W_h / 2 if -T_h exceeds that, and sticks (Omega = 0,
 * T = T_h) in between. W_h < 0 lifts the bit off (W = T = 0). */
static BitResult bit_law(const DsGrid *g, double eps, double Av, double Bv, double Aw, double Bw, int moving) {
    const double wf = g->friction_weight, tf = g->friction_torque;
    const double hold_w = Av / Bv, hold_t = Aw / Bw;
    BitResult r = {0, 0, 0, 0, 0, BIT_STUCK, 3};
    double forward, backward;
    if (hold_w < 0) {
        r.v = Av;
        r.omega = Aw;
        r.mode = BIT_OFF_BOTTOM;
        r.held = 0;
        return r;
    }
    if (hold_w > wf) {
        const double kw = g->cutting_factor * eps, kt = g->torque_factor * eps;
        const double v0 = Av - Bv * wf, om0 = Aw - Bw * tf;
        const double alpha = Bw * kt, beta = om0 + Bv * kw, disc = beta * beta - 4 * alpha * v0;
        const int beyond_static = hold_t - tf > g->cutting_torque_per_weight * (hold_w - wf);
        /* beyond the static limit the root exists (disc >= 0 but for round-off); short of it only with disc >= 0 */
        const int root = beyond_static || (moving && disc >= 0);
        double d = 2 * v0 / (beta + fmu_sqrt(disc > 0 ? disc : 0));
        double om = om0 - alpha * d;
        if (root && om > 0 && d * om > 0) {
            r.cut = d;
            r.omega = om;
            r.v = d * om;
            r.weight = kw * d + wf;
            r.torque = kt * d + tf;
            r.mode = BIT_CUTTING;
            r.held = 0;
            return r;
        }
    }
    r.weight = hold_w;
    forward = g->contact_torque_per_weight * (hold_w < wf ? hold_w : wf) +
              g->cutting_torque_per_weight * (hold_w > wf ? hold_w - wf : 0);
    backward = g->contact_torque_per_weight * hold_w;
    rotary_contact(&r, forward, backward, Aw, Bw);
    return r;
}

/* The regenerative law (Aarsnes and van de Wouw 2019, after Richard, Germay and Detournay 2007;
 * docs/model.md, "The regenerative bit law"), implicit in the new time like bit_law. The depth
 * of cut per radian at the step's end is d = d0 + q v (d0 from the bit's depth and the surface
 * the previous blade left, q = N dt / (4 pi): the trapezoidal advance of the bit). The bit is
 * off bottom when it stays above that surface in free flight (d0 + q Av <= 0). It cuts (v > 0,
 * Omega > 0, d > 0) with full wear-flat contact: W = kw d + W_f, T = kt d + T_f. Otherwise the
 * rock holds it axially (v = 0, or the landing speed that brings it onto the surface) with the
 * weight W = (Av - v)/Bv, of which kw d+ is the cutters' and the rest the wear flats' (g =
 * contact/W_f, partial at rest) - unless the string pulls harder than the cutters hold, when it
 * rises with the cutters' force kw d alone (g = 0). A bit that does not cut turns forward
 * against the torque it transmits under W while cutting, backward against the wear flats'
 * friction on all of W (no cutting backward), or sticks (rotary_contact). */
static BitResult regenerative_law(const DsGrid *g, double eps, double d0, double q, double Av, double Bv, double Aw,
                                  double Bw) {
    const double kw = g->cutting_factor * eps, kt = g->torque_factor * eps, wf = g->friction_weight;
    const double cw = g->contact_torque_per_weight;
    BitResult r = {Av, Aw, 0, 0, 0, BIT_OFF_BOTTOM, 0};
    double d, v_rest, contact;
    if (!(d0 + q * Av > 0)) return r;
    d = (d0 + q * (Av - Bv * wf)) / (1 + q * Bv * kw);
    r.v = Av - Bv * (kw * d + wf);
    r.omega = Aw - Bw * (kt * d + g->friction_torque);
    if (d > 0 && r.v > 0 && r.omega > 0) {
        r.cut = d;
        r.weight = kw * d + wf;
        r.torque = kt * d + g->friction_torque;
        r.mode = BIT_CUTTING;
        return r;
    }
    v_rest = d0 < 0 ? -d0 / q : 0;
    r.cut = d0 > 0 ? d0 : 0;
    r.weight = (Av - v_rest) / Bv;
    if (r.weight >= kw * r.cut) {
        r.v = v_rest;
        r.held = 1;
    } else {
        r.cut = (d0 + q * Av) / (1 + q * Bv * kw);
        r.weight = kw * r.cut;
        r.v = Av - Bv * r.weight;
    }
    contact = r.weight - kw * r.cut;
    rotary_contact(&r, kt * r.cut + cw * (contact < wf ? contact : wf) +
                           g->cutting_torque_per_weight * (contact > wf ? contact - wf : 0),
                   cw * r.weight, Aw, Bw);
    return r;
}

/* The history's slot of sample k (k mod HISTORY_RING, for k of either sign). */
static int history_slot(double k) {
    long long i = (long long)k % HISTORY_RING;
    return (int)(i < 0 ? i + HISTORY_RING : i);
}

/* The bit's depth when its forward angle was psi: linear between the history's samples; before
 * the ring's oldest sample the oldest, beyond its newest the newest (the bit then turned more
 * than a blade angle in a step). */
static double history_depth(const DsGrid *g, const double *S, const double *H, double psi) {
    const double last = S[S_HISTORY_LAST], oldest = last - (HISTORY_RING - 1);
    double x = psi / g->sample_angle, k = fmu_floor(x);
    if (k > last - 1) {
        k = last - 1;
        x = last;
    } else if (k < oldest) {
        k = x = oldest;
    }
    return H[history_slot(k)] + (x - k) * (H[history_slot(k + 1)] - H[history_slot(k)]);
}

/* Adds the samples of a step from (angle a0, depth z0) to (a1, z1), linear between them, and
 * moves the history's last index. */
static void history_record(const DsGrid *g, double *S, double *H, double a0, double z0, double a1, double z1) {
    double k = S[S_HISTORY_LAST] + 1, end = fmu_floor(a1 / g->sample_angle);
    if (k < end - (HISTORY_RING - 1)) k = end - (HISTORY_RING - 1);
    for (; k <= end; k++) H[history_slot(k)] = z0 + (k * g->sample_angle - a0) / (a1 - a0) * (z1 - z0);
    if (end > S[S_HISTORY_LAST]) S[S_HISTORY_LAST] = end;
}

/* The regenerative law over one step: the surface the previous blade left is the bit's depth one
 * blade angle 2 pi / N back along its forward angle, at the angle the bit reaches at the step's
 * end (trapezoidal in max(Omega, 0); predicted with the old speed, then corrected once with the
 * law's). Writes the bit's new depth and angle into S_new (and the step's samples into H_new
 * unless NULL). */
static BitResult regenerative_step(const DsGrid *g, const DsInputs *in, const DsState *old, double *S_new,
                                   double *H_new, double v_old, double om_old, double Av, double Bv, double Aw,
                                   double Bw) {
    const double *S = old->S, dt = g->dt, blade = 2 * FMU_PI / g->blades, per_radian = g->blades / (2 * FMU_PI);
    const double q = 0.25 * g->blades * dt / FMU_PI, fwd_old = om_old > 0 ? om_old : 0;
    double angle = S[S_BIT_ANGLE] + dt * fwd_old, z_half = S[S_BIT_POSITION] + 0.5 * dt * v_old;
    BitResult r = regenerative_law(g, in->intrinsic_energy,
                                   per_radian * (z_half - history_depth(g, S, old->H, angle - blade)), q, Av, Bv,
                                   Aw, Bw);
    angle = S[S_BIT_ANGLE] + 0.5 * dt * (fwd_old + (r.omega > 0 ? r.omega : 0));
    r = regenerative_law(g, in->intrinsic_energy, per_radian * (z_half - history_depth(g, S, old->H, angle - blade)),
                         q, Av, Bv, Aw, Bw);
    angle = S[S_BIT_ANGLE] + 0.5 * dt * (fwd_old + (r.omega > 0 ? r.omega : 0));
    S_new[S_BIT_POSITION] = z_half + 0.5 * dt * r.v;
    S_new[S_BIT_ANGLE] = angle;
    if (H_new && angle > S[S_BIT_ANGLE])
        history_record(g, S_new, H_new, S[S_BIT_ANGLE], S[S_BIT_POSITION], angle, S_new[S_BIT_POSITION]);
    return r;
}

/* The bit law of bit_law by the trapezoidal rule on the rock's forces, for a bit that cut through the
 * last step: the balances v = Av - Bv (W_old + W) / 2, Omega = Aw - Bw (T_old + T) / 2 are bit_law's
 * trial relations with Av - Bv W_old / 2, Bv / 2 (and the same for the rotation). Kept when the bit
 * still cuts (the smooth regime, second order in dt); otherwise the rock's forces are implicit at the
 * step's end (backward Euler), which keeps stick, lift-off and backward turning set-valued and free of
 * the trapezoid's oscillation of a constraint force. `moving`: the bit moved down and forward in the
 * last step (bit_law). *mean_weight, *mean_torque: the rock's forces the step applies (their trapezoidal
 * mean, or the end value), which its work takes. */
static BitResult cutting_step(const DsGrid *g, const double *S, double eps, double Av, double Bv, double Aw,
                              double Bw, int moving, double *mean_weight, double *mean_torque) {
    const double w_old = S[S_WEIGHT_ON_BIT], t_old = S[S_TORQUE_ON_BIT];
    BitResult r;
    if (S[S_BIT_MODE] == BIT_CUTTING) {
        r = bit_law(g, eps, Av - 0.5 * Bv * w_old, 0.5 * Bv, Aw - 0.5 * Bw * t_old, 0.5 * Bw, moving);
        if (r.mode == BIT_CUTTING) {
            *mean_weight = 0.5 * (w_old + r.weight);
            *mean_torque = 0.5 * (t_old + r.torque);
            return r;
        }
    }
    r = bit_law(g, eps, Av, Bv, Aw, Bw, moving);
    *mean_weight = r.weight;
    *mean_torque = r.torque;
    return r;
}

/* The bit node with torsion: the BHA's axial and rotary balances (7) (trapezoidal in the
 * string's force and torque; in the rock's while the bit cuts, else implicit in them, which may
 * be set-valued: cutting_step), the bit law on bottom, free flight off bottom (the BHA moves
 * under the string and gravity), landing where the hole bottom is (tracked: it deepens only
 * while the bit cuts). Writes the bit node's new invariants and the bit's scalars of S_new;
 * returns the damping losses. */
static void step_bit_torsion(const DsGrid *g, const DsInputs *in, const DsState *old, double *Pnb, double *Mnb,
                             double *Ptnb, double *Mtnb, double *S_new, double *H_new, double *loss, double *loss_t) {
    const int b = g->n_nodes - 1, bt = g->t_n_nodes - 1, s = g->n_sections - 1;
    const double dt = g->dt, *S = old->S;
    const double lam = g->cfl[s], kap = g->kappa[s], Z = g->impedance[s];
    const double lt = g->t_cfl[s], kt = g->t_kappa[s], Zt = g->t_impedance[s];
    double Pa = foot(lam, old->P[b], old->P[b - 1]);
    double alpha = Pa - kap * 0.5 * (Pa + foot(lam, old->M[b], old->M[b - 1]));
    double Pta = foot(lt, old->Pt[bt], old->Pt[bt - 1]);
    double alpha_t = Pta - kt * 0.5 * (Pta + foot(lt, old->Mt[bt], old->Mt[bt - 1]));
    double v_old = 0.5 * (old->P[b] + old->M[b]), om_old = 0.5 * (old->Pt[bt] + old->Mt[bt]);
    double Dv = g->bha_mass / dt + 0.5 * Z * (1 + kap), Dw = g->bha_inertia / dt + 0.5 * Zt * (1 + kt);
    double Av = (g->bha_mass / dt * v_old + 0.25 * Z * (old->P[b] - old->M[b]) + 0.5 * Z * alpha +
                 g->gravity_at_bit) / Dv;
    double Aw = (g->bha_inertia / dt * om_old + 0.25 * Zt * (old->Pt[bt] - old->Mt[bt]) + 0.5 * Zt * alpha_t) / Dw;
    double depth = S[S_BIT_POSITION], hole = S[S_HOLE_DEPTH];
    int on = S[S_ON_BOTTOM] != 0 || depth + Av * dt >= hole; /* on bottom, or landing in this step */
    BitResult r = {Av, Aw, 0, 0, 0, BIT_OFF_BOTTOM, 0};
    double mean_weight = 0, mean_torque = 0;
    if (g->regenerative) {
        r = regenerative_step(g, in, old, S_new, H_new, v_old, om_old, Av, 1 / Dv, Aw, 1 / Dw);
        mean_weight = r.weight;
        mean_torque = r.torque;
    } else {
        if (on)
            r = cutting_step(g, S, in->intrinsic_energy, Av, 1 / Dv, Aw, 1 / Dw, v_old > 0 && om_old > 0, &mean_weight,
                             &mean_torque);
        if (r.mode == BIT_OFF_BOTTOM) {
            depth += r.v * dt;
        } else {
            hole += r.v * dt; /* v > 0 only while cutting */
            depth = hole;
        }
        S_new[S_BIT_POSITION] = depth;
        S_new[S_HOLE_DEPTH] = hole;
    }
    *Pnb = alpha - kap * r.v;
    *Mnb = 2 * r.v - *Pnb;
    *Ptnb = alpha_t - kt * r.omega;
    *Mtnb = 2 * r.omega - *Ptnb;
    S_new[S_ON_BOTTOM] = r.mode != BIT_OFF_BOTTOM;
    S_new[S_BIT_HELD] = r.held;
    S_new[S_WEIGHT_ON_BIT] = r.weight;
    S_new[S_TORQUE_ON_BIT] = r.torque;
    S_new[S_DEPTH_OF_CUT] = r.cut;
    S_new[S_BIT_MODE] = r.mode;
    S_new[S_BIT_ENERGY] = S[S_BIT_ENERGY] + dt * 0.5 * (mean_weight * (r.v + v_old) + mean_torque * (r.omega + om_old));
    *loss = damping_loss(Pa, *Pnb);
    *loss_t = damping_loss(Pta, *Ptnb);
}
