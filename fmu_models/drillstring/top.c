/* The top's boundary conditions (part of model.c's translation unit): the imposed top force
 * (eq. 6; docs/model.md, "The top") and, with torsion, the top drive, a rotary inertia
 * turned by a PI speed controller (paper section 7.2; docs/model.md, "Torsion"). */

/* 1 for the rigid velocity top (top_boundary = 1 without a drawworks compliance): v(t,0) is the
 * setpoint whatever the forces, the top node's axial mass infinite (its wall force goes to the hook). */
static int rigid_velocity_top(const DsGrid *g) { return g->velocity_top && !(g->drawworks_stiffness > 0); }

/* The mass (kg) that moves with the top node outside the string: the hook block's, drawworks_mass m_d, on the
 * drawworks line; none with the force top (and the rigid velocity top's is infinite: rigid_velocity_top). It
 * and the top node's half cell are one body in the wall's Coulomb step (top_body). */
static double hook_block_mass(const DsGrid *g) {
    return g->velocity_top && g->drawworks_stiffness > 0 ? g->drawworks_mass : 0;
}

/* The velocity top through the drawworks: the hook block (drawworks_mass m_d, with the string top)
 * hangs from a line of stiffness k_d (drawworks_stiffness) whose far end moves at the setpoint V.
 * With e the line's stretch beyond the start's (de/dt = V - v) and F0 the start's hook force, the
 * block's balance is m_d dv/dt = F0 + k_d e - w~(0) (w~(0) the string's compression), the string
 * closing it as at the top drive: w~(0) = Z ((1 + kap) v - gamma), M(0) = gamma - kap v. Both by
 * the trapezoidal rule, V's integral over the step exact (its step mean); returns the block's new
 * speed v and writes e. The wall's impulse then moves the block with the top node's half cell, one body
 * (top_body), as the top drive's inertia in rotation; F0 is the start's hook_force (hook_wall_force). */
static double drawworks_step(const DsGrid *g, const DsInputs *in, const double *P, const double *M, const double *S,
                             double *S_new, double gamma) {
    const double Z = g->impedance[0], kap = g->kappa[0], dt = g->dt, k = g->drawworks_stiffness;
    const double mdt = g->drawworks_mass / dt, v_old = 0.5 * (P[0] + M[0]), w_old = 0.5 * Z * (P[0] - M[0]);
    const double e = S[S_DRAWWORKS_STRETCH], F0 = S[S_DRAWWORKS_FORCE];
    double v = (mdt * v_old + F0 + k * e - 0.5 * w_old + 0.5 * k * dt * (in->top_velocity_mean - 0.5 * v_old) +
                0.5 * Z * gamma) /
               (mdt + 0.25 * k * dt + 0.5 * Z * (1 + kap));
    S_new[S_DRAWWORKS_STRETCH] = e + dt * (in->top_velocity_mean - 0.5 * (v_old + v));
    return v;
}

/* Top (6): w~(0) = w0, so P = M + 2 w0 / Z and v = M + w0 / Z; or, with the velocity top,
 * v(0) = V imposed (the hook speed), so P = 2 V - M and w~(0) = Z (V - M) is the reaction. The
 * arriving M = Mb - kap (vb + v) by the trapezoidal damping. With a drawworks compliance the
 * velocity top's speed is the hook block's (drawworks_step). Returns the damping loss of M. */
static double step_top(const DsGrid *g, const DsInputs *in, const double *P, const double *M, const double *S,
                       double *S_new, double *Pn0, double *Mn0) {
    const double lam = g->cfl[0], kap = g->kappa[0], Z = g->impedance[0];
    double Mb = foot(lam, M[0], M[1]);
    double vb = 0.5 * (foot(lam, P[0], P[1]) + Mb);
    if (g->velocity_top) {
        double v = rigid_velocity_top(g) ? in->top_velocity : drawworks_step(g, in, P, M, S, S_new, Mb - kap * vb);
        *Mn0 = Mb - kap * (vb + v);
        *Pn0 = 2 * v - *Mn0;
    } else {
        *Mn0 = (Mb - kap * vb - kap * in->top_force / Z) / (1 + kap);
        *Pn0 = *Mn0 + 2 * in->top_force / Z;
    }
    return damping_loss(Mb, *Mn0);
}

/* The motor's largest torque when it is asked for `demand` at speed om: T_max, and where it
 * drives the rotation (demand om > 0) at most P_max / |om|; each limit where set (> 0), HUGE_VAL
 * without either. Braking is limited by T_max only. */
static double motor_limit(const DsGrid *g, double demand, double om) {
    double limit = g->torque_max > 0 ? g->torque_max : HUGE_VAL;
    if (g->power_max > 0 && demand * om > 0 && g->power_max < limit * fmu_fabs(om)) limit = g->power_max / fmu_fabs(om);
    return limit;
}

/* The top drive's speed at the step's end with the motor at its limit in the direction sign
 * (+-1): slope om = rest + T/2 (rest: the terms of the trapezoid without the new motor torque;
 * slope = I_td/dt + Zt (1 + kap)/2), T = sign T_max, or where that is beyond the power,
 * T = sign P_max/|om| with sign om > 0: slope om^2 - rest om - P_max/2 = 0. om_free is the speed
 * the controller alone would give (its sign tells driving from braking). */
static double saturated_speed(const DsGrid *g, double sign, double rest, double slope, double om_free) {
    double om = g->torque_max > 0 ? (rest + 0.5 * sign * g->torque_max) / slope : om_free;
    if (!(g->power_max > 0) || sign * om_free <= 0 || (g->torque_max > 0 && g->torque_max * fmu_fabs(om) <= g->power_max))
        return om;
    return (rest + sign * fmu_sqrt(rest * rest + 2 * slope * g->power_max)) / (2 * slope);
}

/* The PI controller's torque at speed om with integral e, limited by the motor (motor_limit). */
static double motor_torque(const DsGrid *g, double set, double om, double e) {
    double demand = g->kp * (set - om) + g->ki * e, limit = motor_limit(g, demand, om);
    return demand > limit ? limit : (demand < -limit ? -limit : demand);
}

/* Torsional top: the top drive, a rotary inertia I_td driven by a PI speed controller,
 * I_td dOmega/dt = T_m - tau(t,0), T_m = kp (setpoint - Omega) + ki e, de/dt = setpoint - Omega,
 * all by the trapezoidal rule, except that the setpoint's integral over the step is exact: its
 * step mean S (ModelValues.means), so the rule takes the setpoint 2 S - set at the step's start and
 * set at its end (second order for a smooth setpoint; exact for one held from a communication point
 * inside the step); Omega(t,0) is the top drive's. The arriving Mt = gamma - kap Omega closes
 * it: tau = Zt ((1 + kap) Omega - gamma). The motor torque is at most motor_limit: when the controller asks for more, the motor
 * gives the limit and the integral stops (conditional integration: no wind-up). With
 * top_drive_mode = 1 the speed is imposed instead: Omega(t,0) = setpoint. Returns the damping
 * loss of Mt; *e_new the controller's integral. */
static double step_top_drive(const DsGrid *g, const DsInputs *in, const double *Pt, const double *Mt, double e_old,
                             double *Ptn0, double *Mtn0, double *e_new) {
    const double lam = g->t_cfl[0], kap = g->t_kappa[0], Z = g->t_impedance[0], dt = g->dt;
    const double set = in->top_drive_speed, mean = in->top_drive_speed_mean, idt = g->top_drive_inertia / dt;
    double Mb = foot(lam, Mt[0], Mt[1]);
    double vb = 0.5 * (foot(lam, Pt[0], Pt[1]) + Mb);
    double gamma = Mb - kap * vb;
    double om_old = 0.5 * (Pt[0] + Mt[0]), tau_old = 0.5 * Z * (Pt[0] - Mt[0]);
    double motor_old = motor_torque(g, 2 * mean - set, om_old, e_old);
    double rest = idt * om_old + 0.5 * (motor_old - tau_old) + 0.5 * Z * gamma;
    double slope = idt + 0.5 * Z * (1 + kap);
    double om, motor;
    *e_new = e_old;
    if (g->imposed_speed) {
        om = set;
    } else {
        om = (rest + 0.5 * (g->kp * set + g->ki * (e_old + dt * mean - 0.5 * dt * om_old))) /
             (slope + 0.5 * g->kp + 0.25 * g->ki * dt);
        motor = g->kp * (set - om) + g->ki * (e_old + dt * (mean - 0.5 * (om_old + om)));
        if (fmu_fabs(motor) > motor_limit(g, motor, om)) om = saturated_speed(g, motor > 0 ? 1 : -1, rest, slope, om);
        else *e_new = e_old + dt * (mean - 0.5 * (om_old + om));
    }
    *Mtn0 = gamma - kap * om;
    *Ptn0 = 2 * om - *Mtn0;
    return damping_loss(Mb, *Mtn0);
}
