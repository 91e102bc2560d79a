/* Parameter and input checks (part of model.c's translation unit): each failed check writes
 * one message naming the variable, its value and the allowed range (the variable table's
 * ranges and the model's own conditions: G <= E, mud lighter than steel, md increasing). */

static int fail(char *msg, size_t size, const char *fmt, const char *name, double value, const char *allowed) {
    snprintf(msg, size, fmt, name, value, allowed);
    return 1;
}

static int check_real(const char *name, double value, double lower, int strict, char *msg, size_t size) {
    if (!isfinite(value)) return fail(msg, size, "%s = %g is not a finite number (allowed: %s)", name, value, "finite");
    if (strict ? !(value > lower) : !(value >= lower)) {
        char allowed[64];
        snprintf(allowed, sizeof allowed, "%s %g", strict ? ">" : ">=", lower);
        return fail(msg, size, "%s = %g is out of range (allowed: %s)", name, value, allowed);
    }
    return 0;
}

static const char *real_name(int index) { return FMU_REAL_INFO[index].name; }

static int check_friction(const double *r, char *msg, size_t size) {
    if (check_real("side_friction_static", r[DS_R_SIDE_FRICTION_STATIC], 0, 0, msg, size) ||
        check_real("side_friction_kinetic", r[DS_R_SIDE_FRICTION_KINETIC], 0, 0, msg, size) ||
        check_real("side_friction_velocity", r[DS_R_SIDE_FRICTION_VELOCITY], 0, 0, msg, size))
        return 1;
    if (r[DS_R_SIDE_FRICTION_KINETIC] > r[DS_R_SIDE_FRICTION_STATIC]) {
        snprintf(msg, size, "side_friction_kinetic = %g is out of range (allowed: <= side_friction_static = %g)",
                 r[DS_R_SIDE_FRICTION_KINETIC], r[DS_R_SIDE_FRICTION_STATIC]);
        return 1;
    }
    return 0;
}

static int check_torsion(const double *r, int n_sections, int at_rest, int imposed_speed, char *msg, size_t size) {
    int i;
    for (i = 0; i < n_sections; i++) {
        double G = REAL(r, SECTION_SHEAR_MODULUS, i), E = REAL(r, SECTION_YOUNGS_MODULUS, i);
        if (check_real(real_name(DS_R_SECTION_SHEAR_MODULUS + i), G, 0, 1, msg, size) ||
            check_real(real_name(DS_R_SECTION_POLAR_MOMENT + i), REAL(r, SECTION_POLAR_MOMENT, i), 0, 1, msg,
                       size) ||
            check_real(real_name(DS_R_SECTION_TORSIONAL_DAMPING + i), REAL(r, SECTION_TORSIONAL_DAMPING, i), 0, 0,
                       msg, size) ||
            check_real(real_name(DS_R_SECTION_OUTER_RADIUS + i), REAL(r, SECTION_OUTER_RADIUS, i), 0, 1, msg, size))
            return 1;
        if (G > E) { /* the torsional waves must not outrun the axial ones, which set the time step */
            snprintf(msg, size, "%s = %g Pa is out of range (allowed: <= %s = %g Pa)",
                     real_name(DS_R_SECTION_SHEAR_MODULUS + i), G, real_name(DS_R_SECTION_YOUNGS_MODULUS + i), E);
            return 1;
        }
    }
    if (check_real("top_drive_inertia", r[DS_R_TOP_DRIVE_INERTIA], 0, 1, msg, size) ||
        check_real("top_drive_kp", r[DS_R_TOP_DRIVE_KP], 0, 0, msg, size) ||
        check_real("top_drive_ki", r[DS_R_TOP_DRIVE_KI], 0, 0, msg, size) ||
        check_real("bha_inertia", r[DS_R_BHA_INERTIA], 0, 1, msg, size))
        return 1;
    if (!at_rest && !imposed_speed && !(r[DS_R_TOP_DRIVE_KI] > 0)) {
        snprintf(msg, size, "top_drive_ki = %g is out of range (allowed: > 0 for a start in the steady state, "
                 "which the integral action holds; or start_at_rest)", r[DS_R_TOP_DRIVE_KI]);
        return 1;
    }
    return 0;
}

static int check_integer(const char *name, int value, int lower, int upper, const char *meaning, char *msg,
                         size_t size) {
    if (value >= lower && value <= upper) return 0;
    snprintf(msg, size, "%s = %d is out of range (allowed: %d to %d%s)", name, value, lower, upper, meaning);
    return 1;
}

/* The bit law's and the tops' choices and constants (docs/model.md, "The regenerative bit law",
 * "The top"). */
static int check_law_and_tops(const double *r, const int *k, int torsion, char *msg, size_t size) {
    if (check_integer("bit_law", k[DS_I_BIT_LAW], 0, 1, ": 0 linear, 1 regenerative", msg, size) ||
        check_integer("bit_blades", k[DS_I_BIT_BLADES], 1, 64, "", msg, size) ||
        check_integer("top_boundary", k[DS_I_TOP_BOUNDARY], 0, 1, ": 0 force, 1 velocity", msg, size) ||
        check_integer("top_drive_mode", k[DS_I_TOP_DRIVE_MODE], 0, 1, ": 0 PI controller, 1 imposed speed", msg,
                      size) ||
        check_real("bit_contact_stress", r[DS_R_BIT_CONTACT_STRESS], 0, 0, msg, size) ||
        check_real("bit_wear_flat_length", r[DS_R_BIT_WEAR_FLAT_LENGTH], 0, 0, msg, size) ||
        check_real("bit_friction_coefficient", r[DS_R_BIT_FRICTION_COEFFICIENT], 0, 0, msg, size) ||
        check_real("bit_geometry", r[DS_R_BIT_GEOMETRY], 0, 0, msg, size) ||
        check_real("top_drive_torque_max", r[DS_R_TOP_DRIVE_TORQUE_MAX], 0, 0, msg, size) ||
        check_real("top_drive_power_max", r[DS_R_TOP_DRIVE_POWER_MAX], 0, 0, msg, size) ||
        check_real("drawworks_stiffness", r[DS_R_DRAWWORKS_STIFFNESS], 0, 0, msg, size) ||
        check_real("drawworks_mass", r[DS_R_DRAWWORKS_MASS], 0, 0, msg, size))
        return 1;
    if (k[DS_I_BIT_LAW] == 1 && !torsion) {
        snprintf(msg, size, "bit_law = 1 (regenerative) is out of range without torsion (allowed: 0; the "
                 "regenerative law needs the bit's own rotation: set torsion = true)");
        return 1;
    }
    return 0;
}

/* The steady start of a force top (unless start_at_rest) balances the top force by the bit law's resistance
 * a zeta eps / omega and the string's viscous damping (steady_state.c): with rock_intrinsic_energy (its start
 * value) and every section's damping 0 nothing resists, and no steady velocity exists. */
static int check_steady_start(const double *r, const int *k, const int *b, int n_sections, char *msg, size_t size) {
    int i;
    if (b[DS_B_START_AT_REST] || k[DS_I_TOP_BOUNDARY] == 1 || r[DS_R_ROCK_INTRINSIC_ENERGY] > 0) return 0;
    for (i = 0; i < n_sections; i++)
        if (REAL(r, SECTION_DAMPING, i) > 0) return 0;
    snprintf(msg, size, "rock_intrinsic_energy = 0 Pa and section[i].damping = 0 in every section: the steady start "
             "has nothing to resist the top force (allowed: rock_intrinsic_energy > 0 or a section's damping > 0; or "
             "start_at_rest = true, or top_boundary = 1, the velocity top)");
    return 1;
}

static int check_parameters(const double *r, const int *k, const int *b, char *msg, size_t size) {
    int n_sections = k[DS_I_N_SECTIONS], n_survey = k[DS_I_N_SURVEY], cells = k[DS_I_CELLS];
    int i;
    if (n_sections < 1 || n_sections > DS_MAX_SECTIONS) {
        snprintf(msg, size, "n_sections = %d is out of range (allowed: 1 to %d)", n_sections, DS_MAX_SECTIONS);
        return 1;
    }
    if (n_survey < 1 || n_survey > DS_MAX_SURVEY_POINTS) {
        snprintf(msg, size, "n_survey = %d is out of range (allowed: 1 to %d)", n_survey, DS_MAX_SURVEY_POINTS);
        return 1;
    }
    if (cells < n_sections || cells > DS_MAX_CELLS) {
        snprintf(msg, size, "cells = %d is out of range (allowed: n_sections = %d to %d)", cells, n_sections,
                 DS_MAX_CELLS);
        return 1;
    }
    for (i = 0; i < n_sections; i++) {
        if (check_real(FMU_REAL_INFO[DS_R_SECTION_LENGTH + i].name, REAL(r, SECTION_LENGTH, i), 0, 1, msg, size) ||
            check_real(FMU_REAL_INFO[DS_R_SECTION_YOUNGS_MODULUS + i].name, REAL(r, SECTION_YOUNGS_MODULUS, i), 0, 1,
                       msg, size) ||
            check_real(FMU_REAL_INFO[DS_R_SECTION_DENSITY + i].name, REAL(r, SECTION_DENSITY, i), 0, 1, msg, size) ||
            check_real(FMU_REAL_INFO[DS_R_SECTION_AREA + i].name, REAL(r, SECTION_AREA, i), 0, 1, msg, size) ||
            check_real(FMU_REAL_INFO[DS_R_SECTION_DAMPING + i].name, REAL(r, SECTION_DAMPING, i), 0, 0, msg, size))
            return 1;
    }
    if (check_real("mud_density", r[DS_R_MUD_DENSITY], 0, 0, msg, size) ||
        check_real("gravity", r[DS_R_GRAVITY], 0, 0, msg, size) ||
        check_real("bha_mass", r[DS_R_BHA_MASS], 0, 1, msg, size) ||
        check_real("bit_radius", r[DS_R_BIT_RADIUS], 0, 1, msg, size) ||
        check_real("bit_zeta", r[DS_R_BIT_ZETA], 0, 1, msg, size) ||
        check_real("bit_friction_weight", r[DS_R_BIT_FRICTION_WEIGHT], 0, 0, msg, size) ||
        check_real("bit_mu_gamma", r[DS_R_BIT_MU_GAMMA], 0, 0, msg, size))
        return 1;
    for (i = 0; i < n_sections; i++) {
        if (!(r[DS_R_MUD_DENSITY] < REAL(r, SECTION_DENSITY, i))) {
            snprintf(msg, size, "mud_density = %g kg/m3 is out of range (allowed: below %s = %g kg/m3)",
                     r[DS_R_MUD_DENSITY], FMU_REAL_INFO[DS_R_SECTION_DENSITY + i].name, REAL(r, SECTION_DENSITY, i));
            return 1;
        }
    }
    for (i = 0; i < n_survey; i++) {
        double md = REAL(r, SURVEY_MD, i), inc = REAL(r, SURVEY_INCLINATION, i);
        if (check_real(FMU_REAL_INFO[DS_R_SURVEY_MD + i].name, md, 0, 0, msg, size)) return 1;
        if (!isfinite(inc) || inc < 0 || inc > FMU_PI) {
            snprintf(msg, size, "%s = %g rad is out of range (allowed: 0 to pi)",
                     FMU_REAL_INFO[DS_R_SURVEY_INCLINATION + i].name, inc);
            return 1;
        }
        if (i > 0 && !(md > REAL(r, SURVEY_MD, i - 1))) {
            snprintf(msg, size, "%s = %g m is out of range (allowed: > %s = %g m, md strictly increasing)",
                     FMU_REAL_INFO[DS_R_SURVEY_MD + i].name, md, FMU_REAL_INFO[DS_R_SURVEY_MD + i - 1].name,
                     REAL(r, SURVEY_MD, i - 1));
            return 1;
        }
    }
    if (check_friction(r, msg, size) || check_law_and_tops(r, k, b[DS_B_TORSION], msg, size) ||
        check_steady_start(r, k, b, n_sections, msg, size))
        return 1;
    return b[DS_B_TORSION] && check_torsion(r, n_sections, b[DS_B_START_AT_REST], k[DS_I_TOP_DRIVE_MODE], msg, size);
}

static int inputs_check(const DsInputs *in, int torsion, char *msg, size_t size) {
    if (!isfinite(in->top_velocity))
        return fail(msg, size, "%s = %g m/s is not a finite number (allowed: %s)", "top_velocity_setpoint",
                    in->top_velocity, "finite");
    if (!isfinite(in->top_force)) return fail(msg, size, "%s = %g is not a finite number (allowed: %s)", "top_force",
                                              in->top_force, "finite");
    if (!torsion && (!isfinite(in->bit_omega) || !(in->bit_omega > 0)))
        return fail(msg, size, "%s = %g rad/s is out of range (allowed: %s)", "bit_omega", in->bit_omega,
                    "finite, > 0");
    if (!isfinite(in->intrinsic_energy) || in->intrinsic_energy < 0)
        return fail(msg, size, "%s = %g Pa is out of range (allowed: %s)", "rock_intrinsic_energy",
                    in->intrinsic_energy, "finite, >= 0");
    if (torsion && (!isfinite(in->top_drive_speed) || in->top_drive_speed < 0))
        return fail(msg, size, "%s = %g rad/s is out of range (allowed: %s)", "top_drive_speed",
                    in->top_drive_speed, "finite, >= 0");
    return 0;
}
